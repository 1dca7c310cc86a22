"""Benchmark suites (data, versioned) and the resumable leaderboard runner.

A *suite* lists conditions (env id + kwargs), episodes, the first seed and the stride limit. A
*run* is one (policy, condition) pair; it is written as one JSON document (the
:func:`prosthenv.evaluate.evaluate` document plus provenance: suite name/version, git commit) to
``OUT/runs/<suite>/<policy>__<condition>.json`` — atomically (temp file + rename), so an
interrupted leaderboard loses only the runs in flight, and a rerun skips every run whose file
exists with the same suite version. Every run records the :func:`~prosthenv.fingerprint.code_fingerprint`
of the code that made it — the environment's and its own policy's, so editing one baseline makes only
the runs of the policies that use it stale; the tables' provenance section names the runs made with other code, and
``rerun_stale`` (CLI ``--rerun-stale``) re-runs them. ``OUT/leaderboard.json``, ``OUT/leaderboard.md`` (ranked
tables per condition: fall rate ↑, then knee + ankle RMSE ↑), ``OUT/leaderboard.html`` and the
plots in ``OUT/plots/`` (:mod:`prosthenv.report`) are rebuilt from the run files.
"""

from __future__ import annotations

import glob
import hashlib
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

from prosthenv.fingerprint import changed_parts, code_fingerprint, code_parts, env_fingerprint, outside_sources

