"""Bring every committed result up to date with the code: one command for the re-run after a change.

    python scripts/regenerate.py                      # what is stale, why, and about how long re-making it takes
    python scripts/regenerate.py --run                # re-make everything stale, the leaderboards first
    python scripts/regenerate.py --run --only leaderboard:full,mdt --workers 2 --budget-min 120

Every file under ``results/`` is either an **artifact** listed in :data:`ARTIFACTS` (re-made by its command)
or a **record** (:data:`RECORDS`: tuning searches, probes, trained agents — the evidence of a choice made at
the time, never re-made); ``tests/test_regenerate.py`` checks that nothing committed is neither. An artifact
is stale when:

* ``leaderboard:SUITE`` (``results/runs/SUITE/*.json`` and the suite's tables and plots): a run is missing or was
  made by other code, another suite version or other agent files — the rule of ``prosthenv leaderboard
  --rerun-stale`` (:func:`prosthenv.leaderboard.stale_reason`);
* ``terrain:POLICY`` (issue 3's 20 × 30 tables, ``results/terrain/``): a row was made by other code — the rule of
  ``scripts/terrain_table.py --stale-only``;
* ``table-9.1`` (``results/POLICY_S1.json`` …): these are copies of the ``full`` suite's flat-ground runs (the
  thesis's Table 9.1 rows); a copy is stale when it differs from its run, and re-making it copies the run;
* any other artifact: its entry in ``results/manifest.json`` is missing or records another fingerprint. The
  fingerprint (:func:`artifact_fingerprint`) covers the artifact's command (without ``--workers``), the
  syntax-tree digest of the script that writes it, and the code fingerprint of every (policy, env id) it runs
  (:func:`prosthenv.fingerprint.code_fingerprint`: the environment modules, the policy's code, the versions of
  the simulator and solvers). ``--run`` records the entry after the command succeeds.

``--run`` re-makes the stale artifacts in the order of :data:`ARTIFACTS`, by priority: the leaderboards (the
benchmark's product), the Table 9.1 copies, issue 3's terrain tables (``pd-mode``, ``pd``), issue 5's MDT table and
adaptation reports, issue 4's model-mismatch runs, then further evidence (the ID-CLF-QP terrain tables, the
adaptation ablation, the 20 × 100 runs, the gait-event tables). The leaderboards, the MDT table and the adaptation
reports use ``--workers`` processes themselves; consecutive single-process commands (terrain tables, ``prosthenv
evaluate`` runs, the gait-event tables) run ``--workers`` at a time. ``--budget-min`` stops starting artifacts
whose estimate no longer fits; ``--assume-stale`` lists what re-making everything would take. The estimates come
from recorded wall times — the leaderboard runs', and the manifest entries' — or else from
:attr:`Artifact.minutes` (the 2-core development machine with 2 workers; results/STATUS.md "Stop 42").
"""

from __future__ import annotations

import argparse
import datetime
import glob
import hashlib
import json
import os
import shlex
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = "results"
MANIFEST = os.path.join(RESULTS, "manifest.json")
TF, TFR, TT = "prosthenv/TransfemoralWalk-v0", "prosthenv/TransfemoralWalkRealistic-v0", "prosthenv/TranstibialWalk-v0"
LEADERBOARD_SUITES = ("full", "realistic", "terrain", "transtibial")
#: The thesis's Table 9.1 rows kept as single files (``results/P_S.json``): copies of ``full``'s ``flat-S`` runs.
TABLE_9_1 = tuple((p, s) for p in ("idclfqp-ess", "idclfqp-forceest", "idclfqp-nosensor", "idclfqp-oracle",
                                   "idclfqp-sensor", "impedance-fsm", "impedance-fsm-tuned", "pd")
                  for s in ("S1", "S2")) + (("passive", "S1"),)
