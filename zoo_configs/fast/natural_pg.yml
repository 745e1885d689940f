# rl-zoo3 hyperparameters of NaturalPG (sb3_rsm.NaturalPG), "fast" profile: the fewest trials for a good policy.
#   python -m sb3_rsm.zoo train --algo natural_pg --env Dart0-v0 --conf-file zoo_configs/fast/natural_pg.yml
#
# Same tasks, estimators, trials per step and budgets as the thesis-protocol file ../natural_pg.yml; what changes is
# the step rule, mostly "adaptive" (sb3_rsm.common.step_rules.StepLengthAdaptation: the step lengthens while
# successive steps agree and shortens while they reverse; with scale_exploration the exploration std follows it),
# and, where a note says so, the exploration std, one draw per trial, or an option beyond the thesis
# (sensor_memory, sensor_features, quadratic, mirrored, outcome_memory; all off by default). Chosen on tuning
# seeds (100-139, 300-339 and fresh seeds fixed in advance), never on the benchmark's reported ones. What each
# entry was screened over and the commands: docs/tuning.md.

# The adaptive rule with the exploration scaled alongside the step (docs/tuning.md, Cannon0).
Cannon0-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 5
  exploration_std: [1.0, 2.0]
  learning_rate: 2.0
  policy_kwargs:
    initial_mean: [35.0, 90.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.5, scale_exploration: true}
  std_learning_rate: 0.0

# The thesis file's decaying step at half its length, with a sensor memory of the last 10 steps
# (docs/tuning.md, Cannon1).
Cannon1-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: natural_sensor
  sensor_memory: 10
  n_trials: 5
  exploration_std: [0.316, 0.632]
  learning_rate: lin_4.0
  step_rule: normalized
  policy_kwargs:
    initial_mean: [35.0, 90.0]

# The adaptive rule with the exploration scaled alongside the step (docs/tuning.md, Dart0).
Dart0-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 12
  exploration_std: 0.01
  learning_rate: 2.0
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.5, scale_exploration: true}
  std_learning_rate: 0.0

# Step settings of rsm.yml's entry (not tuned separately for natural_sensor).
Dart1-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: natural_sensor
  sensor_ridge: 1.0e-09
  sensor_penalty: 3.0e-05
  n_trials: 12
  exploration_std: 0.01
  learning_rate: 2.0
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.0, scale_exploration: false}
  std_learning_rate: 0.0

# natural_sensor with ridge by leave-one-out at twice the thesis's exploration; from the 6th update the
# gradient through a model of the signed miss (outcome_memory; the peers do not get the miss).
# Screens: docs/tuning.md (Dart2); held-out runs: docs/tuned.md.
Dart2-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: natural_sensor
  ridge: loo
  outcome_memory: 6
  outcome_warmup: 5
  n_trials: 12
  exploration_std: 0.02
  learning_rate: 2.0
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.2, scale_exploration: false}
  std_learning_rate: 0.0

# The thesis file's entry: the adaptive rule only matched it here (docs/tuning.md, Quadruped0).
Quadruped0-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 30
  exploration_std: 0.01
  learning_rate: lin_20.0
  step_rule: normalized
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]

# The thesis file's entry: with one draw per trial the natural gradient's Fisher matrix needs
# n_trials >= d = 24.
Quadruped1-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 20
  resample: step
  exploration_std: 0.01
  learning_rate: lin_10.0
  step_rule: normalized
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]

# Step settings of rsm.yml's entry (not tuned separately for natural_sensor).
Quadruped2-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: natural_sensor
  sensor_ridge: 1.0e-09
  sensor_penalty: 3.0e-05
  n_trials: 30
  exploration_std: 0.02
  learning_rate: 10.0
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.2, scale_exploration: false}
  std_learning_rate: 0.0

# The thesis file's entry: with one draw per trial the natural gradient's Fisher matrix needs
# n_trials >= d = 24.
Quadruped3-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 20
  resample: step
  exploration_std: 0.01
  learning_rate: lin_10.0
  step_rule: normalized
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]

# Not tuned for this profile: the thesis file's entry.
Pendulum-v1: {n_timesteps: 100000.0, policy: LinearPolicy, estimator: natural_rsm, n_trials: 16, exploration_std: 0.5, learning_rate: lin_2.0, step_rule: normalized}

# Not tuned for this profile: the thesis file's entry.
Swimmer-v5: {n_timesteps: 500000.0, n_envs: 4, policy: LinearPolicy, estimator: natural_rsm, n_trials: 32, exploration_std: 0.1,
  learning_rate: 1.0, step_rule: normalized}