FLAT_CONDITIONS = {
    "flat-S1": {"env_id": "prosthenv/TransfemoralWalk-v0", "env_kwargs": {"subject": "S1"}},
    "flat-S2": {"env_id": "prosthenv/TransfemoralWalk-v0", "env_kwargs": {"subject": "S2"}},
}
_E = "prosthenv/TransfemoralWalk-v0"
TERRAIN_CONDITIONS = {
    "rough2cm-S1": {"env_id": _E, "env_kwargs": {"subject": "S1", "terrain": {"type": "rough", "amplitude_m": 0.02}}},
    "slope-3deg-S1": {"env_id": _E, "env_kwargs": {"subject": "S1", "terrain": {"type": "slope", "angle_deg": -3}}},
    "slope+3deg-S1": {"env_id": _E, "env_kwargs": {"subject": "S1", "terrain": {"type": "slope", "angle_deg": 3}}},
    "grass-S1": {"env_id": _E, "env_kwargs": {"subject": "S1", "surface": "grass"}},
    "sidewalk-S1": {"env_id": _E, "env_kwargs": {"subject": "S1", "surface": "sidewalk"}},
}
_R = "prosthenv/TransfemoralWalkRealistic-v0"  # the thesis's hardware loop: 166 Hz control, its sensors' rates
REALISTIC_CONDITIONS = {
    "realistic-S1": {"env_id": _R, "env_kwargs": {"subject": "S1"}},
    "realistic-S2": {"env_id": _R, "env_kwargs": {"subject": "S2"}},
}
_TT = "prosthenv/TranstibialWalk-v0"
TRANSTIBIAL_CONDITIONS = {
    "tt-flat-S1": {"env_id": _TT, "env_kwargs": {"subject": "S1"}},
    "tt-sine-S1": {"env_id": _TT, "env_kwargs": {"subject": "S1", "terrain": "heidarzadeh"}},
    "tt-sea-S1": {"env_id": _TT, "env_kwargs": {"subject": "S1", "sea": True}},
    # the same device with its own spring-torque loop: the action is the ankle torque (any ankle controller)
    "tt-sea-torque-S1": {"env_id": _TT, "env_kwargs": {"subject": "S1", "sea": True, "sea_command": "torque"}},
    "tt-flat-S2": {"env_id": _TT, "env_kwargs": {"subject": "S2"}},
    "tt-sine-S2": {"env_id": _TT, "env_kwargs": {"subject": "S2", "terrain": "heidarzadeh"}},
    # the thesis's hardware loop (as TransfemoralWalkRealistic-v0): 166 Hz control, its sensors
    "tt-sine-S1-realistic": {"env_id": _TT, "env_kwargs": {"subject": "S1", "terrain": "heidarzadeh",
                                                           "sensors": "realistic", "control_hz": 1000.0 / 6}},
    "tt-slope+3deg-S1": {"env_id": _TT, "env_kwargs": {"subject": "S1", "terrain": {"type": "slope", "angle_deg": 3}}},
}
SUITES: dict[str, dict[str, Any]] = {
    # quick shares full's condition names (and so its plot files): its own default folder keeps a plain
    # `prosthenv leaderboard` from overwriting the committed reference tables in results/.
    "quick": {"version": 2, "out": "results/quick", "episodes": 3, "seed": 0, "strides": 20, "conditions": FLAT_CONDITIONS,
              "description": "flat ground, S1 and S2, 3 episodes of at most 20 strides (about two and a half minutes on 2 cores)"},
    "full": {"version": 2, "episodes": 5, "seed": 0, "strides": 100, "conditions": FLAT_CONDITIONS,
             "description": "flat ground, S1 and S2, 5 episodes of at most 100 strides (the reference leaderboard)"},
    "transtibial": {"version": 4, "stem": "leaderboard_transtibial", "episodes": 5, "seed": 0, "strides": 20,
                    "conditions": TRANSTIBIAL_CONDITIONS,
                    "description": "TranstibialWalk-v0 (powered ankle, Heidarzadeh et al. 2019): S1 on flat ground, "
                                   "the 0.04 sin(2x) profile and flat with the series-elastic actuator (the motor torque as the "
                                   "action, and the ankle torque through the device's spring-torque loop); S2 flat and "
                                   "sine; S1 sine on the thesis's hardware loop (166 Hz, its sensors); S1 on a +3° "
                                   "ramp; 5 episodes of at most 20 strides"},
    "realistic": {"version": 1, "stem": "leaderboard_realistic", "episodes": 5, "seed": 0, "strides": 100,
                  "conditions": REALISTIC_CONDITIONS, "table_9_1": tuple(REALISTIC_CONDITIONS),
                  "description": "the full suite on TransfemoralWalkRealistic-v0 — the thesis's hardware loop: 166 Hz "
                                 "control, insole 200 Hz with 5 ms delay, IMU 750 Hz, sensor noise and bias "
                                 "(prosthenv/sensors.py) — S1 and S2, 5 episodes of at most 100 strides"},
    "terrain": {"version": 1, "stem": "leaderboard_terrain", "episodes": 3, "seed": 0, "strides": 20, "conditions": TERRAIN_CONDITIONS,
                "description": "S1 on ±2 cm rough ground, ±3° ramps, grass and sidewalk; 3 episodes of at most 20 strides"},
}
"""Suites as data. Bump ``version`` whenever a suite's content changes (old runs are then redone).
``out``: the suite's default output folder (default ``results``)."""

#: Thesis Table 9.1 (hardware, 6-domain gait; knee S1, knee S2, ankle S1, ankle S2 in rad), beside our runs
#: of the same controllers (``../shared/reference/thesis-gehlhar-2023.md`` §4.5; "PD Control" is `pd`).
THESIS_TABLE_9_1: dict[str, tuple[float, float, float, float]] = {
    "idclfqp-sensor": (0.0228, 0.0230, 0.0179, 0.0150),
    "idclfqp-nosensor": (0.0334, 0.0315, 0.0270, 0.0306),
    "pd": (0.0242, 0.0250, 0.0494, 0.0316),
}
#: The conditions that Table 9.1's columns S1 / S2 are (full suite; a suite may name its own, key ``table_9_1``).
TABLE_9_1_CONDITIONS = ("flat-S1", "flat-S2")