#: Keys a leaderboard run file has beyond what ``prosthenv evaluate --out`` writes.
RUN_ONLY_KEYS = ("suite", "git_commit", "policy_fingerprint", "code_fingerprint", "code_fingerprint_all", "code_parts",
                 "wall_time_s")
#: Issue 3's 20 × 30 terrain tables, one per policy (``scripts/terrain_table.py``).
TERRAIN_POLICIES = ("pd-mode", "pd", "idclfqp-sensor", "idclfqp-forceest")
_MISMATCH = json.dumps({"subject": {"height": 1.70, "mass": 91.0, "sex": "female"}, "controller_subject": "S1"})
_MDT_POLICIES = ("rsc", "rpc", "adc", "rsac", "aic", "pd", "vi", "vi-tuned", "idclfqp-sensor")
_RMRAIC = ("rmraic", "rmraic-pushoff", "mraic-grf", "mraic-grf-pushoff")
_GAIT_A = ("pd", "pd-mode", "idclfqp-sensor", "idclfqp-forceest", "idclfqp-nosensor", "impedance-fsm-tuned")
_GAIT_B = ("idclfqp-ess", "idclfqp-oracle", "adc", "aic", "rsc", "rpc")
#: Committed files that are records, not artifacts (globs, relative to the repository root).
RECORDS = ("results/STATUS.md", "results/human_tuning/*", "results/probes/*", "results/vi_tuning/*",
           "results/idclfqp/sweep_*.json", "results/agents/*/**", "results/manifest.json")


@dataclass(frozen=True)
class Artifact:
    """One re-makable result: its files, how to make them, and what code they depend on."""

    name: str
    kind: str  # "leaderboard", "terrain", "copy" or "command"
    outputs: tuple[str, ...]  # files or globs, relative to the repository root
    command: str = ""  # shell command from the repository root; "{workers}" is substituted
    runs: tuple[tuple[str, str], ...] = ()  # (policy, env id) pairs whose code the outputs depend on
    script: str | None = None  # the script whose own code the outputs depend on
    minutes: float = 0.0  # wall minutes on the 2-core development machine (2 workers)
    parallel: bool = False  # single-process: may run beside other single-process artifacts


def _evaluate(policy: str, kwargs: str, episodes: int, out: str) -> str:
    return (f"prosthenv evaluate --policy {policy} --env-kwargs {shlex.quote(kwargs)} --episodes {episodes} "
            f"--strides 100 --seed 0 --out {out}")


def _gait(policies: tuple[str, ...], out: str) -> str:
    return f"python scripts/gait_events.py --policies {','.join(policies)} --subjects S1,S2 --seeds 5 --strides 20 --out {out}"


def _terrain(policy: str) -> Artifact:
    out = f"results/terrain/{policy}_S1_20x30.json"
    return Artifact(f"terrain:{policy}", "terrain", (out,),
                    f"python scripts/terrain_table.py --policy {policy} --stale-only --out {out}",
                    ((policy, TF),), "scripts/terrain_table.py", 22.0, parallel=True)


def _suite_outputs(suite: str) -> tuple[str, ...]:
    """A leaderboard suite's files: its run files, tables and plots (the suite-wide ones and one pair per condition)."""
    from prosthenv.leaderboard import SUITES

    stem = SUITES[suite].get("stem", "leaderboard")
    return (f"results/runs/{suite}/*.json", f"results/{stem}.md", f"results/{stem}.json", f"results/{stem}.html",
            f"results/plots/{stem}_*.png", *(f"results/plots/{c}_*.png" for c in SUITES[suite]["conditions"]))


