"""Training SB3 agents on prosthenv envs: hyper-parameters, vectorised envs, evaluation, resuming.

``train`` reads ``agents/hyperparams/<algo>.yml`` (rl-zoo3 layout, one entry per env id, including
the ``env_wrapper`` that makes actions [-1, 1] or a residual), builds the vectorised env
(``DummyVecEnv`` by default: faster than ``SubprocVecEnv`` on 2 cores, ``benchmarks/vec_env.py``),
normalises observations and rewards (``VecNormalize``), logs to TensorBoard when it is installed,
checkpoints four times per run, evaluates the agent periodically with the benchmark's own metrics
(:func:`prosthenv.evaluate.run_episodes`: falls, RMSE) and keeps the best one, and resumes from the
latest checkpoint (``resume=True``).

Files in ``out``: ``model.zip`` (+ ``vecnormalize.pkl``) the final agent, ``best_model.zip`` (+
``best_vecnormalize.pkl``) the best by periodic evaluation, ``config.json`` (everything needed to load
or reproduce it), ``evaluations.json`` (the periodic evaluations), ``monitor/`` (episode returns),
``checkpoints/``, ``tb/``.
"""

from __future__ import annotations

import copy
import glob
import json
import os
import re
import time
from typing import Any

import gymnasium as gym
import numpy as np

from prosthenv.evaluate import HEADLINE_FIELDS

from .policy import ALGOS, SB3Policy, algo_class
from .wrappers import residual_of, residual_wrapper_spec, wrap_from_spec

HYPERPARAMS_DIR = os.path.join(os.path.dirname(__file__), "hyperparams")
EVAL_SEED = 1000
"""Periodic evaluation and the closing evaluation of ``prosthenv train`` use seeds 1000+, disjoint
from the leaderboard's seeds 0–99, so model selection never sees a benchmark episode."""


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


def resolve_wrapper(hp_wrapper: Any, residual: str | None, residual_scale: float | None) -> Any:
    """The env_wrapper spec to train with: the YAML's, or the ``residual``/``residual_scale`` overrides.

    ``residual=None`` keeps the YAML's wrapper (its scale overridable); ``"none"`` or ``""`` trains
    torques from scratch; a policy name trains a residual on that baseline.
    """
    yaml_name, yaml_scale = residual_of(hp_wrapper)
    if residual is None:
        if hp_wrapper is None:
            return residual_wrapper_spec(None, 1.0)
        if residual_scale is None or yaml_name is None:
            return hp_wrapper
        return residual_wrapper_spec(yaml_name, residual_scale)
    if residual in ("", "none"):
        return residual_wrapper_spec(None, 1.0)
    scale = residual_scale if residual_scale is not None else (yaml_scale if yaml_name else 0.3)
    return residual_wrapper_spec(residual, scale)


def _action_noise(hp: dict, n_actions: int) -> dict:
    """rl-zoo3's ``noise_type`` (normal | ornstein-uhlenbeck) + ``noise_std`` → SB3's ``action_noise``."""
    kind, std = hp.pop("noise_type", None), float(hp.pop("noise_std", 0.1))
    if kind is None:
        return {}
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    classes = {"normal": NormalActionNoise, "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}
    if kind not in classes:
        raise ValueError(f"noise_type must be one of {sorted(classes)}, got {kind!r}")
    return {"action_noise": classes[kind](np.zeros(n_actions), std * np.ones(n_actions))}


def make_vec_env(env_id: str, env_kwargs: dict, n_envs: int, seed: int, env_wrapper: Any,
                 vec: str = "dummy", monitor_dir: str | None = None, append_monitor: bool = False):
    """``n_envs`` copies of ``env_id`` wrapped by ``env_wrapper`` (Monitor-logged, appending to the
    existing logs when ``append_monitor``), Dummy or Subproc."""
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    import prosthenv  # noqa: F401  (registers the env ids in subprocesses too)

    if vec not in ("dummy", "subproc"):
        raise ValueError(f"vec must be 'dummy' or 'subproc', got {vec!r}")

    def wrapper(env: gym.Env) -> gym.Env:
        return wrap_from_spec(env, env_wrapper)

    cls = SubprocVecEnv if vec == "subproc" else DummyVecEnv
    return sb3_make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs, wrapper_class=wrapper,
                            vec_env_cls=cls, monitor_dir=monitor_dir,
                            monitor_kwargs={"override_existing": not append_monitor})




def _eval_key(summary: dict) -> tuple[float, float]:
    """Lower is better: fall rate first, then the summed knee + ankle RMSE."""
    rmse = (summary["rmse_knee"] or np.inf) + (summary["rmse_ankle"] or np.inf)
    return float(summary["fall_rate"]), float(rmse)