def mean_cycle_rmse(gait_cycle: dict | None) -> dict[str, float | None]:
    """RMSE of the *mean gait cycle* per joint [rad]: ``sqrt(mean_b (q̄_b − q̄ᵈ_b)²)`` over the run's phase bins
    (mean angle and mean reference per bin, bins equal in phase), ``None`` unless every bin has samples.

    This is how the thesis computes Table 9.1 (Ch. 9: "computed on the mean trajectory of 8 continuous step
    cycles"), here on the mean over all of a run's strides. The per-step RMSE of :mod:`prosthenv.metrics` also
    counts the stride-to-stride scatter around that mean; the mean cycle leaves it out (a mean over 8 cycles
    keeps at most ``sd_b² / 8`` of it per bin)."""
    out: dict[str, float | None] = {"knee": None, "ankle": None}
    if not gait_cycle or min(gait_cycle.get("n") or [0]) <= 0:
        return out
    for joint in out:
        err = [a - r for a, r in zip(gait_cycle[f"{joint}_mean"], gait_cycle[f"{joint}_ref_mean"])]
        out[joint] = math.sqrt(sum(e * e for e in err) / len(err))
    return out


def default_out(suite: str) -> str:
    """Where ``prosthenv leaderboard --suite SUITE`` writes without ``--out``."""
    return SUITES[suite].get("out", "results")


#: Paths whose uncommitted edits change what a run computes (a run made with such edits is "+dirty").
CODE_PATHS = ("prosthenv", "baselines", "agents", "pyproject.toml")


def git_commit() -> str | None:
    """The checkout's commit, if this is a git checkout (provenance only), with ``+dirty`` appended when
    tracked files under :data:`CODE_PATHS` have uncommitted changes (the run is then not reproducible
    from the commit alone)."""
    try:
        here = os.path.dirname(os.path.abspath(__file__))

        def git(*args: str) -> str | None:
            out = subprocess.run(["git", *args], cwd=here, capture_output=True, text=True, timeout=10)
            return out.stdout.strip() if out.returncode == 0 else None

        rev, top = git("rev-parse", "HEAD"), git("rev-parse", "--show-toplevel")
        if not rev or not top:
            return None
        dirty = git("-C", top, "status", "--porcelain", "--untracked-files=no", "--", *CODE_PATHS)
        return rev + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return None


def short_commit(commit: str | None) -> str:
    """How the provenance line names a run's commit: 10 hex digits (``+dirty`` kept), or ``unknown``."""
    if not commit:
        return "unknown"
    return commit[:10] + ("+dirty" if commit.endswith("+dirty") else "")


def run_path(out: str, suite: str, policy: str, condition: str) -> str:
    return os.path.join(out, "runs", suite, f"{policy.replace(':', '_').replace('/', '_')}__{condition}.json")


def policy_fingerprint(policy: str) -> str | None:
    """sha256 of a trained agent's files (``sb3:PATH``: the model, its config and normaliser), so a
    retrained agent saved under the same path is re-run; None for registered baselines (their code is
    versioned by the suite version and the git commit)."""
    from prosthenv.baselines import SB3_PREFIX

    if not policy.startswith(SB3_PREFIX):
        return None
    from prosthenv.agents import agent_files

    path = policy[len(SB3_PREFIX):]
    files = agent_files(path)
    h = hashlib.sha256()
    for p in (path, files["vecnormalize"]):
        if os.path.exists(p):
            with open(p, "rb") as f:
                h.update(f.read())
    h.update(json.dumps(files["config"].get("env_wrapper"), sort_keys=True).encode())
    return h.hexdigest()


def stale_reason(path: str, version: int, fingerprint: str | None = None, code: str | None = None,
                 explain: tuple[str, str] | None = None) -> str | None:
    """Why the run file must be (re)run, None if it can be reused: ``"missing"``, ``"suite version"``,
    ``"agent files"`` (``fingerprint``: :func:`policy_fingerprint`), or, when ``code`` is given, ``"code"``
    for another code fingerprint — with ``explain = (policy, env_id)`` followed by the code parts that
    changed (:func:`prosthenv.fingerprint.changed_parts`)."""
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, json.JSONDecodeError):
        return "missing"
    if doc.get("suite", {}).get("version") != version:
        return "suite version"
    if doc.get("policy_fingerprint") != fingerprint:
        return "agent files"
    if code is None or doc.get("code_fingerprint") == code:
        return None
    return "code" if explain is None else "code: " + ", ".join(changed_parts(doc.get("code_parts"), *explain))


