"""Vectorised-env throughput for agents: DummyVecEnv (sync, one process) vs SubprocVecEnv, with
random actions, measured in the same run (the faster one is the `prosthenv train --vec` default).

    python benchmarks/vec_env.py [--n-envs 2] [--seconds 10]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from prosthenv.agents import make_vec_env


def rate(vec: str, n_envs: int, seconds: float) -> float:
    venv = make_vec_env("prosthenv/TransfemoralWalk-v0", {}, n_envs, 0, ["prosthenv.agents.UnitAction"], vec)
    venv.reset()
    rng = np.random.default_rng(0)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        venv.step(rng.uniform(-0.2, 0.2, (n_envs, 2)).astype(np.float32))
        n += n_envs
    r = n / (time.perf_counter() - t0)
    venv.close()
    return r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-envs", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args()
    d = rate("dummy", args.n_envs, args.seconds)
    s = rate("subproc", args.n_envs, args.seconds)
    print(f"DummyVecEnv   x{args.n_envs}: {d:7.0f} env steps/s")
    print(f"SubprocVecEnv x{args.n_envs}: {s:7.0f} env steps/s  (ratio subproc/dummy {s / d:.2f})")


if __name__ == "__main__":
    main()
