# The thesis profile's entries (../natural_pg.yml) under a plain gradient step: step_rule sgd, theta += lr g,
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

# natural_baseline (lr0 1.59e-05, thesis 0.25): chosen 0.000502; AUC 1.59e-06: -4.766e+04, 5.02e-06: -4.039e+04, 1.59e-05:
#   -2.521e+04, 5.02e-05: -1.053e+04, 0.000159: -5152, 0.000502: -4844, 0.00159: -6.891e+07
# natural_rsm (lr0 1.6e-05, thesis 0.25): chosen 0.00016; AUC 1.6e-06: -4.582e+04, 5.05e-06: -3.593e+04, 1.6e-05: -1.92e+04,
#   5.05e-05: -7918, 0.00016: -4249, 0.000505: -6298
Cannon0-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 5
  exploration_std: [1.0, 2.0]
  learning_rate: 0.00016
  policy_kwargs:
    initial_mean: [35.0, 90.0]
  step_rule: sgd

# natural_baseline (lr0 0.000932, thesis lin_8.0): chosen lin_0.000932; AUC lin_9.32e-05: -4.199e+04, lin_0.000295:
#   -2.709e+04, lin_0.000932: -1.547e+04, lin_0.00295: -7.335e+08, lin_0.00932: -4.405e+09
# natural_rsm (lr0 0.000549, thesis lin_8.0): chosen lin_0.000549; AUC lin_5.49e-05: -3.92e+04, lin_0.000174: -2.19e+04,
#   lin_0.000549: -1.204e+04, lin_0.00174: -8.002e+09, lin_0.00549: -7.595e+14
# natural_sensor (lr0 0.00101, thesis lin_8.0): chosen lin_0.00101; AUC lin_0.000101: -1.76e+09, lin_0.00032: -4.715e+10,
#   lin_0.00101: -5.143e+06, lin_0.0032: -6.295e+14, lin_0.0101: -5.115e+17
Cannon1-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: natural_sensor
  n_trials: 5
  exploration_std: [0.316, 0.632]
  learning_rate: lin_0.00101
  policy_kwargs:
    initial_mean: [35.0, 90.0]
  step_rule: sgd

# natural_baseline (lr0 36.9, thesis lin_1.0): chosen lin_369; AUC lin_3.69: -0.1142, lin_11.7: -0.08324, lin_36.9:
#   -0.03583, lin_117: -0.01202, lin_369: -0.006396, lin_1.17e+03: -0.7117
# natural_rsm (lr0 41.1, thesis lin_1.0): chosen lin_411; AUC lin_4.11: -0.1102, lin_13: -0.07477, lin_41.1: -0.02834,
#   lin_130: -0.01, lin_411: -0.006093, lin_1.3e+03: -0.9647
Dart0-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 12
  exploration_std: 0.01
  learning_rate: lin_411
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: sgd

# natural_baseline (lr0 13.6, thesis lin_1.0): chosen lin_136; AUC lin_1.36: -0.1377, lin_4.32: -0.1182, lin_13.6: -0.0745,
#   lin_43.2: -0.02751, lin_136: -0.01598, lin_432: -0.8535
# natural_rsm (lr0 12.6, thesis lin_1.0): chosen lin_126; AUC lin_1.26: -0.1392, lin_3.99: -0.1222, lin_12.6: -0.08033,
#   lin_39.9: -0.02743, lin_126: -0.01874, lin_399: -0.5041
# natural_sensor (lr0 12.3, thesis lin_1.0): chosen lin_123; AUC lin_1.23: -0.1389, lin_3.89: -0.1212, lin_12.3: -0.07779,
#   lin_38.9: -0.02731, lin_123: -0.01965, lin_389: -0.9004
Dart1-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: natural_sensor
  sensor_ridge: 1.0e-09
  sensor_penalty: 3.0e-05
  n_trials: 12
  exploration_std: 0.01
  learning_rate: lin_123
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: sgd

