"""Azimi et al. 2019 Table III for our simulator: knee RMSE and maximum disturbance tolerated (MDT).

For each policy: a flat-ground evaluation (S1, seeds 0–4, 40 strides) for the knee RMSE, then the MDT
search (:func:`prosthenv.disturbance.mdt`) for a horizontal push, a vertical push (0.01 s on the torso
at every prosthesis toe-off) and an obstacle (at every prosthesis heel strike): the largest value at
which S1 seed 0 walks ``--strides`` strides (A19: 40 steps = 20 strides) without a fall, 1 N / 1 mm
resolution. Writes ``OUT/mdt.json`` and ``OUT/table.md``.

    python scripts/mdt_table.py --out results/disturbance [--policies a,b]

``--policies`` re-runs only those rows; the other rows of an existing ``OUT/mdt.json`` are kept. Each row
records its policy's code fingerprint (:func:`prosthenv.fingerprint.code_fingerprint`; rows written before
stop 23 have none). ``--kinds obstacle`` (a comma list of ``flat``, ``push_x``, ``push_z``, ``obstacle``)
re-runs only those columns of the rows and keeps the others; each re-run column then records its own
fingerprint (the row's stays the code that made the rest of it).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from multiprocessing import Pool

POLICIES = ("rsc", "rpc", "adc", "rsac", "aic", "pd", "vi", "vi-tuned", "idclfqp-sensor")
KINDS = ("push_x", "push_z", "obstacle")
A19 = {  # A19 Table III (simulation, 40 steps): knee RMSE [rad], MDT push x / z [N], obstacle [mm]
    "rsc": (0.0124, 60, 30, 20), "rpc": (0.0111, 25, 5, 15), "adc": (0.0043, 15, 3, 15),
    "rsac": (0.0059, 35, 8, 20), "aic": (0.0037, 10, 2, 5),
}
#: Every column of a row: the undisturbed evaluation, then the disturbance kinds.
COLUMNS = ("flat",) + KINDS
ENV = "prosthenv/TransfemoralWalk-v0"
KW = {"subject": "S1"}


def _task(task: tuple) -> tuple:
    import prosthenv  # noqa: F401
    from prosthenv.disturbance import mdt
    from prosthenv.evaluate import evaluate

    kind, policy, strides = task
    t0 = time.perf_counter()
    if kind == "flat":
        s = evaluate(policy, ENV, KW, 5, 40, 0)["summary"]
        out = {"fall_rate": s["fall_rate"], "rmse_knee": s["rmse_knee"], "rmse_ankle": s["rmse_ankle"],
               "strides_mean": s["strides_mean"], "speed_mps": s["speed_mps"]}
    else:
        out = mdt(policy, kind, ENV, KW, strides=strides, episodes=1, seed=0)
    print(f"{policy} {kind}: done in {time.perf_counter() - t0:.0f} s", flush=True)
    return kind, policy, out


def table(doc: dict) -> str:
    """Markdown Table III from an ``mdt.json`` document. † : the policy fell on some of the flat seeds
    0–4 undisturbed, so its MDT (searched on seed 0, which walked) is a weak statement."""
    lines = ["| policy | falls (flat, 5×40) | knee RMSE (rad) | MDT push x (N) | MDT push z (N) | MDT obstacle (mm) "
             "| A19 sim: RMSE / x / z / obstacle |", "|---|---|---|---|---|---|---|"]
    for p, r in doc["results"].items():
        flat = r["flat"]
        mark = "" if flat["fall_rate"] == 0.0 else " †"

        def m(k: str, scale: float = 1.0) -> str:
            if flat["strides_mean"] < 2:
                return "— (falls undisturbed)"
            v = f"{r[k]['mdt'] * scale:g}"
            return (f"≥ {v}" if r[k]["capped"] else v) + mark

        ref = A19.get(p)
        ref_s = f"{ref[0]} / {ref[1]} / {ref[2]} / {ref[3]}" if ref else ""
        lines.append(f"| {p} | {flat['fall_rate']:.2f} | {flat['rmse_knee']:.4f} | {m('push_x')} | {m('push_z')} "
                     f"| {m('obstacle', 1000.0)} | {ref_s} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/disturbance")
    ap.add_argument("--strides", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--policies", default=",".join(POLICIES))
    ap.add_argument("--kinds", default=",".join(COLUMNS),
                    help="columns to (re-)run: flat (the undisturbed 5 × 40 evaluation), push_x, push_z, obstacle")
    ap.add_argument("--table-only", action="store_true", help="rewrite OUT/table.md from OUT/mdt.json")
    a = ap.parse_args()
    if a.table_only:
        with open(os.path.join(a.out, "mdt.json")) as f:
            text = table(json.load(f))
        with open(os.path.join(a.out, "table.md"), "w") as f:
            f.write(text)
        print(text)
        return
    policies = a.policies.split(",")
    kinds = a.kinds.split(",")
    unknown = sorted(set(kinds) - set(COLUMNS))
    if unknown:
        raise SystemExit(f"unknown --kinds {unknown}; allowed: {', '.join(COLUMNS)}")
    every = set(kinds) == set(COLUMNS)
    path = os.path.join(a.out, "mdt.json")
    old = None
    if os.path.exists(path):
        with open(path) as f:
            old = json.load(f)
        if old.get("strides") != a.strides or old.get("env_kwargs") != KW:
            old = None  # another protocol: its rows are not kept
    if not every and (old is None or any(p not in old["results"] for p in policies)):  # checked before any run
        raise SystemExit("--kinds re-runs columns of existing rows: run every kind for a new row first")
    tasks = [(k, p, a.strides) for p in policies for k in kinds]
    t0 = time.perf_counter()
    with Pool(a.workers) as pool:
        results = pool.map(_task, tasks, chunksize=1)
    from prosthenv.fingerprint import code_fingerprint

    fingerprints = {p: code_fingerprint(p, ENV) for p in policies}
    if every:
        doc: dict = {p: {"code_fingerprint": fingerprints[p]} for p in policies}  # which code made the row
    else:  # the row keeps its other columns; a re-run column says which code made it
        doc = {p: dict(old["results"][p]) for p in policies}
    for kind, p, out in results:
        doc[p][kind] = out if every else {**out, "code_fingerprint": fingerprints[p]}
    command = f"python scripts/mdt_table.py --out {a.out} --strides {a.strides}"
    doc_all = {"env_id": ENV, "env_kwargs": KW, "strides": a.strides, "wall_s": time.perf_counter() - t0,
               "command": command, "results": doc}
    if old is not None:  # re-running some policies keeps the others' rows (same protocol only)
        doc_all["results"] = {**old["results"], **doc}
        suffix = "" if every else f" --kinds {a.kinds}"
        doc_all["rerun"] = {**old.get("rerun", {}), **{p: command + f" --policies {p}{suffix}" for p in policies}}
    os.makedirs(a.out, exist_ok=True)
    with open(path, "w") as f:
        json.dump(doc_all, f, indent=2)
    text = table(doc_all)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