def _done(path: str, version: int, fingerprint: str | None = None, code: str | None = None) -> bool:
    """Whether the run file exists for this suite version and agent files (and, with ``code``, was made
    by code with that fingerprint)."""
    return stale_reason(path, version, fingerprint, code) is None


def _write_atomic(doc: dict, path: str) -> None:
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=2)
    os.replace(tmp, path)  # atomic: a run file is either complete or absent


def restamp_if_same_code(path: str, policy: str, env_id: str) -> bool:
    """Give a run file made by the very same code of every package (its whole-code fingerprint,
    ``code_fingerprint_all``, or before per-policy fingerprints its ``code_fingerprint``, equals this
    build's) the current per-policy fingerprint: identical code everywhere means identical code of the
    policy, so the run stays current when some other policy's code changes later. A current run without
    recorded code parts (:func:`prosthenv.fingerprint.code_parts`, made before stop 26) gets today's,
    which are its own. Never for a policy with code outside the packages (a ``py:`` controller), which no
    whole-code fingerprint covers. True if it rewrote the file."""
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, json.JSONDecodeError):
        return False
    code = code_fingerprint(policy, env_id)
    if doc.get("code_fingerprint") == code:  # current: record its code parts if it has none (they are today's)
        if "code_parts" in doc:
            return False
        doc["code_parts"] = code_parts(policy, env_id)
        _write_atomic(doc, path)
        return True
    whole = doc.get("code_fingerprint_all", doc.get("code_fingerprint"))
    if whole != code_fingerprint() or outside_sources(policy):  # a user's file is in no whole-code fingerprint
        return False
    doc["code_fingerprint"], doc["code_fingerprint_all"] = code, whole
    doc["code_parts"] = code_parts(policy, env_id)
    _write_atomic(doc, path)
    return True


def _run_one(job: tuple[str, str, str, dict, str, str | None, str | None, str]) -> tuple[str, str, float]:
    suite_name, policy, condition, spec, path, commit, fingerprint, code = job
    from prosthenv.evaluate import evaluate

    suite = SUITES[suite_name]
    kwargs = dict(spec["env_kwargs"])
    t0 = time.perf_counter()
    doc = evaluate(policy, spec["env_id"], kwargs, suite["episodes"], suite["strides"], suite["seed"])
    doc["suite"] = {"name": suite_name, "version": suite["version"], "condition": condition}
    doc["git_commit"] = commit
    doc["policy_fingerprint"] = fingerprint
    doc["code_fingerprint"] = code
    doc["code_fingerprint_all"] = code_fingerprint()
    doc["code_parts"] = code_parts(policy, spec["env_id"])
    doc["wall_time_s"] = time.perf_counter() - t0
    _write_atomic(doc, path)
    return policy, condition, doc["wall_time_s"]


def run_status(suite_name: str, policies: list[str], out: str, fingerprints: dict[str, str | None],
               rerun_stale: bool = False, explain: bool = False):
    """Yield ``(policy, condition, spec, path, code fingerprint, why)`` for every run of ``suite_name`` that one of
    ``policies`` supports, with ``why`` its :func:`stale_reason` (None: reusable) — with ``rerun_stale`` also for
    other code, with ``explain`` naming the code parts that changed. ``fingerprints``: :func:`policy_fingerprint` of
    each policy. A run file made by the very same code is re-stamped first (:func:`restamp_if_same_code`)."""
    from prosthenv.baselines import supports

    suite = SUITES[suite_name]
    for policy in policies:
        for condition, spec in suite["conditions"].items():
            if not supports(policy, spec["env_id"], spec["env_kwargs"]):
                continue  # e.g. a knee–ankle controller on the ankle-only transtibial id
            code = code_fingerprint(policy, spec["env_id"])
            path = run_path(out, suite_name, policy, condition)
            restamp_if_same_code(path, policy, spec["env_id"])
            why = stale_reason(path, suite["version"], fingerprints[policy], code if rerun_stale else None,
                               (policy, spec["env_id"]) if explain else None)
            yield policy, condition, spec, path, code, why


