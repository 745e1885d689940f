# RSM on the thesis's tasks: the cannon entries only, for the first end-to-end try.
Cannon0-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: rsm
  n_trials: 5
  exploration_std: [1.0, 2.0]
  learning_rate: 0.25
  policy_kwargs: {initial_mean: [35.0, 90.0]}

Cannon1-v0:
  n_timesteps: 150
  policy: ConstantPolicy
  estimator: rsm_sensor
  n_trials: 5
  exploration_std: [0.316, 0.632]
  learning_rate: lin_8.0
  policy_kwargs: {initial_mean: [35.0, 90.0]}
