"""Stable-Baselines3 agents (installed as ``prosthenv.agents``): wrappers, training, loading.

* :func:`wrap_for_agent` — what an agent needs around the env: actions rescaled to [-1, 1]
  (``RescaleAction``), optionally as a *residual* on top of a baseline policy.
* :func:`train` — PPO / SAC / TD3 with hyper-parameters from the versioned YAML files in
  ``agents/hyperparams/`` (rl-zoo3 layout: one file per algorithm, keyed by env id), observation
  normalisation (``VecNormalize``), periodic evaluation, checkpoints.
* :class:`SB3Policy` — a saved agent as a policy (``make_policy("sb3:DIR/model.zip", env)``), so
  agents and baselines are evaluated by the same code path.

Reward (the env's, documented in its docstring): ``w_track · exp(−‖e‖²/σ²) + w_alive − w_effort ·
Σ(τ/τ_max)²`` — a bounded tracking term (so a fall, which ends the rewards, costs the most), a
constant alive bonus, and a small effort penalty against bang-bang torques.
"""

from __future__ import annotations

import json
import os
from typing import Any

import gymnasium as gym
import numpy as np

ALGOS = ("ppo", "sac", "td3")
HYPERPARAMS_DIR = os.path.join(os.path.dirname(__file__), "hyperparams")


def residual_torque(base: np.ndarray, action: np.ndarray, scale: float, tau_max: np.ndarray) -> np.ndarray:
    """``clip(base + scale · τ_max · clip(a, −1, 1), ±τ_max)``: the residual action map (training and
    deployment share it)."""
    a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
    return np.clip(base + scale * tau_max * a, -tau_max, tau_max).astype(np.float32)


class ResidualAction(gym.ActionWrapper):
    """Agent action ``a ∈ [-1, 1]²`` → torque ``baseline(obs) + scale · τ_max · a`` (clipped)."""

    def __init__(self, env: gym.Env, baseline: str, scale: float = 0.3) -> None:
        super().__init__(env)
        from prosthenv.baselines import make_policy

        self.baseline_name, self.scale = baseline, float(scale)
        self.baseline = make_policy(baseline, env)
        self.tau_max = env.unwrapped.torque_limit.astype(np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self._obs = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.baseline.reset()
        self._obs = obs
        return obs, info

    def step(self, action):
        obs, r, term, trunc, info = super().step(action)
        self._obs = obs
        return obs, r, term, trunc, info

    def action(self, action):
        base, _ = self.baseline.predict(self._obs)
        return residual_torque(base, action, self.scale, self.tau_max)


def wrap_for_agent(env: gym.Env, residual: str | None = None, residual_scale: float = 0.3) -> gym.Env:
    """Actions in [-1, 1]: rescaled torques, or a residual on top of the ``residual`` baseline."""
    if residual:
        return ResidualAction(env, residual, residual_scale)
    return gym.wrappers.RescaleAction(env, min_action=-np.ones(2, np.float32), max_action=np.ones(2, np.float32))


def load_hyperparams(algo: str, env_id: str) -> dict[str, Any]:
    """Hyper-parameters of ``algo`` for ``env_id`` from ``agents/hyperparams/<algo>.yml``."""
    import yaml

    if algo not in ALGOS:
        raise ValueError(f"unknown algorithm {algo!r}; allowed: {ALGOS}")
    with open(os.path.join(HYPERPARAMS_DIR, f"{algo}.yml")) as f:
        table = yaml.safe_load(f)
    if env_id not in table:
        raise ValueError(f"no {algo} hyper-parameters for {env_id!r} in hyperparams/{algo}.yml; have: {sorted(table)}")
    return dict(table[env_id])


def _policy_kwargs(hp: dict) -> dict:
    pk = hp.pop("policy_kwargs", None)
    if isinstance(pk, str):  # rl-zoo3 writes policy_kwargs as a Python expression string
        pk = eval(pk, {"dict": dict})  # noqa: S307 (our own versioned YAML)
    return {"policy_kwargs": pk} if pk else {}


def make_vec_env(env_id: str, env_kwargs: dict, n_envs: int, seed: int, residual: str | None,
                 residual_scale: float, vec: str = "dummy", monitor_dir: str | None = None):
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    import prosthenv  # noqa: F401  (registers the env ids in subprocesses too)

    def wrapper(env: gym.Env) -> gym.Env:
        return wrap_for_agent(env, residual, residual_scale)

    cls = SubprocVecEnv if vec == "subproc" else DummyVecEnv
    return sb3_make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs, wrapper_class=wrapper,
                            vec_env_cls=cls, monitor_dir=monitor_dir)