def run_suite(suite_name: str, policies: list[str], out: str = "results", workers: int = 2,
              log=print, rerun_stale: bool = False, dry_run: bool = False) -> dict | None:
    """Run every missing (policy, condition) run of ``suite_name`` in parallel — with ``rerun_stale`` also
    every run made by other code (another code fingerprint, or none recorded) — then rebuild the tables.
    ``dry_run``: log each run that would run and why (:func:`stale_reason`), run nothing, return None."""
    if suite_name not in SUITES:
        raise ValueError(f"unknown suite {suite_name!r}; allowed: {sorted(SUITES)}")
    suite = SUITES[suite_name]
    commit = git_commit()
    jobs, skipped = [], 0
    fingerprints = {p: policy_fingerprint(p) for p in policies}
    for policy, condition, spec, path, code, why in run_status(suite_name, policies, out, fingerprints, rerun_stale,
                                                               explain=dry_run):
        if why is None:
            skipped += 1
        else:
            jobs.append((suite_name, policy, condition, spec, path, commit, fingerprints[policy], code))
            if dry_run:
                log(f"would run {policy} on {condition}: {why}")
    total = len(jobs) + skipped
    log(f"suite {suite_name} v{suite['version']}: {total} runs, {skipped} already done, {len(jobs)} to run "
        f"on {workers} worker(s)")
    if dry_run:
        return None
    if not jobs:
        log("nothing to recompute")
    done, t0 = 0, time.perf_counter()
    if jobs:
        with ProcessPoolExecutor(max_workers=max(workers, 1)) as pool:
            futures = [pool.submit(_run_one, j) for j in jobs]
            for fut in as_completed(futures):
                policy, condition, wall = fut.result()
                done += 1
                log(progress_line(done, len(jobs), skipped, time.perf_counter() - t0,
                                  f"{policy} on {condition} ({wall:.0f} s)"))
    shown = tabled_policies(suite_name, policies, out, log)
    fingerprints.update({p: policy_fingerprint(p) for p in shown if p not in fingerprints})
    return write_tables(suite_name, shown, out, fingerprints)


def tabled_policies(suite_name: str, policies: list[str], out: str, log=print) -> list[str]:
    """The policies the tables show: ``policies`` and every other policy with a run file of this suite
    version in ``out`` — so ``--policies`` says what to run, not what to show, and adding one policy adds
    its rows to a table instead of replacing it (delete a policy's run files to drop its rows). A policy
    whose run files are there but that cannot be loaded here (a deleted agent or controller file) is left
    out, with a log line."""
    from prosthenv.baselines import policy_error

    version, found = SUITES[suite_name]["version"], set()
    for path in sorted(glob.glob(os.path.join(out, "runs", suite_name, "*.json"))):
        try:
            with open(path) as f:
                doc = json.load(f)
        except (OSError, json.JSONDecodeError):
            continue
        if doc.get("suite", {}).get("version") == version and isinstance(doc.get("policy"), str):
            found.add(doc["policy"])
    extra = []
    for policy in sorted(found - set(policies)):
        problem = policy_error(policy)
        if problem:
            log(f"not in the tables: {policy} ({problem})")
        else:
            extra.append(policy)
    return list(policies) + extra


def progress_line(done: int, todo: int, skipped: int, elapsed: float, what: str, width: int = 20) -> str:
    """``[#####-----] 7/12 (2 skipped) 40 s, ETA 30 s — pd on flat-S1 (5 s)``."""
    filled = int(round(width * done / max(todo, 1)))
    eta = elapsed / done * (todo - done) if done else float("nan")
    return (f"[{'#' * filled}{'-' * (width - filled)}] {done + skipped}/{todo + skipped} "
            f"({skipped} skipped) {elapsed:.0f} s, ETA {eta:.0f} s — {what}")


