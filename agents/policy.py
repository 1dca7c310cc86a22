"""A trained SB3 agent as a benchmark policy (``make_policy("sb3:PATH.zip", env)``).

Reads what ``prosthenv train`` writes (``DIR/model.zip`` + ``DIR/config.json`` [+ ``vecnormalize.pkl``])
and what rl-zoo3 writes (``logs/ALGO/ENV_N/ENV.zip`` + ``ENV/config.yml``, ``ENV/args.yml``
[+ ``ENV/vecnormalize.pkl``]), so agents and baselines are evaluated by one code path.
"""

from __future__ import annotations

import json
import os
import pickle
from typing import Any

import gymnasium as gym
import numpy as np

from .wrappers import parse_wrapper_spec, residual_of, residual_torque

ALGOS = ("ppo", "sac", "td3")


def algo_class(algo: str):
    """The SB3 class of ``algo`` (ppo, sac, td3)."""
    import stable_baselines3 as sb3

    classes = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}
    if algo not in classes:
        raise ValueError(f"unknown algorithm {algo!r}; allowed: {ALGOS}")
    return classes[algo]


def _zoo_yaml(path: str) -> dict:
    """rl-zoo3's ``config.yml``/``args.yml`` (an OrderedDict dump) as a dict, without an unsafe loader."""
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    def ordered(loader, node):
        pairs = loader.construct_sequence(node.value[0], deep=True) if node.value else []
        return {k: v for k, v in pairs}

    Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict", ordered)
    with open(path) as f:
        return yaml.load(f, Loader=Loader)  # noqa: S506 (SafeLoader subclass)


def agent_files(path: str) -> dict[str, Any]:
    """Locate the config of the agent saved at ``path``: {"algo", "env_wrapper", "normalize", "vecnormalize"}."""
    folder = os.path.dirname(os.path.abspath(path))
    ours = os.path.join(folder, "config.json")
    stem = os.path.splitext(os.path.abspath(path))[0]
    zoo_cfg, zoo_args = os.path.join(stem, "config.yml"), os.path.join(stem, "args.yml")
    if not os.path.exists(path):
        raise ValueError(f"sb3 policy: no file {path}")
    if os.path.exists(ours):
        with open(ours) as f:
            cfg = json.load(f)
        wrapper = cfg.get("env_wrapper")
        if wrapper is None:  # configs written before env_wrapper was recorded
            wrapper = ([{"prosthenv.agents.ResidualAction": {"baseline": cfg["residual"],
                                                             "scale": cfg["residual_scale"]}}]
                       if cfg.get("residual") else ["prosthenv.agents.UnitAction"])
        vn = os.path.join(folder, os.path.basename(stem).replace("model", "vecnormalize") + ".pkl")
        if not os.path.exists(vn):
            vn = os.path.join(folder, "vecnormalize.pkl")
        return {"algo": cfg["algo"], "env_wrapper": wrapper, "normalize": bool(cfg.get("normalize")),
                "vecnormalize": vn, "config": cfg}
    if os.path.exists(zoo_cfg) and os.path.exists(zoo_args):
        hp, args = _zoo_yaml(zoo_cfg), _zoo_yaml(zoo_args)
        return {"algo": args["algo"], "env_wrapper": hp.get("env_wrapper"), "normalize": bool(hp.get("normalize")),
                "vecnormalize": os.path.join(stem, "vecnormalize.pkl"), "config": {"algo": args["algo"], **hp}}
    raise ValueError(f"sb3 policy: need {ours} (as written by `prosthenv train`) or {zoo_cfg} and {zoo_args} "
                     "(as written by rl-zoo3) beside the model")


class SB3Policy:
    """A trained agent as a policy: observation normalisation, the agent, the shared action map."""

    def __init__(self, env: gym.Env, path: str | None = None, *, model=None, obs_rms=None, clip_obs: float = 10.0,
                 epsilon: float = 1e-8, env_wrapper: Any = None) -> None:
        """Load from ``path``, or wrap a live ``model`` (periodic evaluation during training)."""
        if path is not None:
            files = agent_files(path)
            self.cfg = files["config"]
            model = algo_class(files["algo"]).load(path, device="cpu")
            env_wrapper = files["env_wrapper"]
            if files["normalize"] and os.path.exists(files["vecnormalize"]):
                with open(files["vecnormalize"], "rb") as f:
                    v = pickle.load(f)
                obs_rms, clip_obs, epsilon = v.obs_rms, v.clip_obs, v.epsilon
        elif model is None:
            raise ValueError("SB3Policy needs a path or a model")
        else:
            self.cfg = {}
        self.model, self.obs_rms, self.clip, self.eps = model, obs_rms, float(clip_obs), float(epsilon)
        self.tau_max = np.asarray(env.unwrapped.torque_limit, dtype=np.float64)
        # no action wrapper (an rl-zoo3 YAML without env_wrapper): the agent acted in torque units
        self.raw = not parse_wrapper_spec(env_wrapper)
        name, self.scale = residual_of(env_wrapper)
        self.residual = None
        if name:
            from prosthenv.baselines import make_policy

            self.residual = make_policy(name, env)

    def reset(self) -> None:
        if self.residual is not None:
            self.residual.reset()

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        o = np.asarray(observation, dtype=np.float64)
        x = o if self.obs_rms is None else np.clip((o - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.eps),
                                                   -self.clip, self.clip)
        a, _ = self.model.predict(x.astype(np.float32), deterministic=deterministic)
        if self.raw:
            return np.clip(a, -self.tau_max, self.tau_max).astype(np.float32), state
        base = np.zeros_like(self.tau_max) if self.residual is None else self.residual.predict(observation)[0]
        return residual_torque(base, a, self.scale, self.tau_max), state
