"""Stable-Baselines3 agents (installed as ``prosthenv.agents``): wrappers, training, loading.

* :mod:`.wrappers` — actions in [-1, 1] (:class:`UnitAction`) or a *residual* on top of a baseline
  policy (:class:`ResidualAction`), configured by the YAML ``env_wrapper`` entry (rl-zoo3 syntax).
* :mod:`.training` — :func:`train`: PPO / SAC / TD3 with hyper-parameters from the versioned YAML
  files in ``agents/hyperparams/`` (rl-zoo3 layout: one file per algorithm, keyed by env id),
  observation normalisation (``VecNormalize``), periodic evaluation with the benchmark's metrics,
  checkpoints and resuming.
* :mod:`.policy` — :class:`SB3Policy`: a saved agent (ours or rl-zoo3's) as a policy
  (``make_policy("sb3:DIR/model.zip", env)``), so agents and baselines are evaluated by the same code.

Reward (the env's, documented in its docstring): ``w_track · exp(−‖e‖²/σ²) + w_alive − w_effort ·
Σ(τ/τ_max)² − w_speed · ((v̄ − v*)/v*)²`` — a bounded tracking term (so a fall, which ends the rewards,
costs the most), a constant alive bonus, a small effort penalty against bang-bang torques, and a speed
term (off in the env, ``reward_weights.speed = 10`` in the PPO YAML's ``env_kwargs``): without it a
tracking-greedy residual agent changes the walking speed to track better (the v2 PPO agent walked 12 %
under the target and fell in 9/20 long walks), and a gait away from the human's chosen speed is
closer to a fall. With it and a ±10 % residual, PPO seed 1 walked at the target speed and fell in 1/20
(results/STATUS.md).
"""

from .policy import ALGOS, SB3Policy, agent_files, algo_class
from .training import (EVAL_SEED, HYPERPARAMS_DIR, latest_checkpoint, load_hyperparams, make_vec_env,
                       resolve_wrapper, train)
from .wrappers import ResidualAction, UnitAction, residual_of, residual_torque, wrap_for_agent, wrap_from_spec

__all__ = ["ALGOS", "EVAL_SEED", "HYPERPARAMS_DIR", "ResidualAction", "SB3Policy", "UnitAction", "agent_files",
           "algo_class", "latest_checkpoint", "load_hyperparams", "make_vec_env", "residual_of",
           "residual_torque", "resolve_wrapper", "train", "wrap_for_agent", "wrap_from_spec"]
