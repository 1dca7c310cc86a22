"""Diagnostic: fall rate and tracking of an Azimi et al. 2019 law under configuration overrides, on seeded episodes.

Each variant is a JSON object of :class:`prosthenv.baselines.adaptive.AdaptiveConfig` overrides; ``stance`` and
``swing`` take a dict of :class:`DomainGains` fields that replace the law's own, e.g.::

    python scripts/adaptive_sweep.py --law rpc --seed 100 --episodes 20 --strides 40 \\
        --variants '{"table II": {}, "swing lam 20": {"swing": {"lam": 20.0}}}'

prints one line per variant: falls (seed, stride of the fall), mean knee / ankle RMSE (all phases) and speed, over
episodes seeded ``seed + i`` as ``prosthenv evaluate`` seeds them.
Tune on training seeds (100 and up), never on the benchmark's 0–4 (results/STATUS.md, "Stop 38").
"""

from __future__ import annotations

import argparse
import json
from dataclasses import fields, replace

import gymnasium as gym
import numpy as np

import prosthenv  # noqa: F401  (registers the env ids)
from prosthenv.baselines.adaptive import LAW_NAMES, LAWS, AdaptiveConfig, DomainGains, make_adaptive
from prosthenv.evaluate import run_episodes


def overrides(law: str, variant: dict) -> dict:
    """AdaptiveConfig overrides, with ``stance`` / ``swing`` dicts merged into the law's own gains."""
    allowed = {f.name for f in fields(AdaptiveConfig)} - {"law"}
    gains = {f.name for f in fields(DomainGains)}
    out = {}
    for key, value in variant.items():
        if key not in allowed:
            raise SystemExit(f"unknown override {key!r}; allowed: {sorted(allowed)}")
        if key in ("stance", "swing"):
            if not (isinstance(value, dict) and set(value) <= gains):
                raise SystemExit(f"{key} takes a dict with keys from {sorted(gains)}, got {value!r}")
            value = replace(getattr(LAWS[law], key), **value)
        out[key] = value
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--law", choices=LAW_NAMES, default="rpc")
    ap.add_argument("--variants", default='{"shipped": {}}', help="JSON object: name -> overrides")
    ap.add_argument("--seed", type=int, default=100, help="episode i is seeded seed + i (training seeds: 100 and up)")
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--strides", type=int, default=40)
    ap.add_argument("--env", default="prosthenv/TransfemoralWalk-v0")
    ap.add_argument("--env-kwargs", default="{}", help="JSON object of gymnasium.make kwargs")
    a = ap.parse_args()
    env = gym.make(a.env, max_strides=a.strides, **json.loads(a.env_kwargs))
    try:
        for name, variant in json.loads(a.variants).items():
            policy = make_adaptive(a.law, **overrides(a.law, variant))(env)
            recs, _ = run_episodes(env, policy, a.episodes, a.seed)
            falls = [(r["seed"], r["strides"]) for r in recs if r["fell"]]
            knee = np.mean([r["rmse"]["knee"]["all"] for r in recs])
            ankle = np.mean([r["rmse"]["ankle"]["all"] for r in recs])
            speed = np.mean([r["speed_mps"] for r in recs])
            print(f"{a.law} {name}: falls {len(falls)}/{a.episodes} {falls} knee {knee:.4f} ankle {ankle:.4f} "
                  f"speed {speed:.3f} m/s", flush=True)
    finally:
        env.close()


if __name__ == "__main__":
    main()
