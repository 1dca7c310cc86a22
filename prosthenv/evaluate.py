"""Evaluation protocol: N seeded episodes of one policy on one env → one JSON document."""

from __future__ import annotations

import json
import platform
import sys
from typing import Any

import gymnasium as gym
import numpy as np

import prosthenv
from prosthenv.metrics import EpisodeMetrics


def versions() -> dict[str, str]:
    import mujoco
    import osqp
    import pinocchio

    return {"python": platform.python_version(), "prosthenv": prosthenv.__version__,
            "mujoco": mujoco.__version__, "gymnasium": gym.__version__, "numpy": np.__version__,
            "pinocchio": pinocchio.__version__, "osqp": osqp.__version__}


def run_episode(env: gym.Env, policy, seed: int) -> dict:
    """One episode (seeded) until a fall or truncation; returns the metrics record with the seed."""
    obs, info = env.reset(seed=seed)
    policy.reset()
    m = EpisodeMetrics()
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        m.add(info)
        if terminated or truncated:
            break
    return {"seed": seed, **m.summary(info, fell=bool(terminated))}


def _mean(values: list[float | None]) -> float | None:
    vals = [v for v in values if v is not None]
    return float(np.mean(vals)) if vals else None


def summarize(episodes: list[dict]) -> dict:
    """Aggregate episode records; RMSE pooled as the root of the mean of per-episode MSE."""
    def pooled(joint: str) -> float | None:
        vals = [e["rmse"][joint]["all"] for e in episodes if e["rmse"][joint]["all"] is not None]
        return float(np.sqrt(np.mean(np.square(vals)))) if vals else None

    return {
        "episodes": len(episodes),
        "fall_rate": float(np.mean([e["fell"] for e in episodes])),
        "strides_mean": float(np.mean([e["strides"] for e in episodes])),
        "rmse_knee": pooled("knee"), "rmse_ankle": pooled("ankle"),
        "rmse_knee_stance": _mean([e["rmse"]["knee"]["stance"] for e in episodes]),
        "rmse_knee_swing": _mean([e["rmse"]["knee"]["swing"] for e in episodes]),
        "rmse_ankle_stance": _mean([e["rmse"]["ankle"]["stance"] for e in episodes]),
        "rmse_ankle_swing": _mean([e["rmse"]["ankle"]["swing"] for e in episodes]),
        "speed_mps": _mean([e["speed_mps"] for e in episodes]),
        "stride_length_m": _mean([e["stride_length_m"] for e in episodes]),
        "peak_grf_bw": _mean([e["peak_grf_bw"] for e in episodes]),
        "peak_grf_raw_bw": _mean([e["peak_grf_raw_bw"] for e in episodes]),
        "torque_rms_knee": _mean([e["torque_rms"][0] for e in episodes]),
        "torque_rms_ankle": _mean([e["torque_rms"][1] for e in episodes]),
    }


def evaluate(policy_name: str, env_id: str, env_kwargs: dict[str, Any] | None = None, episodes: int = 5,
             strides: int = 100, seed: int = 0, progress: bool = False) -> dict:
    """Run ``episodes`` episodes (episode i seeded ``seed + i``) of at most ``strides`` strides."""
    from prosthenv.baselines import make_policy

    kwargs = dict(env_kwargs or {})
    kwargs["max_strides"] = strides
    env = gym.make(env_id, **kwargs)
    try:
        policy = make_policy(policy_name, env)
        records = []
        for i in range(episodes):
            records.append(run_episode(env, policy, seed + i))
            if progress:
                r = records[-1]
                print(f"  episode {i + 1}/{episodes} seed={r['seed']} strides={r['strides']} fell={r['fell']} "
                      f"speed={r['speed_mps']:.3f} m/s", file=sys.stderr, flush=True)
        target_speed = float(env.unwrapped.reference.speed)
    finally:
        env.close()
    return {"policy": policy_name, "env_id": env_id, "env_kwargs": env_kwargs or {}, "strides": strides,
            "seeds": [seed + i for i in range(episodes)], "versions": versions(),
            "protocol": {"name": "flat-v0", "episode_seed": "seed + i", "max_strides": strides},
            "target_speed_mps": target_speed, "episodes": records, "summary": summarize(records)}


def write_json(doc: dict, path: str) -> None:
    with open(path, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