def ranked_joints(env_id: str, env_kwargs: dict | None = None) -> tuple[str, ...]:
    """The prosthesis joints a condition's device drives, which its table ranks on: knee and ankle on the
    transfemoral walker, the ankle alone on the transtibial one (its knee is the amputee's own, driven by the
    virtual human: its RMSE says how the person walks, not how the device tracks)."""
    from prosthenv.baselines import actuation

    return ("knee", "ankle") if actuation(env_id, env_kwargs) == "knee_ankle" else ("ankle",)


def _score(s: dict, joints: tuple[str, ...] = ("knee", "ankle")) -> tuple[float, float]:
    """Rank key: the fall rate, then the summed RMSE of ``joints`` (a missing RMSE counts as 9 rad)."""
    return s["fall_rate"], sum(9.0 if s.get(f"rmse_{j}") is None else s[f"rmse_{j}"] for j in joints)


def write_tables(suite_name: str, policies: list[str], out: str, fingerprints: dict[str, str | None] | None = None) -> dict:
    """Rebuild ``leaderboard.json`` / ``.md`` / ``.html`` (and the plots) from the run files of ``suite_name``;
    an agent's runs count only for its current files (``fingerprints``: computed here unless given)."""
    from prosthenv.report import write_report

    suite = SUITES[suite_name]
    env_ids = sorted({spec["env_id"] for spec in suite["conditions"].values()})
    board: dict[str, Any] = {"suite": suite_name, "version": suite["version"], "description": suite["description"],
                             "env_code_fingerprints": {e: env_fingerprint(e) for e in env_ids},
                             "code_fingerprints": {c: {p: code_fingerprint(p, spec["env_id"]) for p in policies}
                                                   for c, spec in suite["conditions"].items()},
                             "conditions": {}, "ranked_on": {}}
    docs: dict[str, dict[str, dict]] = {}
    if fingerprints is None:
        fingerprints = {p: policy_fingerprint(p) for p in policies}
    for condition, spec in suite["conditions"].items():
        rows, docs[condition] = [], {}
        for policy in policies:
            path = run_path(out, suite_name, policy, condition)
            if not _done(path, suite["version"], fingerprints[policy]):
                continue
            with open(path) as f:
                doc = json.load(f)
            docs[condition][policy] = doc
            cycle = mean_cycle_rmse(doc.get("gait_cycle"))
            rows.append({"policy": policy, **doc["summary"], "target_speed_mps": doc["target_speed_mps"],
                         "rmse_mean_cycle_knee": cycle["knee"], "rmse_mean_cycle_ankle": cycle["ankle"],
                         "run": os.path.relpath(path, out), "git_commit": doc.get("git_commit"),
                         "code_fingerprint": doc.get("code_fingerprint")})
        joints = ranked_joints(spec["env_id"], spec.get("env_kwargs"))
        rows.sort(key=lambda r: _score(r, joints))
        board["conditions"][condition] = rows
        board["ranked_on"][condition] = list(joints)
    stem = suite.get("stem", "leaderboard")  # suites sharing an output folder keep their own tables
    with open(os.path.join(out, f"{stem}.json"), "w") as f:
        json.dump(board, f, indent=2)
    with open(os.path.join(out, f"{stem}.md"), "w") as f:
        f.write(markdown(board))
    write_report(board, docs, out, stem)
    return board


def regenerate_command(board: dict) -> str:
    """The command that rebuilds this table: its policies are named unless they are exactly the default
    run's (every built-in policy that runs on one of the suite's conditions) — trained agents (``sb3:``)
    and controllers from outside the package (``py:``) are never run by default."""
    from prosthenv.baselines import list_policies, supports

    cmd = f"prosthenv leaderboard --suite {board['suite']}"
    listed = sorted({r["policy"] for rows in board["conditions"].values() for r in rows})
    conditions = SUITES[board["suite"]]["conditions"].values() if board["suite"] in SUITES else ()
    default = {p for p in list_policies() if any(supports(p, c["env_id"], c["env_kwargs"]) for c in conditions)}
    if set(listed) != default:
        cmd += " --policies " + ",".join(listed)
    return cmd


