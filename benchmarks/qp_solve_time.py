"""QP solve time of the ID-CLF-QP family: p50 / p99 microseconds per solve (data update + osqp solve).

    python benchmarks/qp_solve_time.py [--strides 10] [--subject S1]

Each variant walks one seeded episode; every control step's solve is timed by the policy itself
(``prosthenv.qp.DenseQP.solve_time_us``, reported through ``last_diagnostics``). The virtual human's
own QP is timed alongside as the in-run reference (same machine, same moment). Wall-clock times on a
shared machine are noisy: compare the ratios, rerun for the spread.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import prosthenv  # noqa: F401
from prosthenv.baselines import make_policy, policy_env_kwargs

VARIANTS = ("idclfqp-sensor", "idclfqp-nosensor", "idclfqp-forceest", "idclfqp-ess", "idclfqp-oracle")


def measure(policy: str, subject: str, strides: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject=subject, max_strides=strides,
                   **policy_env_kwargs(policy))
    pol = make_policy(policy, env)
    obs, _ = env.reset(seed=seed)
    pol.reset()
    qp_us, human_us = [], []
    human = env.unwrapped.human
    while True:
        obs, _, term, trunc, _ = env.step(pol.predict(obs)[0])
        qp_us.append(pol.last_diagnostics["solve_time_us"])
        human_us.append(human._qp.solve_time_us)
        if term or trunc:
            break
    env.close()
    return np.asarray(qp_us), np.asarray(human_us)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strides", type=int, default=10)
    ap.add_argument("--subject", default="S1")
    a = ap.parse_args()
    print(f"{'policy':<20} {'solves':>7} {'p50 µs':>8} {'p99 µs':>8}   human QP p50 / p99 µs (same run)")
    for v in VARIANTS:
        t, h = measure(v, a.subject, a.strides)
        print(f"{v:<20} {t.size:>7} {np.percentile(t, 50):>8.0f} {np.percentile(t, 99):>8.0f}   "
              f"{np.percentile(h, 50):.0f} / {np.percentile(h, 99):.0f}")


if __name__ == "__main__":
    main()
