"""Does the adaptation help? ADC / AIC / RSAC on S1 flat (seeds 0–4 × 40 strides, issue 5's protocol)
with the shipped gains, with adaptation in swing only, and with adaptation off (p̂ fixed at the 10 %
wrong p̂(0)): fall rate, knee/ankle RMSE and the final ‖p̂ − p‖/‖p‖ per seed.

    python scripts/adaptation_ablation.py [--laws adc,aic,rsac] [--seeds 5] [--strides 40] [--out FILE.json]

Gain sweeps on training seeds (how AIC's γ were chosen, results/STATUS.md): ``--stance-gamma`` /
``--swing-gamma`` replace the law's γ before the variant is applied, ``--first-seed`` moves the seeds, e.g.

    python scripts/adaptation_ablation.py --laws aic --variants shipped --swing-gamma 1000 --first-seed 100 --seeds 10 --strides 100
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace

import gymnasium as gym

import prosthenv  # noqa: F401
from prosthenv.baselines.adaptive import LAWS, AdaptivePolicy
from prosthenv.evaluate import run_episodes, summarize, write_json

VARIANTS = {
    "shipped": lambda c: c,
    "swing-only": lambda c: replace(c, stance=replace(c.stance, gamma=math.inf)),
    "off": lambda c: replace(c, stance=replace(c.stance, gamma=math.inf), swing=replace(c.swing, gamma=math.inf)),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--laws", default="adc,aic,rsac")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--strides", type=int, default=40)
    ap.add_argument("--out", default="")
    ap.add_argument("--first-seed", type=int, default=0, help="seeds first-seed … first-seed + seeds − 1 (training: ≥ 100)")
    ap.add_argument("--stance-gamma", type=float, default=None, help="replace the law's stance γ ('inf': no adaptation)")
    ap.add_argument("--swing-gamma", type=float, default=None, help="replace the law's swing γ")
    args = ap.parse_args()
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject="S1", max_strides=args.strides)
    rows = []
    print("| law | adaptation | fall rate | strides per seed | knee RMSE | ankle RMSE | final ‖p̂−p‖/‖p‖ per seed |")
    print("|---|---|---|---|---|---|---|")
    for law in args.laws.split(","):
        for variant in args.variants.split(","):
            base = LAWS[law]
            if args.stance_gamma is not None:
                base = replace(base, stance=replace(base.stance, gamma=args.stance_gamma))
            if args.swing_gamma is not None:
                base = replace(base, swing=replace(base.swing, gamma=args.swing_gamma))
            policy = AdaptivePolicy(env, VARIANTS[variant](base))
            records, errors = [], []
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                records += run_episodes(env, policy, 1, seed)[0]
                errors.append(round(policy.last_diagnostics["param_error"], 3))
            s = summarize(records)
            row = {"law": law, "variant": variant, "fall_rate": s["fall_rate"], "rmse_knee": s["rmse_knee"],
                   "rmse_ankle": s["rmse_ankle"], "strides": [r["strides"] for r in records], "param_error": errors}
            rows.append(row)
            print(f"| {law} | {variant} | {s['fall_rate']:.2f} | {row['strides']} | {s['rmse_knee']:.4f} | "
                  f"{s['rmse_ankle']:.4f} | {errors} |", flush=True)
    env.close()
    if args.out:
        write_json(rows, args.out)


if __name__ == "__main__":
    main()