def ranking_words(board: dict) -> str:
    """"knee + ankle", or how the conditions differ ("the ankle alone on …") — the joints each table ranks on."""
    ranked = board.get("ranked_on") or {}
    kinds = {tuple(j) for j in ranked.values()} or {("knee", "ankle")}
    if len(kinds) == 1:
        return " + ".join(next(iter(kinds)))
    ankle_only = [c for c, j in ranked.items() if tuple(j) == ("ankle",)]
    return f"knee + ankle (the ankle alone, the device's only joint, on {', '.join(ankle_only)})"


def markdown(board: dict) -> str:
    fmt = lambda v, n=3: "–" if v is None else f"{v:.{n}f}"  # noqa: E731
    lines = [f"# Leaderboard — suite `{board['suite']}` v{board['version']}", "", board["description"], "",
             f"Ranked by fall rate, then {ranking_words(board)} RMSE (all phases). RMSE in rad, over control steps; definitions in "
             "`prosthenv/metrics.py`. *Mean cycle*: the RMSE of the mean gait cycle over all strides, the thesis's "
             f"Table 9.1 definition (`prosthenv.leaderboard.mean_cycle_rmse`). Regenerate: `{regenerate_command(board)}`.", ""]
    for condition, rows in board["conditions"].items():
        lines += [f"## {condition}", "",
                  "| # | policy | fall rate | strides | RMSE knee | RMSE ankle | knee stance / swing | "
                  "ankle stance / swing | mean cycle knee / ankle | speed (target) m/s | CoT | torque RMS knee / ankle N·m | "
                  "solve p50 µs |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for k, r in enumerate(rows, 1):
            lines.append(
                f"| {k} | `{r['policy']}` | {r['fall_rate']:.2f} | {r['strides_mean']:.1f} | {fmt(r['rmse_knee'])} | "
                f"{fmt(r['rmse_ankle'])} | {fmt(r['rmse_knee_stance'])} / {fmt(r['rmse_knee_swing'])} | "
                f"{fmt(r['rmse_ankle_stance'])} / {fmt(r['rmse_ankle_swing'])} | "
                f"{fmt(r.get('rmse_mean_cycle_knee'), 4)} / {fmt(r.get('rmse_mean_cycle_ankle'), 4)} | {fmt(r['speed_mps'], 2)} "
                f"({r['target_speed_mps']:.2f}) | {fmt(r.get('cost_of_transport'))} | "
                f"{fmt(r.get('torque_rms_knee'), 1)} / {fmt(r.get('torque_rms_ankle'), 1)} | "
                f"{fmt(r.get('solve_time_us_p50'), 0)} |")
        lines.append("")
    lines += table_9_1(board)
    lines += provenance(board)
    return "\n".join(lines)


def table_9_1(board: dict) -> list[str]:
    """The thesis's Table 9.1 layout (knee S1 / S2, ankle S1 / S2) for a suite with both flat conditions: per
    policy the per-step RMSE with the mean-cycle RMSE (the thesis's definition) in brackets, fall-free runs only,
    then the thesis's hardware rows (:data:`THESIS_TABLE_9_1`)."""
    conds = board["conditions"]
    columns = SUITES.get(board.get("suite"), {}).get("table_9_1", TABLE_9_1_CONDITIONS)
    if not all(c in conds for c in columns):
        return []
    by = {c: {r["policy"]: r for r in conds[c]} for c in columns}

    def cell(r: dict | None, joint: str) -> str:
        if r is None or r["fall_rate"] > 0 or r.get(f"rmse_{joint}") is None:
            return "–"
        cycle = r.get(f"rmse_mean_cycle_{joint}")
        return f"{r[f'rmse_{joint}']:.4f}" + ("" if cycle is None else f" ({cycle:.4f})")

    lines = ["## Thesis Table 9.1 format", "",
             f"Knee / ankle RMSE in rad, S1 / S2 = `{columns[0]}` / `{columns[1]}`: per control step, and in brackets of the mean gait cycle (the "
             "thesis's definition); – where the run fell. The thesis's rows are its hardware experiments (Ch. 9), "
             "not simulation.", "",
             "| controller | knee S1 | knee S2 | ankle S1 | ankle S2 |", "|---|---|---|---|---|"]
    order = [r["policy"] for r in conds[columns[0]]]
    for policy in order:
        rows = [by[c].get(policy) for c in columns]
        lines.append(f"| `{policy}` | " + " | ".join(cell(r, j) for j in ("knee", "ankle") for r in rows) + " |")
    for policy, v in THESIS_TABLE_9_1.items():
        lines.append(f"| thesis hardware, {policy.removeprefix('idclfqp-')} | " + " | ".join(f"{x:.4f}" for x in v) + " |")
    return lines + [""]


def provenance(board: dict) -> list[str]:
    """Markdown lines naming the commits the table's run files were made at, and the runs made by other
    code than the current (runs are reused until their file is deleted or ``--rerun-stale`` is given, so a
    table can mix code versions)."""
    counts: dict[str, int] = {}
    stale: list[str] = []
    unknown = total = 0
    current = board.get("code_fingerprints", {})
    for condition, rows in board["conditions"].items():
        for r in rows:
            key = short_commit(r.get("git_commit"))
            counts[key] = counts.get(key, 0) + 1
            total += 1
            fp = r.get("code_fingerprint")
            if fp is None:
                unknown += 1
            elif fp != current.get(condition, {}).get(r["policy"]):
                stale.append(f"`{r['policy']}` on {condition}")
    if not counts:
        return []
    made = ", ".join(f"`{c}` ({n})" for c, n in sorted(counts.items(), key=lambda kv: -kv[1]))
    dirty = (" `+dirty`: made with uncommitted changes to the code, not reproducible from the commit alone."
             if any(c.endswith("+dirty") for c in counts) else "")
    same = total - unknown - len(stale)
    envs = ", ".join(f"`{fp[:10]}` ({e.removeprefix('prosthenv/')})"
                     for e, fp in sorted(board.get("env_code_fingerprints", {}).items())) or "unknown"
    code = (f"Code fingerprints (`prosthenv/fingerprint.py`: the code a run can execute without its docs — "
            f"its env's modules, the runner, the shipped data and the simulator / solver versions, plus its "
            f"policy's own modules): environment {envs}; {same} of {total} runs were made by the "
            f"current code of their policy")
    if stale:
        code += f", {len(stale)} by other code ({', '.join(stale[:8])}{', …' if len(stale) > 8 else ''})"
    if unknown:
        code += f", {unknown} before fingerprints were recorded (unknown code)"
    code += "." + (f" `prosthenv leaderboard --suite {board['suite']} --rerun-stale` re-runs the others."
                   if same < total else "")
    return ["## Provenance", "", f"Run files by the commit they were made at (runs): {made}. A run file is "
            "reused until it is deleted or re-run with `--rerun-stale`." + dirty, "", code, ""]


def main_cli(suite: str, policies: list[str] | None, out: str | None, workers: int, rerun_stale: bool = False,
             dry_run: bool = False) -> int:
    """``prosthenv leaderboard``; ``out`` empty or None: the suite's :func:`default_out`."""
    from prosthenv.baselines import list_policies, policy_error

    policies = policies or list_policies()
    problems = [e for e in map(policy_error, policies) if e]
    if problems:
        print(f"error: {problems[0]}", file=sys.stderr)
        return 2
    if suite not in SUITES:
        print(f"error: unknown suite {suite!r}; allowed: {', '.join(sorted(SUITES))}", file=sys.stderr)
        return 2
    out = out or default_out(suite)
    try:
        board = run_suite(suite, policies, out, workers, log=lambda m: print(m, flush=True), rerun_stale=rerun_stale,
                          dry_run=dry_run)
    except KeyboardInterrupt:
        print("interrupted: finished runs are kept; rerun the same command to resume", file=sys.stderr)
        return 130
    if board is None:  # dry run
        return 0
    stem = SUITES[suite].get("stem", "leaderboard")
    print(f"wrote {os.path.join(out, stem)}.md, .json, .html and plots/")
    return 0
