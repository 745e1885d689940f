# The thesis profile's entries (../reinforce.yml) under a plain gradient step: step_rule sgd, theta += lr g,
# so lr carries the gradient's units (natural estimators: F^-1 grad). Everything else is the thesis entry's.
# Written by benchmarks/tune_plain_step.py: per (task, estimator) a log grid lr0 x 10^(k/2), centred on
# lr0 = the thesis's first normalized step (stds) / median |g / std| at the initial policy
# (5 probe batches), chosen by the mean AUC (mean trial score over the run; cannon: exact
# V(theta)) on seeds 10000+, disjoint from the reported seeds 0-999. Per family: the k, runs per
# point, and how many points the grid may grow past an edge that keeps winning:
#   cannon: k in [-2, -1, 0, 1, 2], 8 runs, up to 4 more
#   dart: k in [-2, -1, 0, 1, 2], 4 runs, up to 4 more
#   quadruped: k in [-2, -1, 0], 2 runs, up to 0 more
# learning_rate is the entry's estimator's; the class's other estimators take theirs from
# learning_rate_per_estimator at the end (read by sb3_rsm.experiments; rl-zoo3 reads only env-id keys).

# baseline (lr0 5.55e-05, thesis 0.25): chosen 0.000555; AUC 5.55e-06: -4.744e+04, 1.76e-05: -3.988e+04, 5.55e-05:
#   -2.491e+04, 0.000176: -1.104e+04, 0.000555: -5920, 0.00176: -8.76e+04
Cannon0-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 5
  exploration_std: [1.0, 2.0]
  learning_rate: 0.000555
  policy_kwargs:
    initial_mean: [35.0, 90.0]
  step_rule: sgd

# baseline (lr0 0.000303, thesis lin_8.0): chosen lin_0.000303; AUC lin_3.03e-05: -4.072e+04, lin_9.58e-05: -2.617e+04,
#   lin_0.000303: -1.617e+04, lin_0.000958: -2.171e+05, lin_0.00303: -6.307e+12
Cannon1-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 5
  exploration_std: [0.316, 0.632]
  learning_rate: lin_0.000303
  policy_kwargs:
    initial_mean: [35.0, 90.0]
  step_rule: sgd

# baseline (lr0 0.0032, thesis lin_1.0): chosen lin_0.032; AUC lin_0.00032: -0.1174, lin_0.00101: -0.09047, lin_0.0032:
#   -0.04366, lin_0.0101: -0.01439, lin_0.032: -0.006908, lin_0.101: -0.2583
Dart0-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 12
  exploration_std: 0.01
  learning_rate: lin_0.032
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: sgd

# baseline (lr0 0.00211, thesis lin_1.0): chosen lin_0.0211; AUC lin_0.000211: -0.1345, lin_0.000668: -0.1103, lin_0.00211:
#   -0.0623, lin_0.00668: -0.02276, lin_0.0211: -0.01173, lin_0.0668: -0.2231
Dart1-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 12
  exploration_std: 0.01
  learning_rate: lin_0.0211
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: sgd

# baseline (lr0 0.000987, thesis lin_1.0): chosen lin_0.00987; AUC lin_9.87e-05: -0.1689, lin_0.000312: -0.1586,
#   lin_0.000987: -0.1303, lin_0.00312: -0.0778, lin_0.00987: -0.07126, lin_0.0312: -0.8436
Dart2-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 12
  exploration_std: 0.01
  learning_rate: lin_0.00987
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: sgd

# baseline (lr0 0.0196, thesis lin_20.0): chosen lin_0.0062; AUC lin_0.00196: 1.09, lin_0.0062: 2.796, lin_0.0196: 1.76
Quadruped0-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 30
  exploration_std: 0.01
  learning_rate: lin_0.0062
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

# baseline (lr0 0.00751, thesis lin_10.0): chosen lin_0.00751 (at the grid's edge); AUC lin_0.000751: 0.7551, lin_0.00238:
#   1.381, lin_0.00751: 2.989
Quadruped1-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 20
  resample: step
  exploration_std: 0.01
  learning_rate: lin_0.00751
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

# baseline (lr0 0.0144, thesis lin_20.0): chosen lin_0.00454; AUC lin_0.00144: 0.484, lin_0.00454: 1.265, lin_0.0144: 1.016
Quadruped2-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 30
  exploration_std: 0.01
  learning_rate: lin_0.00454
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

# baseline (lr0 0.004, thesis lin_10.0): chosen lin_0.004 (at the grid's edge); AUC lin_0.0004: 0.2914, lin_0.00126: 0.3974,
#   lin_0.004: 0.9704
Quadruped3-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: baseline
  n_trials: 20
  resample: step
  exploration_std: 0.01
  learning_rate: lin_0.004
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

learning_rate_per_estimator:
  Cannon0-v0:
    baseline: 0.000555
  Cannon1-v0:
    baseline: lin_0.000303
  Dart0-v0:
    baseline: lin_0.032
  Dart1-v0:
    baseline: lin_0.0211
  Dart2-v0:
    baseline: lin_0.00987
  Quadruped0-v0:
    baseline: lin_0.0062
  Quadruped1-v0:
    baseline: lin_0.00751
  Quadruped2-v0:
    baseline: lin_0.00454
  Quadruped3-v0:
    baseline: lin_0.004
