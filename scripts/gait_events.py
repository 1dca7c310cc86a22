"""Support pattern of a walk: double support, single support and flight (no foot on the ground).

A human walk always has a foot on the ground and two double-support periods per stride (about 20 % of
the cycle at normal speed); a flight phase is running. This diagnosis tool measures, per policy and
subject, over the control steps after the first two strides of seeded episodes on flat ground:

* ``flight``: fraction of control steps in which neither foot carries ``LOAD_FRAC`` of body weight
  (vertical ground force from the simulator's contact solver), with the number of flights per stride
  and their median duration;
* ``double``: fraction of steps in which both feet carry it;
* ``sound_landing``: the device's gait phase s (0 = prosthetic heel strike, :mod:`prosthenv.phase`) at
  which the sound foot lands (first load after an unloaded period; median) — the reference walk lands
  it at 0.50, and the prosthesis toes off at 0.62.

    python scripts/gait_events.py --policies pd,idclfqp-sensor --subjects S1,S2 --seeds 5 --strides 20
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from trace_episode import episode  # noqa: E402  (scripts/ is not a package)

LOAD_FRAC = 0.02  # of body weight: a foot carrying less is unloaded
SKIP_STRIDES = 2  # the start transient


def support_pattern(policy: str, subject: str, seed: int, strides: int,
                    env_id: str = "prosthenv/TransfemoralWalk-v0") -> dict:
    """One seeded episode's support statistics (see the module docstring)."""
    n = flight = double = flights = 0
    durations, landings, run = [], [], 0
    sound_prev, fell, done = True, False, 0
    for u, _pol, info in episode(policy, env_id, {"subject": subject}, seed, strides):
        f = u._contacts.force[:, 1]
        load = LOAD_FRAC * info["weight"]
        sound, pros = f[:2].sum() > load, f[2:].sum() > load
        fell, done = bool(info["fall"]), int(info["strides"])
        if done >= SKIP_STRIDES:
            n += 1
            flight += not (sound or pros)
            double += sound and pros
            if not (sound or pros):
                run += 1
            elif run:  # a flight just ended
                flights += 1
                durations.append(run * u.dt)
                run = 0
            if sound and not sound_prev:
                landings.append(float(u.phase.s))
        sound_prev = sound
    walked = max(done - SKIP_STRIDES, 1)
    return {"policy": policy, "subject": subject, "seed": seed, "fell": fell, "strides": done, "steps": n,
            "flight": flight / max(n, 1), "double": double / max(n, 1), "flights_per_stride": flights / walked,
            "flight_ms": 1000 * float(np.median(durations)) if durations else 0.0,
            "sound_landing": float(np.median(landings)) if landings else None}


def summarise(rows: list[dict]) -> dict:
    """Mean over episodes (median of the per-episode landing phases)."""
    land = [r["sound_landing"] for r in rows if r["sound_landing"] is not None]
    return {"episodes": len(rows), "falls": sum(r["fell"] for r in rows),
            **{k: float(np.mean([r[k] for r in rows])) for k in ("flight", "double", "flights_per_stride", "flight_ms")},
            "sound_landing": float(np.median(land)) if land else None}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policies", required=True, help="comma-separated registered policy names")
    ap.add_argument("--subjects", default="S1,S2")
    ap.add_argument("--seeds", type=int, default=5, help="seeds 0 … N−1")
    ap.add_argument("--strides", type=int, default=20)
    ap.add_argument("--out", default=None, help="write the per-episode rows and summaries as JSON")
    args = ap.parse_args()
    table, rows = [], []
    for policy in args.policies.split(","):
        for subject in args.subjects.split(","):
            eps = [support_pattern(policy, subject, s, args.strides) for s in range(args.seeds)]
            rows += eps
            table.append({"policy": policy, "subject": subject, **summarise(eps)})
    print("| policy | subject | falls | flight (of steps) | flights / stride | flight ms | double support | "
          "sound landing s |")
    print("|---|---|---|---|---|---|---|---|")
    for t in table:
        land = "–" if t["sound_landing"] is None else f"{t['sound_landing']:.3f}"
        print(f"| `{t['policy']}` | {t['subject']} | {t['falls']}/{t['episodes']} | {t['flight']:.3f} | "
              f"{t['flights_per_stride']:.2f} | {t['flight_ms']:.0f} | {t['double']:.3f} | {land} |")
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"args": vars(args), "load_frac": LOAD_FRAC, "skip_strides": SKIP_STRIDES,
                       "summary": table, "episodes": rows}, f, indent=1)


if __name__ == "__main__":
    main()
