"""Diagnostic: how a re-run moved the committed leaderboard runs — each run's summary at a git revision beside
the working tree's.

For every run file of a suite (``results/runs/<suite>/*.json``) it prints falls, mean strides, knee / ankle RMSE
(all phases, rad) and speed (m/s) as ``old → new``, and optionally writes them as JSON. The old file is read with
``git show REV:PATH``, so nothing is checked out:

    python scripts/run_diff.py --rev 1ca4890 --suite full
    python scripts/run_diff.py --rev 1ca4890 --suite full,realistic,terrain,transtibial --out /tmp/diff.json

Runs that exist on one side only are listed as such. Nothing in the package imports it.
"""

from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path

FIELDS = ("fall_rate", "strides_mean", "rmse_knee", "rmse_ankle", "speed_mps")
FORMATS = {"fall_rate": "{:.2f}", "strides_mean": "{:.1f}", "rmse_knee": "{:.4f}", "rmse_ankle": "{:.4f}",
           "speed_mps": "{:.2f}"}


def _summary(doc: dict | None) -> dict | None:
    return None if doc is None else {k: doc["summary"].get(k) for k in FIELDS}


def _old_doc(rev: str, path: Path) -> dict | None:
    r = subprocess.run(["git", "show", f"{rev}:{path.as_posix()}"], capture_output=True, text=True)
    return json.loads(r.stdout) if r.returncode == 0 else None


def _old_names(rev: str, folder: Path) -> set[str]:
    r = subprocess.run(["git", "ls-tree", "--name-only", f"{rev}:{folder.as_posix()}"], capture_output=True,
                       text=True)
    return {n for n in r.stdout.split() if n.endswith(".json")} if r.returncode == 0 else set()


def _cell(s: dict | None) -> str:
    if s is None:
        return "–"
    return " / ".join("–" if s[k] is None else FORMATS[k].format(s[k]) for k in FIELDS)


def diff_suite(rev: str, suite: str, root: Path = Path("results/runs")) -> list[dict]:
    """One row per run file present at ``rev`` or now: ``{"run", "old", "new"}`` (summaries or None)."""
    folder = root / suite
    names = sorted(_old_names(rev, folder) | {p.name for p in folder.glob("*.json")})
    rows = []
    for name in names:
        now = folder / name
        new = json.loads(now.read_text()) if now.exists() else None
        rows.append({"run": name[:-5], "old": _summary(_old_doc(rev, folder / name)), "new": _summary(new)})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rev", required=True, help="git revision of the old run files")
    ap.add_argument("--suite", default="full", help="comma-separated suites (folders of results/runs)")
    ap.add_argument("--out", default=None, help="write the rows as JSON here")
    args = ap.parse_args()
    out = {}
    for suite in args.suite.split(","):
        rows = diff_suite(args.rev, suite)
        out[suite] = rows
        print(f"\n## {suite}: {' / '.join(FIELDS)}, {args.rev} → working tree\n")
        print("| run | old | new |\n|---|---|---|")
        for r in rows:
            print(f"| {r['run']} | {_cell(r['old'])} | {_cell(r['new'])} |")
    if args.out:
        Path(args.out).write_text(json.dumps({"rev": args.rev, "fields": FIELDS, "suites": out}, indent=1))


if __name__ == "__main__":
    main()