ARTIFACTS: tuple[Artifact, ...] = (
    *(Artifact(f"leaderboard:{s}", "leaderboard", _suite_outputs(s)) for s in LEADERBOARD_SUITES),
    Artifact("table-9.1", "copy", tuple(f"results/{p}_{s}.json" for p, s in TABLE_9_1)),
    *(_terrain(p) for p in TERRAIN_POLICIES[:2]),  # issue 3's acceptance table and its level-ground comparison
    Artifact("mdt", "command", ("results/disturbance/mdt.json", "results/disturbance/table.md"),
             "python scripts/mdt_table.py --out results/disturbance --strides 20 --workers {workers}",
             tuple((p, TF) for p in _MDT_POLICIES), "scripts/mdt_table.py", 18.0),
    Artifact("adaptation", "command",
             ("results/adaptation/adaptation.json", "results/adaptation/rmraic_table.md",
              "results/adaptation/motor_torque.md", "results/adaptation/h19_motor_torque.png",
              "results/adaptation/azimi_parameters.png", *(f"results/adaptation/{p}_parameters.png" for p in _RMRAIC)),
             "python scripts/adaptation_report.py --out results/adaptation --strides 20 --seeds 5 "
             f"--policies {','.join(_RMRAIC)} --workers {{workers}}",
             tuple((p, TT) for p in _RMRAIC) + tuple((p, TF) for p in ("adc", "rsac", "aic")),
             "scripts/adaptation_report.py", 6.0),
    Artifact("adaptation-1khz", "command",
             ("results/adaptation/adaptation_1000hz.json", "results/adaptation/rmraic_table_1000hz.md",
              "results/adaptation/motor_torque_1000hz.md", "results/adaptation/h19_motor_torque_1000hz.png",
              "results/adaptation/rmraic_parameters_1000hz.png", "results/adaptation/rmraic-pushoff_parameters_1000hz.png"),
             "python scripts/adaptation_report.py --out results/adaptation --strides 20 --seeds 5 "
             "--policies rmraic,rmraic-pushoff --control-hz 1000 --workers {workers}",
             tuple((p, TT) for p in ("rmraic", "rmraic-pushoff")), "scripts/adaptation_report.py", 8.0),
    *(Artifact(f"mismatch:{p}", "command", (f"results/mismatch/{p}_S1ctrl_on_91kg.json",),
               _evaluate(p, _MISMATCH, 5, f"results/mismatch/{p}_S1ctrl_on_91kg.json"), ((p, TF),), None, 3.0,
               parallel=True) for p in ("pd", "idclfqp-sensor")),
    # Further evidence, not an acceptance table: last.
    *(_terrain(p) for p in TERRAIN_POLICIES[2:]),
    Artifact("adaptation-ablation", "command", ("results/adaptation/ablation.json",),
             "python scripts/adaptation_ablation.py --out results/adaptation/ablation.json",
             tuple((p, TF) for p in ("adc", "aic", "rsac")), "scripts/adaptation_ablation.py", 12.0, parallel=True),
    Artifact("idclfqp-sensor-S1-20x100", "command", ("results/agents/idclfqp-sensor_S1_20x100.json",),
             _evaluate("idclfqp-sensor", '{"subject": "S1"}', 20, "results/agents/idclfqp-sensor_S1_20x100.json"),
             (("idclfqp-sensor", TF),), None, 14.0, parallel=True),
    Artifact("idclfqp-sensor-S2-20x100", "command", ("results/idclfqp/sensor_S2_20x100.json",),
             _evaluate("idclfqp-sensor", '{"subject": "S2"}', 20, "results/idclfqp/sensor_S2_20x100.json"),
             (("idclfqp-sensor", TF),), None, 14.0, parallel=True),
    Artifact("gait-events-a", "command", ("results/gait_events/flat_a.json",),
             _gait(_GAIT_A, "results/gait_events/flat_a.json"), tuple((p, TF) for p in _GAIT_A),
             "scripts/gait_events.py", 9.0, parallel=True),
    Artifact("gait-events-b", "command", ("results/gait_events/flat_b.json",),
             _gait(_GAIT_B, "results/gait_events/flat_b.json"), tuple((p, TF) for p in _GAIT_B),
             "scripts/gait_events.py", 9.0, parallel=True),
)
BY_NAME = {a.name: a for a in ARTIFACTS}
_MANIFEST_LOCK = threading.Lock()  # single-process artifacts run in threads and each records its entry


