# rl-zoo3 layout: hyper-parameters per env id (python -m rl_zoo3.train --algo ppo --env ID
# --gym-packages prosthenv --conf-file agents/hyperparams/ppo.yml). Version: 4 (bump on change).
# v4: residual ±10 % of the torque limit on `pd` and a speed term in the reward (env_kwargs
# reward_weights.speed = 10: −10·((v̄ − v*)/v*)², v̄ the stride-averaged speed), otherwise v3. Seed 1
# fell in 1/20 S1 episodes × 100 strides (results/agents/ppo_residual_pd_speed_S1); the same numbers
# without the speed term (v2, with γ 0.995) slowed the walker by 12 % and fell 9/20. Training seeds
# differ a lot (results/STATUS.md): select on long episodes (seeds 1000+, --eval-strides 100).
# v3: the v1 numbers (γ 0.99, residual ±30 % on `pd`) with the action wrapper named here (env_wrapper)
# so rl-zoo3 trains the same agent as `prosthenv train`: 3/20 falls.
prosthenv/TransfemoralWalk-v0: &transfemoral
  policy: MlpPolicy
  n_timesteps: 200000
  n_envs: 2
  normalize: true
  env_kwargs:
    reward_weights:
      speed: 10.0
  env_wrapper:
    - prosthenv.agents.ResidualAction:
        baseline: pd
        scale: 0.1
  n_steps: 1024
  batch_size: 256
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
  n_epochs: 10
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0)"
prosthenv/TransfemoralWalkRealistic-v0: *transfemoral
prosthenv/TransfemoralWalkRough-v0: *transfemoral
prosthenv/TransfemoralWalkSlope-v0: *transfemoral
prosthenv/TransfemoralWalkStairs-v0: *transfemoral
prosthenv/TransfemoralWalkMixed-v0: *transfemoral
prosthenv/TransfemoralWalkRandomSubject-v0: *transfemoral
prosthenv/TranstibialWalk-v0: *transfemoral
