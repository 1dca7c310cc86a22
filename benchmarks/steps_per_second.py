"""Env steps per second with a policy in the loop (`pd` by default), as a ratio to gymnasium's Walker2d-v5
(random actions), both measured in this run on this machine.

The two are measured in alternating rounds (machines here are shared and their speed drifts), and
the median of the per-round ratios is reported with every round's numbers.

    python benchmarks/steps_per_second.py [--seconds 3] [--rounds 5] [--env ID] [--policy NAME]
        [--env-kwargs JSON] [--compare JSON]

``--compare JSON`` also measures the env with those kwargs in the same rounds and reports its median speed
relative to the ``--env-kwargs`` one (e.g. ``--compare '{"terrain": "mixed"}'``: mixed terrain against flat
ground, issue 3's "within 20 %"; ``--env prosthenv/TranstibialWalk-v0 --policy pushoff --compare '{"sea": true,
"sea_command": "torque"}'``: the series-elastic device with its torque loop against the stiff drive).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import gymnasium as gym

import prosthenv  # noqa: F401
from prosthenv.baselines import make_policy


class Loop:
    """A running episode loop that can be resumed for another timed slice."""

    def __init__(self, env: gym.Env, act) -> None:
        self.env, self.act = env, act
        self.obs, _ = env.reset(seed=0)

    def rate(self, seconds: float) -> float:
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            self.obs, _, term, trunc, _ = self.env.step(self.act(self.obs))
            n += 1
            if term or trunc:
                self.obs, _ = self.env.reset()
        return n / (time.perf_counter() - t0)


def policy_loop(env_id: str, policy: str, env_kwargs: dict) -> Loop:
    """An episode loop of ``env_id`` with the registered ``policy`` acting."""
    env = gym.make(env_id, **env_kwargs)
    pol = make_policy(policy, env)
    return Loop(env, lambda o: pol.predict(o)[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="seconds per measurement slice")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--env", default="prosthenv/TransfemoralWalk-v0", help="the env id measured")
    ap.add_argument("--policy", default="pd", help="the registered policy acting")
    ap.add_argument("--env-kwargs", type=json.loads, default={}, help="kwargs of the env")
    ap.add_argument("--compare", type=json.loads, default=None,
                    help="kwargs of a second instance of the env measured in the same rounds")
    args = ap.parse_args()
    w = gym.make("Walker2d-v5")
    w.action_space.seed(0)
    walker = Loop(w, lambda o: w.action_space.sample())
    ours = policy_loop(args.env, args.policy, args.env_kwargs)
    other = None
    if args.compare is not None:
        other = policy_loop(args.env, args.policy, args.compare)
        other.rate(0.5)
    walker.rate(0.5), ours.rate(0.5)  # warm-up
    ratios, rel = [], []
    for r in range(args.rounds):
        a, b = walker.rate(args.seconds), ours.rate(args.seconds)
        ratios.append(b / a)
        line = (f"round {r}: Walker2d-v5 (random) {a:7.0f} steps/s | {args.env} ({args.policy}) {b:7.0f} steps/s"
                f" | ratio {b / a:.3f}")
        if other is not None:
            c = other.rate(args.seconds)
            rel.append(c / b)
            line += f" | compare {c:7.0f} steps/s, {c / b:.3f} of it"
        print(line, flush=True)
    print(f"env kwargs: {args.env_kwargs}")
    print(f"ratio (median of {args.rounds} rounds): {statistics.median(ratios):.3f}")
    if other is not None:
        print(f"compare kwargs: {args.compare}: median {statistics.median(rel):.3f} of the env-kwargs speed")


if __name__ == "__main__":
    main()
