# rl-zoo3 layout: hyper-parameters per env id. Version: 1 (bump on change).
prosthenv/TransfemoralWalk-v0:
  policy: MlpPolicy
  n_timesteps: 200000
  n_envs: 2
  normalize: true
  n_steps: 1024
  batch_size: 256
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
  n_epochs: 10
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0)"
