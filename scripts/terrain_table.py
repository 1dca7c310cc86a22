"""Issue 3's acceptance table: a policy on every terrain condition (S1, 20 seeded episodes × 30 strides).

    python scripts/terrain_table.py [--policy pd-mode] [--conditions slope+8,stairs_up,...]
                                    [--episodes 20] [--strides 30] [--seed 0] [--out results/terrain/pd-mode.json]

One :func:`prosthenv.evaluate.evaluate` call per condition — the same as ``prosthenv evaluate --policy P
--env-kwargs '{"subject": "S1", ...condition}' --episodes 20 --strides 30 --seed 0``. Mode-aware policies
(names ending in ``-mode``) get ``obs_mode="intent"``. Prints a markdown table as it goes; ``--out`` keeps
the summaries (merged into an existing file, so conditions can be run in parallel processes), each with
the policy's code fingerprint (:func:`prosthenv.fingerprint.code_fingerprint`; rows written before stop 23
have none). ``--stale-only`` runs only the conditions whose row in ``--out`` is missing or was made by other
code, so a table is brought up to date after a change without re-running what did not change.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from prosthenv.evaluate import HEADLINE_FIELDS, evaluate, write_json
from prosthenv.fingerprint import code_fingerprint

ENV_ID = "prosthenv/TransfemoralWalk-v0"
CONDITIONS: dict[str, dict] = {
    "slope+8": {"terrain": {"type": "slope", "angle_deg": 8}},
    "slope-8": {"terrain": {"type": "slope", "angle_deg": -8}},
    "slope+3": {"terrain": {"type": "slope", "angle_deg": 3}},
    "slope-3": {"terrain": {"type": "slope", "angle_deg": -3}},
    "stairs_up": {"terrain": {"type": "stairs", "rise_m": 0.15, "direction": "up"}},
    "stairs_down": {"terrain": {"type": "stairs", "rise_m": 0.15, "direction": "down"}},
    "rough": {"terrain": {"type": "rough", "amplitude_m": 0.02}},
    "heidarzadeh": {"terrain": "heidarzadeh"},
    "rubber_floor": {"surface": "rubber_floor"},
    "track": {"surface": "track"},
    "grass": {"surface": "grass"},
    "sidewalk": {"surface": "sidewalk"},
    "mixed": {"terrain": "mixed"},
}


def current_rows(rows: dict, names: list[str], code: str, episodes: int = 20, strides: int = 30, seed: int = 0,
                 subject: str = "S1") -> list[str]:
    """The conditions of ``names`` whose row in ``rows`` (one policy's table) was made by code with fingerprint
    ``code`` and with these settings — the rows ``--stale-only`` skips."""
    settings = {"episodes": episodes, "strides": strides, "seed": seed}
    return [n for n in names if rows.get(n, {}).get("code_fingerprint") == code
            and all(rows[n].get(k) == v for k, v in settings.items())
            and rows[n].get("env_kwargs", {}).get("subject") == subject]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", default="pd-mode")
    ap.add_argument("--conditions", default=",".join(CONDITIONS))
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--strides", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--subject", default="S1")
    ap.add_argument("--out", default="")
    ap.add_argument("--stale-only", action="store_true",
                    help="skip conditions whose row in --out was made by the current code with these settings")
    args = ap.parse_args()
    names = args.conditions.split(",")
    unknown = [n for n in names if n not in CONDITIONS]
    if unknown:
        raise SystemExit(f"unknown conditions {unknown}; allowed: {sorted(CONDITIONS)}")
    code = code_fingerprint(args.policy, ENV_ID)
    if args.stale_only:
        if not args.out:
            raise SystemExit("--stale-only needs --out (the table whose rows are checked)")
        rows = {}
        if os.path.exists(args.out):
            with open(args.out) as f:
                rows = json.load(f).get(args.policy, {})
        current = current_rows(rows, names, code, args.episodes, args.strides, args.seed, args.subject)
        if current:
            print(f"current (skipped): {', '.join(current)}")
        names = [n for n in names if n not in current]
    print("| condition | fall rate | strides (mean) | RMSE knee / ankle (rad) | speed (m/s) | wall s |")
    print("|---|---|---|---|---|---|")
    for name in names:
        t0 = time.time()
        kwargs = {"subject": args.subject, **CONDITIONS[name]}
        if args.policy.endswith("-mode"):
            kwargs["obs_mode"] = "intent"
        d = evaluate(args.policy, ENV_ID, kwargs, args.episodes, args.strides, args.seed)
        s = d["summary"]
        row = {k: s[k] for k in HEADLINE_FIELDS}
        row.update(env_kwargs=kwargs, episodes=args.episodes, strides=args.strides, seed=args.seed,
                   strides_per_episode=[e["strides"] for e in d["episodes"]], versions=d["versions"],
                   code_fingerprint=code)
        print(f"| {name} | {s['fall_rate']:.2f} | {s['strides_mean']:.1f} | {s['rmse_knee']:.3f} / "
              f"{s['rmse_ankle']:.3f} | {s['speed_mps']:.2f} | {time.time() - t0:.0f} |", flush=True)
        if args.out:  # read just before writing, so parallel runs on other conditions are kept
            doc = {}
            if os.path.exists(args.out):
                with open(args.out) as f:
                    doc = json.load(f)
            doc.setdefault(args.policy, {})[name] = row
            os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
            write_json(doc, args.out)


if __name__ == "__main__":
    main()
