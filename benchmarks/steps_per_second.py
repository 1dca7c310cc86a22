"""Env steps per second with `pd` in the loop, as a ratio to gymnasium's Walker2d-v5 (random
actions), both measured in this run on this machine.

    python benchmarks/steps_per_second.py [--seconds 10]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym

import prosthenv  # noqa: F401
from prosthenv.baselines import make_policy


def rate(env, act, seconds: float) -> float:
    obs, _ = env.reset(seed=0)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        obs, _, term, trunc, _ = env.step(act(obs))
        n += 1
        if term or trunc:
            obs, _ = env.reset()
    return n / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args()
    w = gym.make("Walker2d-v5")
    w.action_space.seed(0)
    ref = rate(w, lambda o: w.action_space.sample(), args.seconds)
    env = gym.make("prosthenv/TransfemoralWalk-v0")
    pd = make_policy("pd", env)
    ours = rate(env, lambda o: pd.predict(o)[0], args.seconds)
    print(f"Walker2d-v5 (random actions): {ref:8.0f} steps/s")
    print(f"TransfemoralWalk-v0 (pd):     {ours:8.0f} steps/s")
    print(f"ratio: {ours / ref:.3f}")


if __name__ == "__main__":
    main()