def train(algo: str, env_id: str = "prosthenv/TransfemoralWalk-v0", env_kwargs: dict | None = None,
          timesteps: int | None = None, seed: int = 0, out: str = "runs/agent", residual: str | None = None,
          residual_scale: float = 0.3, n_envs: int | None = None, vec: str = "dummy", progress: bool = False,
          eval_freq: int = 0) -> str:
    """Train ``algo`` on ``env_id``; save ``out/model.zip``, ``out/vecnormalize.pkl``, ``out/config.json``.

    Returns the model path. ``timesteps``/``n_envs`` override the YAML values.
    """
    import stable_baselines3 as sb3
    from stable_baselines3.common.callbacks import CheckpointCallback
    from stable_baselines3.common.vec_env import VecNormalize

    env_kwargs = dict(env_kwargs or {})
    hp = load_hyperparams(algo, env_id)
    total = int(timesteps if timesteps is not None else hp.pop("n_timesteps"))
    hp.pop("n_timesteps", None)
    n = int(n_envs if n_envs is not None else hp.pop("n_envs", 1))
    hp.pop("n_envs", None)
    normalize = bool(hp.pop("normalize", True))
    policy = hp.pop("policy", "MlpPolicy")
    kw = _policy_kwargs(hp)
    os.makedirs(out, exist_ok=True)
    venv = make_vec_env(env_id, env_kwargs, n, seed, residual, residual_scale, vec, os.path.join(out, "monitor"))
    if normalize:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0)
    cls = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[algo]
    try:
        import tensorboard  # noqa: F401
        tb = os.path.join(out, "tb")
    except ImportError:
        tb = None
    model = cls(policy, venv, seed=seed, verbose=0, tensorboard_log=tb, **kw, **hp)
    callbacks = [CheckpointCallback(save_freq=max(total // (4 * n), 1), save_path=os.path.join(out, "checkpoints"),
                                    save_vecnormalize=normalize)]
    model.learn(total_timesteps=total, callback=callbacks, progress_bar=progress)
    path = os.path.join(out, "model.zip")
    model.save(path)
    if normalize:
        venv.save(os.path.join(out, "vecnormalize.pkl"))
    with open(os.path.join(out, "config.json"), "w") as f:
        json.dump({"algo": algo, "env_id": env_id, "env_kwargs": env_kwargs, "timesteps": total, "seed": seed,
                   "n_envs": n, "residual": residual, "residual_scale": residual_scale, "normalize": normalize,
                   "hyperparams": load_hyperparams(algo, env_id)}, f, indent=2)
    venv.close()
    return path


class SB3Policy:
    """A trained agent (``DIR/model.zip`` + ``config.json`` [+ ``vecnormalize.pkl``]) as a policy."""

    def __init__(self, env: gym.Env, path: str) -> None:
        import pickle

        import stable_baselines3 as sb3

        folder = os.path.dirname(os.path.abspath(path))
        cfg_path = os.path.join(folder, "config.json")
        if not os.path.exists(path) or not os.path.exists(cfg_path):
            raise ValueError(f"sb3 policy: need {path} and {cfg_path} (as written by `prosthenv train`)")
        with open(cfg_path) as f:
            self.cfg = json.load(f)
        cls = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[self.cfg["algo"]]
        self.model = cls.load(path, device="cpu")
        self.obs_rms = None
        vn = os.path.join(folder, "vecnormalize.pkl")
        if self.cfg.get("normalize") and os.path.exists(vn):
            with open(vn, "rb") as f:
                v = pickle.load(f)
            self.obs_rms, self.clip, self.eps = v.obs_rms, v.clip_obs, v.epsilon
        self.tau_max = env.unwrapped.torque_limit.astype(np.float64)
        self.residual = None
        if self.cfg.get("residual"):
            from prosthenv.baselines import make_policy

            self.residual = make_policy(self.cfg["residual"], env)

    def reset(self) -> None:
        if self.residual is not None:
            self.residual.reset()

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        o = np.asarray(observation, dtype=np.float64)
        x = o if self.obs_rms is None else np.clip((o - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.eps),
                                                   -self.clip, self.clip)
        a, _ = self.model.predict(x.astype(np.float32), deterministic=deterministic)
        if self.residual is not None:
            base, _ = self.residual.predict(observation)
            return residual_torque(base, a, self.cfg["residual_scale"], self.tau_max), state
        # RescaleAction maps [-1, 1] linearly onto the symmetric [-τ_max, τ_max]: a zero base, scale 1.
        return residual_torque(np.zeros(2), a, 1.0, self.tau_max), state
