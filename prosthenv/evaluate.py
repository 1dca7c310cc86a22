"""Evaluation protocol: N seeded episodes of one policy on one env → one JSON document.

Aggregates (:func:`summarize`): means over episodes; RMSE pooled as the root of the mean per-episode
MSE; 95 % confidence intervals over seeds in ``summary["ci95"]`` — Student-t intervals of the
episode means for continuous metrics (``[mean, mean]`` for a single episode) and the Wilson score
interval for the fall rate. Gait-cycle curves (``doc["gait_cycle"]``): mean ± sd per phase bin over
all strides of all episodes. Metric definitions: :mod:`prosthenv.metrics`.
"""

from __future__ import annotations

import json
import platform
import sys
from typing import Any

import gymnasium as gym
import numpy as np

import prosthenv
from prosthenv.metrics import GAIT_BINS, GAIT_FIELDS, EpisodeMetrics, empty_gait_cycle

CI_METRICS = ("strides", "distance_m", "speed_mps", "cost_of_transport", "knee_all", "ankle_all")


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
        m.add(info, getattr(policy, "last_diagnostics", None))
        if terminated or truncated:
            break
    return {"seed": seed, **m.summary(info, fell=bool(terminated))}


def run_episodes(env: gym.Env, policy, episodes: int, seed: int, progress: bool = False) -> tuple[list, list]:
    """Episodes ``seed + i`` of ``policy`` on ``env``: (metric records, per-episode gait cycles).

    The one evaluation loop: :func:`evaluate` and the agents' periodic evaluation both call it.
    """
    records, cycles = [], []
    for i in range(episodes):
        records.append(run_episode(env, policy, seed + i))
        cycles.append(records[-1].pop("gait_cycle"))
        if progress:
            r = records[-1]
            print(f"  episode {i + 1}/{episodes} seed={r['seed']} strides={r['strides']} fell={r['fell']} "
                  f"speed={r['speed_mps']:.3f} m/s", file=sys.stderr, flush=True)
    return records, cycles


def _mean(values: list[float | None]) -> float | None:
    vals = [v for v in values if v is not None]
    return float(np.mean(vals)) if vals else None


def t_interval(values: list[float], level: float = 0.95, lower: float | None = 0.0) -> list[float] | None:
    """Student-t confidence interval of the mean of ``values`` (``[m, m]`` for one value), its lower end
    clipped at ``lower`` (every metric in ``CI_METRICS`` but speed is non-negative)."""
    from scipy import stats

    x = np.asarray([v for v in values if v is not None], dtype=float)
    if x.size == 0:
        return None
    m = float(x.mean())
    if x.size == 1:
        return [m, m]
    h = float(stats.t.ppf(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size))
    return [m - h if lower is None else max(m - h, lower), m + h]


def wilson_interval(k: int, n: int, z: float = 1.959964) -> list[float]:
    """Wilson score interval of a proportion ``k / n`` (fall rate)."""
    if n == 0:
        return [0.0, 1.0]
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return [float(max(c - h, 0.0)), float(min(c + h, 1.0))]


def _field(e: dict, name: str):
    if name.endswith("_all"):
        return e["rmse"][name[:-4]]["all"]
    return e.get(name)


def merge_gait_cycles(cycles: list[dict]) -> dict:
    """Sum per-episode gait-cycle accumulators and turn them into mean / sd per phase bin."""
    tot = empty_gait_cycle()
    for c in cycles:
        for k, v in c.items():
            tot[k] = [a + b for a, b in zip(tot[k], v)]
    n = np.asarray(tot["n"], dtype=float)
    out: dict[str, Any] = {"bins": GAIT_BINS, "phase": ((np.arange(GAIT_BINS) + 0.5) / GAIT_BINS).tolist(),
                           "n": tot["n"]}
    with np.errstate(invalid="ignore", divide="ignore"):
        for k in GAIT_FIELDS:
            mean = np.asarray(tot[f"{k}_sum"]) / n
            var = np.maximum(np.asarray(tot[f"{k}_sq"]) / n - mean**2, 0.0)
            out[f"{k}_mean"] = [None if not np.isfinite(v) else float(v) for v in mean]
            out[f"{k}_sd"] = [None if not np.isfinite(v) else float(v) for v in np.sqrt(var)]
    return out


HEADLINE_FIELDS = ("fall_rate", "strides_mean", "rmse_knee", "rmse_ankle", "speed_mps")
"""The summary fields a short table reports (periodic agent evaluation, the terrain table)."""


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
        "torque_peak_knee": _mean([e["torque_peak"][0] for e in episodes]),
        "torque_peak_ankle": _mean([e["torque_peak"][1] for e in episodes]),
        "distance_m": _mean([e["distance_m"] for e in episodes]),
        "distance_before_fall_m": _mean([e["distance_m"] for e in episodes if e["fell"]]),
        "strides_before_fall": _mean([e["strides"] for e in episodes if e["fell"]]),
        "positive_work_j": _mean([e["positive_work_j"] for e in episodes]),
        "cost_of_transport": _mean([e["cost_of_transport"] for e in episodes]),
        "clf_relaxation_active": _mean([e.get("clf_relaxation_active") for e in episodes]),
        "clf_violation_per_stride": _mean([e.get("clf_violation_per_stride") for e in episodes]),
        "solve_time_us_p50": _mean([e.get("solve_time_us_p50") for e in episodes]),
        "solve_time_us_p99": _mean([e.get("solve_time_us_p99") for e in episodes]),
        "ci95": {"fall_rate": wilson_interval(sum(e["fell"] for e in episodes), len(episodes)),
                 **{k: t_interval([_field(e, k) for e in episodes], lower=None if k == "speed_mps" else 0.0)
                    for k in CI_METRICS}},
    }


def evaluate(policy_name: str, env_id: str, env_kwargs: dict[str, Any] | None = None, episodes: int = 5,
             strides: int = 100, seed: int = 0, progress: bool = False) -> dict:
    """Run ``episodes`` episodes (episode i seeded ``seed + i``) of at most ``strides`` strides."""
    from prosthenv.baselines import POLICY_ENV_KWARGS, list_policies, make_policy, supports

    if not supports(policy_name, env_id, env_kwargs):
        ok = [p for p in list_policies() if supports(p, env_id, env_kwargs)]
        raise ValueError(f"policy {policy_name!r} does not run on {env_id} with {env_kwargs or {}}; "
                         f"policies that do: {ok}")
    kwargs = {**POLICY_ENV_KWARGS.get(policy_name, {}), **(env_kwargs or {})}
    kwargs["max_strides"] = strides
    env = gym.make(env_id, **kwargs)
    try:
        records, cycles = run_episodes(env, make_policy(policy_name, env), episodes, seed, progress)
        target_speed = float(env.unwrapped.reference.speed)
    finally:
        env.close()
    return {"policy": policy_name, "env_id": env_id, "env_kwargs": env_kwargs or {}, "strides": strides,
            "seeds": [seed + i for i in range(episodes)], "versions": versions(),
            "protocol": {"name": "flat-v0", "episode_seed": "seed + i", "max_strides": strides},
            "target_speed_mps": target_speed, "episodes": records, "summary": summarize(records),
            "gait_cycle": merge_gait_cycles(cycles)}


def write_json(doc: dict | list, path: str) -> None:
    """``doc`` as indented JSON at ``path`` (evaluation documents, script result tables)."""
    with open(path, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
