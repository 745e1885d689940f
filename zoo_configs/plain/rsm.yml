# The thesis profile's entries (../rsm.yml) under a plain gradient step: step_rule sgd, theta += lr g,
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

# rsm (lr0 4.11e-05, thesis 0.25): chosen 0.0013; AUC 4.11e-06: -4.7e+04, 1.3e-05: -3.884e+04, 4.11e-05: -2.331e+04,
#   0.00013: -9748, 0.000411: -4726, 0.0013: -4502, 0.00411: -1.292e+06
Cannon0-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: rsm
  n_trials: 5
  exploration_std: [1.0, 2.0]
  learning_rate: 0.0013
  policy_kwargs:
    initial_mean: [35.0, 90.0]
  step_rule: sgd

# rsm (lr0 0.000164, thesis lin_8.0): chosen lin_0.000164; AUC lin_1.64e-05: -4.01e+04, lin_5.18e-05: -2.509e+04,
#   lin_0.000164: -1.473e+04, lin_0.000518: -1.327e+09, lin_0.00164: -3.725e+07
# rsm_sensor is in no figure: learning_rate is rsm's
Cannon1-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: rsm_sensor
  n_trials: 5
  exploration_std: [0.316, 0.632]
  learning_rate: lin_0.000164
  policy_kwargs:
    initial_mean: [35.0, 90.0]
  step_rule: sgd

# rsm (lr0 0.00411, thesis lin_1.0): chosen lin_0.0411; AUC lin_0.000411: -0.1102, lin_0.0013: -0.07481, lin_0.00411:
#   -0.02837, lin_0.013: -0.01002, lin_0.0411: -0.0061, lin_0.13: -0.9593
Dart0-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: rsm
  n_trials: 12
  exploration_std: 0.01
  learning_rate: lin_0.0411
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: sgd

# rsm (lr0 0.000908, thesis lin_1.0): chosen lin_0.00908; AUC lin_9.08e-05: -0.1412, lin_0.000287: -0.128, lin_0.000908:
#   -0.09321, lin_0.00287: -0.03684, lin_0.00908: -0.01711, lin_0.0287: -0.4894
# rsm_sensor (lr0 0.001, thesis lin_1.0): chosen lin_0.01; AUC lin_0.0001: -0.1405, lin_0.000318: -0.1255, lin_0.001:
#   -0.08725, lin_0.00318: -0.03036, lin_0.01: -0.01648, lin_0.0318: -0.5369
Dart1-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: rsm_sensor
  sensor_penalty: 1.0
  n_trials: 12
  exploration_std: 0.01
  learning_rate: lin_0.01
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: sgd

# rsm (lr0 0.000436, thesis lin_1.0): chosen lin_0.00138; AUC lin_4.36e-05: -0.1719, lin_0.000138: -0.1678, lin_0.000436:
#   -0.1561, lin_0.00138: -0.1355, lin_0.00436: -0.2108
# rsm_sensor (lr0 0.000434, thesis lin_1.0): chosen lin_0.00137; AUC lin_4.34e-05: -0.1718, lin_0.000137: -0.1677,
#   lin_0.000434: -0.1556, lin_0.00137: -0.1338, lin_0.00434: -0.2118
Dart2-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: rsm_sensor
  sensor_penalty: 1.0
  n_trials: 12
  exploration_std: 0.01
  learning_rate: lin_0.00137
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: sgd

# rsm (lr0 0.0171, thesis lin_20.0): chosen lin_0.00542; AUC lin_0.00171: 1.133, lin_0.00542: 2.83, lin_0.0171: 0.8844
Quadruped0-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: rsm
  n_trials: 30
  exploration_std: 0.01
  learning_rate: lin_0.00542
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

# rsm (lr0 0.0115, thesis lin_10.0): chosen lin_0.00362; AUC lin_0.00115: 0.9065, lin_0.00362: 1.997, lin_0.0115: 1.22
Quadruped1-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: rsm
  n_trials: 20
  resample: step
  exploration_std: 0.01
  learning_rate: lin_0.00362
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

# rsm (lr0 0.00872, thesis lin_20.0): chosen lin_0.00276; AUC lin_0.000872: 0.3527, lin_0.00276: 0.6741, lin_0.00872: 0.3728
# rsm_sensor (lr0 0.00874, thesis lin_20.0): chosen lin_0.00277; AUC lin_0.000874: 0.3553, lin_0.00277: 0.6888, lin_0.00874:
#   0.5486
Quadruped2-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: rsm_sensor
  sensor_penalty: 1.0
  n_trials: 30
  exploration_std: 0.01
  learning_rate: lin_0.00277
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

# rsm (lr0 0.00442, thesis lin_10.0): chosen lin_0.00442 (at the grid's edge); AUC lin_0.000442: 0.3185, lin_0.0014: 0.5048,
#   lin_0.00442: 1.271
# rsm_sensor (lr0 0.00444, thesis lin_10.0): chosen lin_0.00444 (at the grid's edge); AUC lin_0.000444: 0.3179, lin_0.0014:
#   0.5069, lin_0.00444: 1.253
Quadruped3-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: rsm_sensor
  sensor_penalty: 1.0
  n_trials: 20
  resample: step
  exploration_std: 0.01
  learning_rate: lin_0.00444
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

learning_rate_per_estimator:
  Cannon0-v0:
    rsm: 0.0013
  Cannon1-v0:
    rsm: lin_0.000164
  Dart0-v0:
    rsm: lin_0.0411
  Dart1-v0:
    rsm: lin_0.00908
    rsm_sensor: lin_0.01
  Dart2-v0:
    rsm: lin_0.00138
    rsm_sensor: lin_0.00137
  Quadruped0-v0:
    rsm: lin_0.00542
  Quadruped1-v0:
    rsm: lin_0.00362
  Quadruped2-v0:
    rsm: lin_0.00276
    rsm_sensor: lin_0.00277
  Quadruped3-v0:
    rsm: lin_0.00442
    rsm_sensor: lin_0.00444