def make_benchmark_eval_callback(env_id: str, env_kwargs: dict, env_wrapper: Any, out: str, eval_freq: int,
                                 episodes: int, strides: int, seed: int = EVAL_SEED):
    """A callback evaluating the live agent every ``eval_freq`` env steps with the benchmark's metrics.

    Deterministic actions, observation statistics frozen at their current values, episodes
    ``seed + i`` of at most ``strides`` strides through :func:`prosthenv.evaluate.run_episodes`;
    appends to ``out/evaluations.json``, records ``eval/*`` scalars (TensorBoard) and saves the
    best agent (lowest fall rate, then RMSE) as ``out/best_model.zip``.
    """
    from stable_baselines3.common.callbacks import BaseCallback

    from prosthenv.evaluate import run_episodes, summarize

    class BenchmarkEval(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.log_path = os.path.join(out, "evaluations.json")
            self.history: list[dict] = []
            if os.path.exists(self.log_path):  # resuming
                with open(self.log_path) as f:
                    self.history = json.load(f)
            self.best = min((_eval_key(h) for h in self.history), default=(np.inf, np.inf))
            self._last = self.history[-1]["timesteps"] if self.history else 0
            self.env = gym.make(env_id, **{**env_kwargs, "max_strides": strides})

        def _on_step(self) -> bool:
            if self.num_timesteps - self._last >= eval_freq:
                self._last = self.num_timesteps
                self.evaluate()
            return True

        def evaluate(self) -> dict:
            venv = self.model.get_vec_normalize_env()
            rms = None if venv is None else copy.deepcopy(venv.obs_rms)
            kw = {} if venv is None else {"clip_obs": venv.clip_obs, "epsilon": venv.epsilon}
            policy = SB3Policy(self.env, model=self.model, obs_rms=rms, env_wrapper=env_wrapper, **kw)
            records, _ = run_episodes(self.env, policy, episodes, seed)
            s = summarize(records)
            row = {"timesteps": int(self.num_timesteps), "episodes": episodes, "strides": strides, "seed": seed,
                   **{k: s[k] for k in HEADLINE_FIELDS}}
            self.history.append(row)
            with open(self.log_path, "w") as f:
                json.dump(self.history, f, indent=1)
            for k in HEADLINE_FIELDS:
                if row[k] is not None:
                    self.logger.record(f"eval/{k}", row[k])
            if _eval_key(s) < self.best:
                self.best = _eval_key(s)
                self.model.save(os.path.join(out, "best_model.zip"))
                if venv is not None:
                    venv.save(os.path.join(out, "best_vecnormalize.pkl"))
            return row

        def _on_training_end(self) -> None:
            self.env.close()

    return BenchmarkEval()


def checkpoint_file(out: str, steps: int, kind: str = "") -> str:
    """``out/checkpoints/rl_model[_KIND]_<steps>_steps.zip|.pkl``: CheckpointCallback's names (kind:
    "" the model, "vecnormalize", "replay_buffer")."""
    ext = "zip" if not kind else "pkl"
    return os.path.join(out, "checkpoints", f"rl_model_{kind + '_' if kind else ''}{steps}_steps.{ext}")


def latest_checkpoint(out: str) -> tuple[str, int] | None:
    """(path, timesteps) of the newest ``out/checkpoints/rl_model_<N>_steps.zip``, or None."""
    found = []
    for p in glob.glob(os.path.join(out, "checkpoints", "rl_model_*_steps.zip")):
        m = re.search(r"rl_model_(\d+)_steps\.zip$", p)
        if m:
            found.append((int(m.group(1)), p))
    if not found:
        return None
    n, p = max(found)
    return p, n


def _save_checkpoint(model, out: str, normalize: bool) -> None:
    """A checkpoint of ``model`` now (+ VecNormalize, replay buffer), named as CheckpointCallback's."""
    n = int(model.num_timesteps)
    os.makedirs(os.path.join(out, "checkpoints"), exist_ok=True)
    model.save(checkpoint_file(out, n))
    if normalize:
        model.get_vec_normalize_env().save(checkpoint_file(out, n, "vecnormalize"))
    if getattr(model, "replay_buffer", None) is not None:
        model.save_replay_buffer(checkpoint_file(out, n, "replay_buffer"))


def _write_config(out: str, doc: dict) -> None:
    with open(os.path.join(out, "config.json"), "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")


def train(algo: str, env_id: str = "prosthenv/TransfemoralWalk-v0", env_kwargs: dict | None = None,
          timesteps: int | None = None, seed: int = 0, out: str = "runs/agent", residual: str | None = None,
          residual_scale: float | None = None, n_envs: int | None = None, vec: str = "dummy",
          progress: bool = False, eval_freq: int = 0, eval_episodes: int = 5, eval_strides: int = 20,
          resume: bool = False, torch_threads: int = 1) -> str:
    """Train ``algo`` on ``env_id`` for ``timesteps`` env steps in total; returns ``out/model.zip``.

    ``timesteps``/``n_envs`` override the YAML values; ``residual``/``residual_scale`` override its
    ``env_wrapper`` (see :func:`resolve_wrapper`); ``env_kwargs`` are laid over the YAML's
    ``env_kwargs`` (key by key, the caller's win). ``eval_freq > 0`` evaluates every ``eval_freq``
    steps. ``resume=True`` continues from the newest checkpoint in ``out`` (same algo, env and
    wrapper, else a ValueError) up to ``timesteps`` in total. ``torch_threads`` (default 1: the
    64×64 networks gain little from more, and on a 2-core machine a second thread competes with the
    env) is set for the whole process.
    """
    import torch
    from stable_baselines3.common.callbacks import CheckpointCallback
    from stable_baselines3.common.vec_env import VecNormalize

    hp = load_hyperparams(algo, env_id)
    # the YAML's env_kwargs (rl-zoo3 reads the same key) under the caller's: the caller's keys win
    env_kwargs = {**(hp.pop("env_kwargs", None) or {}), **(env_kwargs or {})}
    total = int(timesteps if timesteps is not None else hp["n_timesteps"])
    n = int(n_envs if n_envs is not None else hp.get("n_envs", 1))
    normalize = bool(hp.get("normalize", True))
    wrapper = resolve_wrapper(hp.get("env_wrapper"), residual, residual_scale)
    if total <= 0 or n <= 0:
        raise ValueError(f"timesteps and n_envs must be positive, got {total} and {n}")
    base, scale = residual_of(wrapper)
    doc = {"algo": algo, "env_id": env_id, "env_kwargs": env_kwargs, "timesteps": total, "seed": seed,
           "n_envs": n, "vec": vec, "env_wrapper": wrapper, "residual": base, "residual_scale": scale,
           "normalize": normalize, "eval": {"freq": eval_freq, "episodes": eval_episodes, "strides": eval_strides,
                                            "seed": EVAL_SEED},
           "hyperparams": dict(hp)}
    ckpt = latest_checkpoint(out) if resume else None
    if resume and ckpt is not None:
        with open(os.path.join(out, "config.json")) as f:
            old = json.load(f)
        for k in ("algo", "env_id", "env_kwargs", "env_wrapper", "n_envs", "normalize"):
            if old.get(k) != doc[k]:
                raise ValueError(f"cannot resume {out}: {k} was {old.get(k)!r}, now {doc[k]!r}")
    os.makedirs(out, exist_ok=True)
    _write_config(out, {**doc, "status": "training"})
    torch.set_num_threads(max(int(torch_threads), 1))

    # a resumed run seeds its envs past the steps already done, so it does not replay the first episodes
    venv = make_vec_env(env_id, env_kwargs, n, seed + (ckpt[1] if ckpt else 0), wrapper, vec,
                        os.path.join(out, "monitor"), append_monitor=ckpt is not None)
    cls = algo_class(algo)
    try:
        import tensorboard  # noqa: F401
        tb = os.path.join(out, "tb")
    except ImportError:
        tb = None
    if ckpt is not None:
        path, steps = ckpt
        if normalize:
            venv = VecNormalize.load(checkpoint_file(out, steps, "vecnormalize"), venv)
        model = cls.load(path, env=venv, device="cpu", tensorboard_log=tb)
        buf = checkpoint_file(out, steps, "replay_buffer")
        if hasattr(model, "load_replay_buffer") and os.path.exists(buf):
            model.load_replay_buffer(buf)
        remaining = total - int(model.num_timesteps)
    else:
        if normalize:
            venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=hp.get("gamma", 0.99))
        kw = {k: v for k, v in hp.items() if k not in ("n_timesteps", "n_envs", "normalize", "policy", "env_wrapper")}
        kw.update(_policy_kwargs(kw))  # the YAML's policy_kwargs string → dict
        kw.update(_action_noise(kw, venv.action_space.shape[0]))
        model = cls(hp.get("policy", "MlpPolicy"), venv, seed=seed, verbose=0, tensorboard_log=tb, device="cpu", **kw)
        remaining = total
    callbacks = [CheckpointCallback(save_freq=max(total // (4 * n), 1), save_path=os.path.join(out, "checkpoints"),
                                    save_vecnormalize=normalize, save_replay_buffer=algo != "ppo")]
    if eval_freq > 0:
        callbacks.append(make_benchmark_eval_callback(env_id, env_kwargs, wrapper, out, eval_freq, eval_episodes,
                                                      eval_strides))
    t0 = time.perf_counter()
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=callbacks, progress_bar=progress,
                    reset_num_timesteps=ckpt is None)
    path = os.path.join(out, "model.zip")
    model.save(path)
    if normalize:
        venv.save(os.path.join(out, "vecnormalize.pkl"))
    _save_checkpoint(model, out, normalize)  # a later resume starts from the final state
    _write_config(out, {**doc, "status": "done", "trained_timesteps": int(model.num_timesteps),
                        "wall_time_s": round(time.perf_counter() - t0, 1)})
    venv.close()
    return path
