# rl-zoo3 layout: hyper-parameters per env id (python -m rl_zoo3.train --algo td3 --env ID
# --gym-packages prosthenv --conf-file agents/hyperparams/td3.yml). Version: 3 (bump on change).
# v3: the v1 numbers (γ 0.99, residual ±30 % of the torque limit on `pd`) plus exploration noise
# (rl-zoo3's noise_type/noise_std, in units of the [-1, 1] action), with the action wrapper named
# here (env_wrapper) so rl-zoo3 trains the same agent as `prosthenv train`. v2 (γ 0.995, ±10 %, PPO
# 500k steps) was measured worse: PPO fell in 9/20 S1 episodes × 100 strides vs v1's 3/20
# (results/agents/ppo_residual_pd_S1_v2, results/STATUS.md).
prosthenv/TransfemoralWalk-v0: &transfemoral
  policy: MlpPolicy
  n_timesteps: 100000
  n_envs: 1
  normalize: true
  env_wrapper:
    - prosthenv.agents.ResidualAction:
        baseline: pd
        scale: 0.3
  noise_type: normal
  noise_std: 0.1
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  policy_kwargs: "dict(net_arch=[64, 64])"
prosthenv/TransfemoralWalkRealistic-v0: *transfemoral
prosthenv/TransfemoralWalkRough-v0: *transfemoral
prosthenv/TransfemoralWalkSlope-v0: *transfemoral
prosthenv/TransfemoralWalkStairs-v0: *transfemoral
prosthenv/TransfemoralWalkMixed-v0: *transfemoral
prosthenv/TransfemoralWalkRandomSubject-v0: *transfemoral
prosthenv/TranstibialWalk-v0: *transfemoral
