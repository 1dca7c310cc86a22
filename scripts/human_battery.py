"""Diagnostic: how a change of the virtual human moves every controller family — falls, speed and tracking.

Runs one battery of seeded episodes for a ``human_config`` (a JSON dict of :class:`prosthenv.human.HumanConfig`
overrides of the *current* defaults; ``{}`` is the shipped human) and prints, per row, the falls, the mean
speed and the mean knee / ankle RMSE (all phases, rad) over its episodes:

* transfemoral flat ground, S1: ``pd``, the ID-CLF-QP variants, the Azimi family, ``vi-tuned`` and
  ``impedance-fsm-tuned``; S2: ``pd`` and ``idclfqp-sensor``;
* ``pd-mode`` on +3°, −8°, ±2 cm rough ground, the 0.04 sin(2x) profile and grass;
* transtibial: ``pd`` flat, ``pushoff`` on the sine profile, ``rmraic-pushoff`` flat and sine.

Seeds start at ``--first-seed`` (200 by default: never the benchmark's 0–19, and not the training seeds
100+ that :mod:`scripts.tune_human` searches on). A human change is re-run everywhere when it lands (every
run's code fingerprint covers the human), so this battery is the cheap look before that:

    python scripts/human_battery.py --out /tmp/base.json
    python scripts/human_battery.py --human-config '{"fp_ki": 0.5}' --out /tmp/fp_ki.json

Two worker processes; about 7 minutes per human on the 2-core development machine. Nothing in the package
imports it, and no benchmark number comes from it (results/STATUS.md "Stop 36").
"""

from __future__ import annotations

import argparse
import json
from multiprocessing import Pool

import numpy as np

TF, TT = "prosthenv/TransfemoralWalk-v0", "prosthenv/TranstibialWalk-v0"
_INTENT = {"obs_mode": "intent"}
#: (row, env id, policy, env kwargs (S1 unless they say otherwise), episodes, strides)
ROWS: list[tuple[str, str, str, dict, int, int]] = [
    *[(f"tf_{p}", TF, p, {}, 4, 30) for p in ("pd", "idclfqp-sensor", "idclfqp-nosensor", "idclfqp-forceest", "adc",
                                              "aic", "rsac", "rsc", "rpc", "vi-tuned", "impedance-fsm-tuned")],
    *[(f"tfS2_{p}", TF, p, {"subject": "S2"}, 4, 30) for p in ("pd", "idclfqp-sensor")],
    ("pdm_up3", TF, "pd-mode", {**_INTENT, "terrain": {"type": "slope", "angle_deg": 3}}, 4, 30),
    ("pdm_dn8", TF, "pd-mode", {**_INTENT, "terrain": {"type": "slope", "angle_deg": -8}}, 4, 30),
    ("pdm_rough", TF, "pd-mode", {**_INTENT, "terrain": {"type": "rough", "amplitude_m": 0.02}}, 4, 30),
    ("pdm_sine", TF, "pd-mode", {**_INTENT, "terrain": {"type": "heidarzadeh"}}, 4, 30),
    ("pdm_grass", TF, "pd-mode", {**_INTENT, "surface": "grass"}, 4, 30),
    ("tt_pd", TT, "pd", {}, 4, 20),
    ("tt_pushoff_sine", TT, "pushoff", {"terrain": {"type": "heidarzadeh"}}, 4, 20),
    ("tt_rmp_flat", TT, "rmraic-pushoff", {}, 4, 20),
    ("tt_rmp_sine", TT, "rmraic-pushoff", {"terrain": {"type": "heidarzadeh"}}, 4, 20),
]


def run_one(task: tuple) -> tuple:
    """One seeded episode of one row: (row, fell, speed, knee RMSE, ankle RMSE)."""
    human, (name, env_id, policy, kwargs, _episodes, strides), seed = task
    import gymnasium as gym

    import prosthenv  # noqa: F401  (registers the env ids)
    from prosthenv.baselines import make_policy
    from prosthenv.evaluate import run_episode

    env = gym.make(env_id, **{"subject": "S1", **kwargs, "human_config": human, "max_strides": strides})
    r = run_episode(env, make_policy(policy, env), seed)
    env.close()
    return name, bool(r["fell"]), r["speed_mps"], r["rmse"]["knee"]["all"], r["rmse"]["ankle"]["all"]


def summarise(results: list[tuple]) -> dict:
    """Per row: falls, episodes, mean speed and mean knee / ankle RMSE."""
    out = {}
    for name, *_ in ROWS:
        rows = [r for r in results if r[0] == name]
        mean = lambda k: round(float(np.mean([r[k] for r in rows])), 4)  # noqa: E731
        out[name] = {"falls": sum(r[1] for r in rows), "n": len(rows), "v": mean(2), "knee": mean(3), "ankle": mean(4)}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--human-config", type=json.loads, default={}, help="HumanConfig overrides, as JSON")
    ap.add_argument("--first-seed", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True, help="JSON file for the per-row summary")
    args = ap.parse_args()
    tasks = [(args.human_config, row, args.first_seed + k) for row in ROWS for k in range(row[4])]
    with Pool(args.workers) as pool:
        summary = summarise(pool.map(run_one, tasks, chunksize=1))
    for name, s in summary.items():
        print(f"{name:24s} falls {s['falls']}/{s['n']}  v {s['v']:.2f}  knee {s['knee']:.4f}  ankle {s['ankle']:.4f}")
    with open(args.out, "w") as f:
        json.dump({"human_config": args.human_config, "first_seed": args.first_seed, "rows": summary}, f, indent=1)


if __name__ == "__main__":
    main()
