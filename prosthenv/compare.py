"""Paired comparison of two policies on a suite's run files: ``prosthenv compare A B``.

Every suite seeds episode *i* of every policy the same (``seed + i``), so two policies' episodes pair up
by seed: same subject, terrain, initial state and sensor noise. A per-seed difference cancels what the
seeds share, which the leaderboard's per-policy intervals cannot. For each condition where both have a
current-version run file, and each metric (knee / ankle RMSE over all phases [rad], forward speed [m/s]):

* the mean of the paired differences A − B over the seeds where neither fell, with its 95 % Student-t
  interval (:func:`prosthenv.evaluate.t_interval`), and in how many of those seeds A was lower;
* falls: how many episodes each fell in, the discordant seeds (one fell, the other did not) and the
  two-sided exact sign-test p-value on them (McNemar's exact test).

An interval that excludes 0 says the difference is not seed noise on this protocol; it says nothing
about other seeds' terrains or subjects. Nothing is run: the numbers come from the run files
(``prosthenv leaderboard`` writes them).
"""

from __future__ import annotations

import json
import math
import os
from typing import Any

from prosthenv.evaluate import t_interval
from prosthenv.leaderboard import SUITES, default_out, run_path

METRICS = {"knee": ("rmse", "knee", "all"), "ankle": ("rmse", "ankle", "all"), "speed": ("speed_mps",)}


def _value(episode: dict, path: tuple[str, ...]) -> float | None:
    v: Any = episode
    for key in path:
        v = v.get(key) if isinstance(v, dict) else None
    return None if v is None else float(v)


def sign_test_p(k: int, n: int) -> float:
    """Two-sided exact binomial p-value of ``k`` successes in ``n`` fair trials (1.0 for n = 0)."""
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(0, min(k, n - k) + 1)) / 2.0**n
    return min(1.0, 2.0 * tail)


def _load(out: str, suite: str, policy: str, condition: str) -> dict | None:
    path = run_path(out, suite, policy, condition)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        doc = json.load(f)
    return doc if doc.get("suite", {}).get("version") == SUITES[suite]["version"] else None


def compare_runs(a: dict, b: dict) -> dict:
    """The paired comparison of two run documents of one condition (see the module doc)."""
    ea = {e["seed"]: e for e in a["episodes"]}
    eb = {e["seed"]: e for e in b["episodes"]}
    seeds = sorted(set(ea) & set(eb))
    if not seeds:
        raise ValueError("the two runs share no seed: they are not of the same protocol")
    walked = [s for s in seeds if not ea[s]["fell"] and not eb[s]["fell"]]
    metrics = {}
    for name, path in METRICS.items():
        pairs = [(_value(ea[s], path), _value(eb[s], path)) for s in walked]
        diffs = [x - y for x, y in pairs if x is not None and y is not None]
        metrics[name] = {"n": len(diffs), "mean_diff": sum(diffs) / len(diffs) if diffs else None,
                         "ci95": t_interval(diffs, lower=None) if diffs else None,
                         "a_lower": sum(d < 0 for d in diffs)}
    only_a = sum(ea[s]["fell"] and not eb[s]["fell"] for s in seeds)
    only_b = sum(eb[s]["fell"] and not ea[s]["fell"] for s in seeds)
    return {"seeds": len(seeds), "walked_both": len(walked), "metrics": metrics,
            "falls": {"a": sum(ea[s]["fell"] for s in seeds), "b": sum(eb[s]["fell"] for s in seeds),
                      "only_a": only_a, "only_b": only_b, "p": sign_test_p(only_a, only_a + only_b)}}


def compare(suite: str, a: str, b: str, out: str | None = None) -> dict[str, dict]:
    """Condition → :func:`compare_runs` for every condition of ``suite`` where both policies have a run
    file of the suite's version in ``out`` (default: the suite's folder)."""
    if suite not in SUITES:
        raise ValueError(f"unknown suite {suite!r}; allowed: {sorted(SUITES)}")
    out = out or default_out(suite)
    result = {}
    for condition in SUITES[suite]["conditions"]:
        da, db = _load(out, suite, a, condition), _load(out, suite, b, condition)
        if da is not None and db is not None:
            result[condition] = compare_runs(da, db)
    if not result:
        raise ValueError(f"no condition of suite {suite!r} in {out!r} has run files of both {a!r} and {b!r} "
                         f"(run `prosthenv leaderboard --suite {suite} --policies {a},{b} --out {out}` first)")
    return result


def markdown(suite: str, a: str, b: str, result: dict[str, dict]) -> str:
    """One row per condition and metric: mean paired difference A − B [95 % CI], seeds where A is lower."""
    f = lambda v: "–" if v is None else f"{v:+.4f}"  # noqa: E731
    lines = [f"Paired comparison on suite `{suite}`: A = `{a}`, B = `{b}` (A − B; negative RMSE = A tracks "
             "better). Seeds where either fell are left out of the RMSE and speed rows.", "",
             "| condition | metric | seeds (both walked) | mean A − B | 95 % CI | A lower in |",
             "|---|---|---|---|---|---|"]
    for cond, r in result.items():
        for name, m in r["metrics"].items():
            ci = "–" if m["ci95"] is None else f"[{f(m['ci95'][0])}, {f(m['ci95'][1])}]"
            lines.append(f"| {cond} | {name} | {r['seeds']} ({r['walked_both']}) | {f(m['mean_diff'])} | {ci} | "
                         f"{m['a_lower']} / {m['n']} |")
    lines += ["", "| condition | falls A | falls B | only A fell | only B fell | exact p |", "|---|---|---|---|---|---|"]
    for cond, r in result.items():
        x = r["falls"]
        lines.append(f"| {cond} | {x['a']} / {r['seeds']} | {x['b']} / {r['seeds']} | {x['only_a']} | {x['only_b']} | "
                     f"{x['p']:.3f} |")
    return "\n".join(lines) + "\n"
