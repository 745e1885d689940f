# rl-zoo3 hyperparameters of RSM (sb3_rsm.RSM), "fast" profile: the fewest trials for a good policy.
#   python -m sb3_rsm.zoo train --algo rsm --env Dart0-v0 --conf-file zoo_configs/fast/rsm.yml
#
# Same tasks, estimators, trials per step and budgets as the thesis-protocol file ../rsm.yml; what changes is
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
  estimator: rsm
  ridge: 0.0
  reuse: 0
  n_trials: 5
  exploration_std: [1.0, 2.0]
  learning_rate: 2.0
  policy_kwargs:
    initial_mean: [35.0, 90.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.5, scale_exploration: true}
  std_learning_rate: 0.0

# The thesis file's decaying step at half its length, with a sensor memory of the last 10 steps, quadratic
# sensor features and both prior strengths by leave-one-out (docs/tuning.md, Cannon1).
Cannon1-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: rsm_sensor
  reuse: 0
  ridge: loo
  sensor_ridge: loo
  sensor_memory: 10
  sensor_features: quadratic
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
  estimator: rsm
  ridge: 0.0
  reuse: 0
  n_trials: 12
  exploration_std: 0.01
  learning_rate: 2.0
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.5, scale_exploration: true}
  std_learning_rate: 0.0

# The adaptive rule at a fixed exploration; the baseline estimator (reinforce.yml) does better here
# (docs/tuning.md, Dart1).
Dart1-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: rsm_sensor
  ridge: 0.0
  reuse: 0
  sensor_penalty: 1.0
  n_trials: 12
  exploration_std: 0.01
  learning_rate: 2.0
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.0, scale_exploration: false}
  std_learning_rate: 0.0

# A second-order response surface (squared eligibilities, ridge by leave-one-out) and no sensors, at
# twice the thesis's exploration; the estimator differs from the thesis file's (docs/tuning.md, Dart2).
Dart2-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: rsm
  reuse: 0
  quadratic: diag
  ridge: loo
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
  estimator: rsm
  ridge: 0.0
  reuse: 0
  n_trials: 30
  exploration_std: 0.01
  learning_rate: lin_20.0
  step_rule: normalized
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]

# Step settings of reinforce.yml's entry (not tuned separately for this estimator).
Quadruped1-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: rsm
  ridge: 0.0
  reuse: 0
  n_trials: 20
  resample: trial
  exploration_std: 0.01
  learning_rate: 20.0
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.2, scale_exploration: true}
  std_learning_rate: 0.0

# The adaptive rule at exploration 0.02; the baseline estimator (reinforce.yml) does better here: the
# foot-force encoding explains little of the noise (docs/tuning.md, Quadruped2).
Quadruped2-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: rsm_sensor
  ridge: 0.0
  reuse: 0
  sensor_penalty: 1.0
  n_trials: 30
  exploration_std: 0.02
  learning_rate: 10.0
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.2, scale_exploration: false}
  std_learning_rate: 0.0

# Step settings of reinforce.yml's entry (not tuned separately for this estimator).
Quadruped3-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: rsm_sensor
  ridge: 0.0
  reuse: 0
  sensor_penalty: 1.0
  n_trials: 20
  resample: trial
  exploration_std: 0.03
  learning_rate: 10.0
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.2, scale_exploration: false}
  std_learning_rate: 0.0

# Not tuned for this profile: the thesis file's entry.
Pendulum-v1: {n_timesteps: 100000.0, policy: LinearPolicy, estimator: rsm, ridge: 0.0, reuse: 0, n_trials: 16, exploration_std: 0.5, learning_rate: lin_2.0, step_rule: normalized}

# Not tuned for this profile: the thesis file's entry.
Swimmer-v5: {n_timesteps: 500000.0, n_envs: 4, policy: LinearPolicy, estimator: rsm, ridge: 0.0, reuse: 0, n_trials: 32, exploration_std: 0.1, learning_rate: 1.0, step_rule: normalized}