# natural_baseline (lr0 4.42, thesis lin_1.0): chosen lin_14; AUC lin_0.442: -0.1715, lin_1.4: -0.1663, lin_4.42: -0.1507,
#   lin_14: -0.1122, lin_44.2: -0.1215
# natural_rsm (lr0 3.61, thesis lin_1.0): chosen lin_11.4; AUC lin_0.361: -0.172, lin_1.14: -0.1681, lin_3.61: -0.1568,
#   lin_11.4: -0.1345, lin_36.1: -0.1704
# natural_sensor (lr0 4.07, thesis lin_1.0): chosen lin_12.9; AUC lin_0.407: -0.1714, lin_1.29: -0.1662, lin_4.07: -0.1513,
#   lin_12.9: -0.122, lin_40.7: -0.1547
Dart2-v0:
  n_timesteps: 360
  policy: ConstantPolicy
  estimator: natural_sensor
  sensor_ridge: 1.0e-09
  sensor_penalty: 3.0e-05
  n_trials: 12
  exploration_std: 0.01
  learning_rate: lin_12.9
  policy_kwargs:
    initial_mean: [0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23]
  step_rule: sgd

# natural_baseline (lr0 168, thesis lin_20.0): chosen lin_53.2; AUC lin_16.8: 1.079, lin_53.2: 2.61, lin_168: 0.9071
# natural_rsm (lr0 177, thesis lin_20.0): chosen lin_56; AUC lin_17.7: 1.151, lin_56: 2.89, lin_177: 0.6611
Quadruped0-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 30
  exploration_std: 0.01
  learning_rate: lin_56
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

# natural_baseline (lr0 743, thesis lin_10.0): chosen lin_743 (at the grid's edge); AUC lin_74.3: 0.7464, lin_235: 1.34,
#   lin_743: 2.179
# natural_rsm (lr0 1.16e+03, thesis lin_10.0): chosen lin_368; AUC lin_116: 0.9075, lin_368: 2.03, lin_1.16e+03: 0.9736
Quadruped1-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 20
  resample: step
  exploration_std: 0.01
  learning_rate: lin_368
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

# natural_baseline (lr0 107, thesis lin_20.0): chosen lin_33.9; AUC lin_10.7: 0.3887, lin_33.9: 0.9112, lin_107: 0.3081
# natural_rsm (lr0 92.1, thesis lin_20.0): chosen lin_29.1; AUC lin_9.21: 0.3723, lin_29.1: 0.7915, lin_92.1: 0.7414
# natural_sensor (lr0 93.3, thesis lin_20.0): chosen lin_29.5; AUC lin_9.33: 0.3761, lin_29.5: 0.7476, lin_93.3: 0.5382
Quadruped2-v0:
  n_timesteps: 600
  policy: ConstantPolicy
  estimator: natural_sensor
  sensor_ridge: 1.0e-09
  sensor_penalty: 3.0e-05
  n_trials: 30
  exploration_std: 0.01
  learning_rate: lin_29.5
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

# natural_baseline (lr0 385, thesis lin_10.0): chosen lin_385 (at the grid's edge); AUC lin_38.5: 0.2895, lin_122: 0.3862,
#   lin_385: 0.7944
# natural_rsm (lr0 448, thesis lin_10.0): chosen lin_448 (at the grid's edge); AUC lin_44.8: 0.3209, lin_142: 0.5102,
#   lin_448: 1.195
Quadruped3-v0:
  n_timesteps: 4000
  policy: ConstantPolicy
  estimator: natural_rsm
  n_trials: 20
  resample: step
  exploration_std: 0.01
  learning_rate: lin_448
  policy_kwargs:
    initial_mean: [0.2, 0.0, 0.0, 0.6, 0.0, 0.05, 0.0, 0.0, 0.0, -1.2, 0.1, 0.0, 0.2, 0.0, 0.0, 0.6, 0.0, -0.05, 0.0, 0.0,
      0.0, -1.2, -0.1, 0.0]
  step_rule: sgd

learning_rate_per_estimator:
  Cannon0-v0:
    natural_baseline: 0.000502
    natural_rsm: 0.00016
  Cannon1-v0:
    natural_baseline: lin_0.000932
    natural_rsm: lin_0.000549
    natural_sensor: lin_0.00101
  Dart0-v0:
    natural_baseline: lin_369
    natural_rsm: lin_411
  Dart1-v0:
    natural_baseline: lin_136
    natural_rsm: lin_126
    natural_sensor: lin_123
  Dart2-v0:
    natural_baseline: lin_14
    natural_rsm: lin_11.4
    natural_sensor: lin_12.9
  Quadruped0-v0:
    natural_baseline: lin_53.2
    natural_rsm: lin_56
  Quadruped1-v0:
    natural_baseline: lin_743
    natural_rsm: lin_368
  Quadruped2-v0:
    natural_baseline: lin_33.9
    natural_rsm: lin_29.1
    natural_sensor: lin_29.5
  Quadruped3-v0:
    natural_baseline: lin_385
    natural_rsm: lin_448
