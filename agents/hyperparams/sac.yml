# rl-zoo3 layout: hyper-parameters per env id. Version: 1 (bump on change).
prosthenv/TransfemoralWalk-v0:
  policy: MlpPolicy
  n_timesteps: 100000
  n_envs: 1
  normalize: true
  learning_rate: 0.0003
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: "dict(net_arch=[64, 64])"
