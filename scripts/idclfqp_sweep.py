"""Sweep one :class:`IDCLFQPConfig` field of an ID-CLF-QP variant (ε, the force window N, ESS ε̄, …).

    python scripts/idclfqp_sweep.py --variant sensor --field eps --values 0.03,0.02,0.015,0.01
                                    [--subject S1] [--seeds 3] [--strides 20] [--out FILE.json]

Each value runs ``--seeds`` seeded episodes (seeds 0…) of at most ``--strides`` strides through the
benchmark's own loop (:func:`prosthenv.evaluate.run_episodes`); prints fall rate, RMSE (knee / ankle,
stance / swing), speed and the fraction of steps with the CLF relaxation active.
"""

from __future__ import annotations

import argparse
import dataclasses

import gymnasium as gym

import prosthenv  # noqa: F401
from prosthenv.baselines.idclfqp import IDCLFQPConfig, IDCLFQPPolicy
from prosthenv.evaluate import run_episodes, summarize, write_json

FIELDS = {f.name: f.type for f in dataclasses.fields(IDCLFQPConfig)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="sensor")
    ap.add_argument("--field", required=True, help=f"one of {sorted(FIELDS)}")
    ap.add_argument("--values", required=True, help="comma-separated numbers")
    ap.add_argument("--subject", default="S1")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--strides", type=int, default=20)
    ap.add_argument("--out", default="")
    args = ap.parse_args()
    if args.field not in FIELDS or args.field == "variant":
        raise SystemExit(f"unknown or non-numeric field {args.field!r}; allowed: {sorted(set(FIELDS) - {'variant'})}")
    cast = int if args.field == "window" else float
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject=args.subject, max_strides=args.strides)
    rows = []
    print(f"| {args.field} | fall rate | strides | RMSE knee / ankle | knee stance / swing | ankle stance / swing "
          "| speed | CLF relaxation active |")
    print("|---|---|---|---|---|---|---|---|")
    for raw in args.values.split(","):
        value = cast(raw)
        config = dataclasses.replace(IDCLFQPConfig(variant=args.variant), **{args.field: value})
        records, _ = run_episodes(env, IDCLFQPPolicy(env, config), args.seeds, 0)
        s = summarize(records)
        row = {"field": args.field, "value": value, "variant": args.variant, "subject": args.subject,
               "seeds": args.seeds, "strides": args.strides, "strides_per_episode": [r["strides"] for r in records],
               **{k: s[k] for k in ("fall_rate", "rmse_knee", "rmse_ankle", "rmse_knee_stance", "rmse_knee_swing",
                                    "rmse_ankle_stance", "rmse_ankle_swing", "speed_mps", "clf_relaxation_active")}}
        rows.append(row)
        print(f"| {value:g} | {s['fall_rate']:.2f} | {row['strides_per_episode']} | {s['rmse_knee']:.4f} / "
              f"{s['rmse_ankle']:.4f} | {s['rmse_knee_stance']:.3f} / {s['rmse_knee_swing']:.3f} | "
              f"{s['rmse_ankle_stance']:.3f} / {s['rmse_ankle_swing']:.3f} | {s['speed_mps']:.2f} | "
              f"{s['clf_relaxation_active'] or 0:.2f} |", flush=True)
    env.close()
    if args.out:
        write_json(rows, args.out)


if __name__ == "__main__":
    main()