def _path(rel: str) -> str:
    return os.path.join(ROOT, rel)


def _load(path: str) -> dict | None:
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError):
        return None


def load_manifest() -> dict:
    """``results/manifest.json``: {"artifacts": {name: {fingerprint, commit, made, wall_s}}} (empty if absent)."""
    return _load(_path(MANIFEST)) or {"artifacts": {}}


def artifact_fingerprint(a: Artifact) -> str:
    """sha256 over the artifact's command (``--workers`` left out), its script's syntax-tree digest and the code
    fingerprint of each (policy, env id) it runs."""
    from prosthenv.fingerprint import code_fingerprint, source_digest

    parts = {"command": a.command.replace("{workers}", ""),
             "runs": {f"{p}@{e}": code_fingerprint(p, e) for p, e in sorted(set(a.runs))}}
    if a.script:
        with open(_path(a.script)) as f:
            parts["script"] = source_digest(f.read())
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()


def _leaderboard_status(suite: str, assume_stale: bool = False) -> tuple[list[str], float]:
    """(why each stale run of a leaderboard suite is stale, their core-seconds): the rule of ``prosthenv leaderboard
    --rerun-stale`` (:func:`prosthenv.leaderboard.run_status`), with the wall times the runs recorded, the suite's
    mean run where a run has none (a missing file). ``assume_stale``: every run counts."""
    from prosthenv.leaderboard import SUITES, policy_fingerprint, run_status, tabled_policies

    out = _path(SUITES[suite].get("out", RESULTS))
    policies = tabled_policies(suite, [], out, log=lambda m: None)
    stale: list[tuple[str, float | None]] = []
    walls: list[float] = []
    for policy, condition, _, path, _, why in run_status(suite, policies, out,
                                                         {p: policy_fingerprint(p) for p in policies}, True):
        wall = (_load(path) or {}).get("wall_time_s")
        wall = float(wall) if isinstance(wall, (int, float)) else None
        if wall is not None:
            walls.append(wall)
        why = "assumed" if assume_stale else why
        if why is not None:
            stale.append((f"{policy} on {condition}: {why}", wall))
    mean = sum(walls) / len(walls) if walls else 60.0
    return [r for r, _ in stale], sum(mean if w is None else w for _, w in stale)


def _copy_of(policy: str, subject: str) -> tuple[str, str]:
    """(the Table 9.1 file, the ``full`` run it copies)."""
    from prosthenv.leaderboard import run_path

    return _path(f"{RESULTS}/{policy}_{subject}.json"), run_path(_path(RESULTS), "full", policy, f"flat-{subject}")


def _copied(run: dict) -> dict:
    return {k: v for k, v in run.items() if k not in RUN_ONLY_KEYS}


def _copy_status() -> list[str]:
    out = []
    for policy, subject in TABLE_9_1:
        dst, src = _copy_of(policy, subject)
        run = _load(src)
        if run is None:
            out.append(f"{policy} {subject}: no full-suite run {os.path.relpath(src, ROOT)} (run leaderboard:full first)")
        elif _load(dst) != _copied(run):
            out.append(f"{policy} {subject}: differs from {os.path.relpath(src, ROOT)}")
    return out


def _terrain_status(a: Artifact) -> tuple[list[str], int]:
    """(the stale rows of a terrain table — the rule of ``scripts/terrain_table.py --stale-only`` —, its row count)."""
    from prosthenv.fingerprint import code_fingerprint
    from terrain_table import CONDITIONS, current_rows

    policy, env_id = a.runs[0]
    doc = _load(_path(a.outputs[0]))
    if doc is None:
        return ["missing"], len(CONDITIONS)
    rows = doc.get(policy, {})
    current = current_rows(rows, list(rows), code_fingerprint(policy, env_id))
    return [f"{c}: code or settings" for c in rows if c not in current], len(rows)


