# rl-zoo3 layout: hyper-parameters per env id (python -m rl_zoo3.train --algo ppo --env ID
# --gym-packages prosthenv --conf-file agents/hyperparams/ppo.yml). Version: 2 (bump on change).
# v2: γ 0.99 → 0.995 (a 1 s horizon at 200 Hz, v1 saw half a stride), residual scale 0.3 → 0.1,
# the action wrapper named here (env_wrapper) so rl-zoo3 trains the same agent as `prosthenv train`.
prosthenv/TransfemoralWalk-v0: &transfemoral
  policy: MlpPolicy
  n_timesteps: 500000
  n_envs: 2
  normalize: true
  env_wrapper:
    - prosthenv.agents.ResidualAction:
        baseline: pd
        scale: 0.1
  n_steps: 1024
  batch_size: 256
  gamma: 0.995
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
