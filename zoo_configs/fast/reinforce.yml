# rl-zoo3 hyperparameters of REINFORCE (sb3_rsm.REINFORCE), "fast" profile: the fewest trials for a good policy.
#   python -m sb3_rsm.zoo train --algo reinforce --env Dart0-v0 --conf-file zoo_configs/fast/reinforce.yml
#
# Same tasks, estimators, trials per step and budgets as the thesis-protocol file ../reinforce.yml; what changes is
# the step rule, mostly "adaptive" (sb3_rsm.common.step_rules.StepLengthAdaptation: the step lengthens while
# successive steps agree and shortens while they reverse; with scale_exploration the exploration std follows it),
# and, where a note says so, the exploration std, one draw per trial, or an option beyond the thesis
# (sensor_memory, sensor_features, quadratic, mirrored, outcome_memory; all off by default). Chosen on tuning
# seeds (100-139, 300-339 and fresh seeds fixed in advance), never on the benchmark's reported ones. What each
# entry was screened over and the commands: docs/tuning.md.

# The adaptive rule with the exploration scaled alongside the step: converges to the noise-free optimum
# (docs/tuning.md, Cannon0).
Cannon0-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 5
  exploration_std: [1.0, 2.0]
  learning_rate: 3.0
  policy_kwargs:
    initial_mean: [35.0, 90.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.5, scale_exploration: true}
  std_learning_rate: 0.0

# Twice the thesis's exploration at half its absolute step, a sensor memory of 5 steps with quadratic features, and
# from the 6th update the gradient through a model of the signed miss, info["outcome"], which the peers
# do not get (outcome_memory). Screens: docs/tuning.md (Cannon1); held-out runs: docs/tuned.md.
Cannon1-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: baseline
  sensor_memory: 5
  sensor_features: quadratic
  outcome_memory: 10
  outcome_warmup: 5
  outcome_interactions: 2
  n_trials: 5
  exploration_std: [0.632, 1.264]
  learning_rate: lin_2.0
  step_rule: normalized
  policy_kwargs:
    initial_mean: [35.0, 90.0]

# The adaptive rule with the exploration scaled alongside the step (docs/tuning.md, Dart0).
Dart0-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 12
  exploration_std: 0.01
  learning_rate: 3.0
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.5, scale_exploration: true}
  std_learning_rate: 0.0

# The adaptive rule at a fixed exploration (shrinking it under the actuator noise stalls the gradient), and
# from the 6th update the gradient through a model of the signed miss (outcome_memory; the peers do not
# get the miss). Screens: docs/tuning.md (Dart1); held-out runs: docs/tuned.md.
Dart1-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: baseline
  outcome_memory: 6
  outcome_warmup: 5
  outcome_interactions: 1
  n_trials: 12
  exploration_std: 0.01
  learning_rate: 3.0
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.2, scale_exploration: false}
  std_learning_rate: 0.0

# Three times the thesis's exploration: it lifts the gradient above the release-time noise
# (docs/tuning.md, Dart2).
Dart2-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 12
  exploration_std: 0.03
  learning_rate: 1.5
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.1, scale_exploration: false}
  std_learning_rate: 0.0

# Quadruped1's recipe: exploration 0.04, the adaptive rule at 5 stds with the exploration scaled
# alongside (docs/tuning.md, Quadruped0).
Quadruped0-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 30
  exploration_std: 0.04
  learning_rate: 5.0
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.2, scale_exploration: true}
  std_learning_rate: 0.0

# One draw per trial (the same plan in all 10 segments) instead of one per segment, exploration 0.04
# (docs/tuning.md, Quadruped1).
Quadruped1-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 20
  resample: trial
  exploration_std: 0.04
  learning_rate: 5.0
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.2, scale_exploration: true}
  std_learning_rate: 0.0

# Exploration 0.03 (a wider exploration lifts the gradient above the actuator noise) and mirrored pairs
# (docs/tuning.md, Quadruped2; held-out runs: docs/tuned.md).
Quadruped2-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: baseline
  mirrored: true
  n_trials: 30
  exploration_std: 0.03
  learning_rate: 10.0
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: adaptive
  step_rule_kwargs: {rate: 0.5, target: 0.2, scale_exploration: false}
  std_learning_rate: 0.0

# One draw per trial, exploration 0.03 and mirrored pairs (docs/tuning.md, Quadruped3; held-out runs:
# docs/tuned.md).
Quadruped3-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: baseline
  mirrored: true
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
Pendulum-v1: {n_timesteps: 100000.0, policy: LinearPolicy, estimator: baseline, n_trials: 16, exploration_std: 0.5, learning_rate: lin_2.0, step_rule: normalized}

# Mirrored pairs (4 perturbations, each run with both signs, as ARS does) on the thesis file's settings
# (docs/tuning.md, Swimmer-v5).
Swimmer-v5:
  n_timesteps: 500000.0
  n_envs: 4
  policy: LinearPolicy
  estimator: baseline
  mirrored: true
  n_trials: 8
  exploration_std: 0.1
  learning_rate: 1.0
  step_rule: normalized

# Beyond the thesis's tasks: the ARS paper's Hopper, a linear policy on VecNormalize'd observations as
# rl-zoo3 runs ARS there, trained without the alive bonus (healthy_reward 0) so that standing still is
# not a local optimum; benchmarks/peers counts 2000 episodes (docs/tuning.md, Hopper-v5).
Hopper-v5:
  n_timesteps: !!float 1e6
  policy: LinearPolicy
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_kwargs: {healthy_reward: 0.0}
  estimator: baseline
  n_trials: 16
  exploration_std: 0.025
  learning_rate: 2.0
  step_rule: normalized