def status(a: Artifact, manifest: dict, assume_stale: bool = False) -> tuple[list[str], float]:
    """(why ``a`` is stale — empty when it is current, its estimated wall minutes with 2 workers); with
    ``assume_stale`` every artifact is stale as a whole (the cost of a change that stales every run)."""
    if a.kind == "leaderboard":
        reasons, core_s = _leaderboard_status(a.name.split(":", 1)[1], assume_stale)
        return reasons, core_s / 60.0 / 2.0
    if a.kind == "copy":
        return (["assumed"] if assume_stale else _copy_status()), 0.0
    if a.kind == "terrain":
        if assume_stale:
            return ["assumed"], a.minutes
        reasons, rows = _terrain_status(a)
        return reasons, a.minutes * (1.0 if reasons == ["missing"] else len(reasons) / max(rows, 1))
    entry = manifest["artifacts"].get(a.name)
    minutes = entry["wall_s"] / 60.0 if entry and isinstance(entry.get("wall_s"), (int, float)) else a.minutes
    missing = [o for o in a.outputs if not glob.glob(_path(o))]
    if assume_stale:
        return ["assumed"], minutes
    if missing:
        return [f"missing {', '.join(missing)}"], minutes
    if entry is None:
        return ["no entry in results/manifest.json (made before it, or by hand)"], minutes
    if entry.get("fingerprint") != artifact_fingerprint(a):
        return [f"made by other code (at {entry.get('commit', '?')[:10]})"], minutes
    return [], minutes


def _git_head() -> str | None:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def _record(a: Artifact, wall: float) -> None:
    """Write ``a``'s manifest entry (under a lock, re-read just before writing: parallel artifacts add their own)."""
    with _MANIFEST_LOCK:
        _write_entry(a, wall)


def _write_entry(a: Artifact, wall: float) -> None:
    manifest = load_manifest()
    manifest["artifacts"][a.name] = {
        "fingerprint": artifact_fingerprint(a), "commit": _git_head(), "wall_s": round(wall, 1),
        "made": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"), "command": a.command}
    manifest["artifacts"] = dict(sorted(manifest["artifacts"].items()))
    tmp = _path(MANIFEST) + ".tmp"
    with open(tmp, "w") as f:
        json.dump(manifest, f, indent=1)
        f.write("\n")
    os.replace(tmp, _path(MANIFEST))


def _leaderboard_command(suite: str, workers: int) -> str:
    from prosthenv.leaderboard import SUITES, tabled_policies

    policies = tabled_policies(suite, [], _path(SUITES[suite].get("out", RESULTS)), log=lambda m: None)
    return (f"prosthenv leaderboard --suite {suite} --policies {shlex.quote(','.join(policies))} --rerun-stale "
            f"--workers {workers}")


def command_of(a: Artifact, workers: int) -> str:
    """The shell command that re-makes ``a`` (empty for the Table 9.1 copies, made in this process)."""
    if a.kind == "leaderboard":
        return _leaderboard_command(a.name.split(":", 1)[1], workers)
    return a.command.replace("{workers}", str(workers))


def make(a: Artifact, workers: int, log=print) -> bool:
    """Re-make ``a``; True on success (its manifest entry is then written for a "command" artifact)."""
    t0 = time.perf_counter()
    if a.kind == "copy":
        for policy, subject in TABLE_9_1:
            dst, src = _copy_of(policy, subject)
            run = _load(src)
            if run is None:
                log(f"{a.name}: no run {os.path.relpath(src, ROOT)}")
                return False
            with open(dst, "w") as f:  # the layout the committed copies have
                json.dump(_copied(run), f, indent=1)
        log(f"{a.name}: copied {len(TABLE_9_1)} runs")
        return True
    cmd = command_of(a, workers)
    log(f"{a.name}: {cmd}")
    with open(_path(f"{RESULTS}/.regenerate_{a.name.replace(':', '_')}.log"), "w") as f:
        rc = subprocess.run(cmd, shell=True, cwd=ROOT, stdout=f, stderr=subprocess.STDOUT).returncode
    wall = time.perf_counter() - t0
    if rc != 0:
        log(f"{a.name}: FAILED (exit {rc}) after {wall / 60:.1f} min; its output: "
            f"results/.regenerate_{a.name.replace(':', '_')}.log")
        return False
    if a.kind == "command":
        _record(a, wall)
    log(f"{a.name}: done in {wall / 60:.1f} min")
    return True


def _batches(artifacts: list[Artifact]) -> list[list[Artifact]]:
    """``artifacts`` in order, cut into runs of consecutive single-process artifacts (made side by side) and
    single artifacts that use the workers themselves."""
    out: list[list[Artifact]] = []
    for a in artifacts:
        if a.parallel and out and out[-1][0].parallel:
            out[-1].append(a)
        else:
            out.append([a])
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="store_true", help="re-make the stale artifacts (default: only list them)")
    ap.add_argument("--only", default="", help="comma-separated artifact names (see the listing)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--budget-min", type=float, default=float("inf"),
                    help="with --run: start no artifact whose estimate no longer fits in this many minutes")
    ap.add_argument("--verbose", action="store_true", help="list every stale run or row, not the first three")
    ap.add_argument("--assume-stale", action="store_true",
                    help="list what re-making every artifact would take (planning a change that stales every run)")
    args = ap.parse_args(argv)
    if args.assume_stale and args.run:
        print("error: --assume-stale only lists; to re-make something current, delete it or use --only", file=sys.stderr)
        return 2
    names = [n for n in args.only.split(",") if n]
    unknown = [n for n in names if n not in BY_NAME]
    if unknown:
        print(f"error: unknown artifacts {unknown}; allowed: {', '.join(BY_NAME)}", file=sys.stderr)
        return 2
    chosen = [a for a in ARTIFACTS if not names or a.name in names]
    manifest = load_manifest()
    todo: list[tuple[Artifact, float]] = []
    for a in chosen:
        reasons, minutes = status(a, manifest, args.assume_stale)
        if not reasons:
            print(f"current  {a.name}")
            continue
        todo.append((a, minutes))
        shown = reasons if args.verbose else reasons[:3]
        more = f" (+{len(reasons) - len(shown)} more)" if len(reasons) > len(shown) else ""
        print(f"STALE    {a.name}  ~{minutes:.0f} min: " + "; ".join(shown) + more)
    total = sum(m / (max(args.workers, 1) if a.parallel else 1) for a, m in todo)
    print(f"{len(todo)} of {len(chosen)} artifacts stale, about {total:.0f} min with {args.workers} workers "
          f"(estimates for an otherwise idle 2-core machine; single-process artifacts run {args.workers} at a time)")
    if not args.run or not todo:
        return 0
    left, failed = args.budget_min, []
    for batch in _batches(chosen):  # in order, each artifact re-checked: an earlier one may stale it (the copies)
        jobs = []
        for a in batch:
            reasons, m = status(a, load_manifest())
            cost = m / max(args.workers, 1) if a.parallel else m
            if not reasons:
                continue
            if cost > left:
                print(f"skipped  {a.name}: ~{cost:.0f} min does not fit the {left:.0f} min left")
                continue
            jobs.append(a)
            left -= cost
        if not jobs:
            continue
        parallel = jobs[0].parallel
        with ThreadPoolExecutor(max_workers=max(args.workers, 1) if parallel else 1) as pool:
            oks = list(pool.map(lambda a: make(a, 1 if parallel else args.workers), jobs))
        failed += [a.name for a, ok in zip(jobs, oks) if not ok]
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
