"""The leaderboard is resumable: a finished run is never recomputed, and the tables are rebuilt."""

import json
from pathlib import Path

import pytest

from prosthenv import leaderboard as lb


@pytest.fixture
def tiny_suite(monkeypatch):
    suite = {"version": 7, "description": "test", "episodes": 1, "seed": 0, "strides": 2,
             "conditions": {"flat-S1": {"env_id": "prosthenv/TransfemoralWalk-v0", "env_kwargs": {"subject": "S1"}}}}
    monkeypatch.setitem(lb.SUITES, "tiny", suite)
    return "tiny"


def test_second_run_recomputes_nothing_and_tables_rank(tiny_suite, tmp_path):
    logs = []
    board = lb.run_suite(tiny_suite, ["pd", "passive"], str(tmp_path), workers=1, log=logs.append)
    rows = board["conditions"]["flat-S1"]
    assert [r["policy"] for r in rows] == ["pd", "passive"]  # passive falls: ranked last
    run = json.loads((tmp_path / "runs" / "tiny" / "pd__flat-S1.json").read_text())
    assert run["suite"] == {"name": "tiny", "version": 7, "condition": "flat-S1"} and "versions" in run
    table = (tmp_path / "leaderboard.md").read_text()
    assert table.count("`pd`") == 1
    # the table names the commit its run files were made at (2 runs, one commit or "unknown" outside git;
    # "+dirty" when the code had uncommitted changes)
    assert f"`{lb.short_commit(run['git_commit'])}` (2)" in table.split("## Provenance")[1]
    page = (tmp_path / "leaderboard.html").read_text()
    assert page.count('<span title="pd">pd</span>') == 1 and page.count('<span title="passive">passive</span>') == 1
    import re

    images = re.findall(r'<img src="([^"]+)"', page)
    assert "plots/leaderboard_rmse.png" in images and "plots/flat-S1_tracking.png" in images
    assert all((tmp_path / src).stat().st_size > 1000 for src in images)  # every embedded plot exists
    ci = run["summary"]["ci95"]
    assert ci["fall_rate"][0] <= run["summary"]["fall_rate"] <= ci["fall_rate"][1]
    assert len(run["gait_cycle"]["knee_mean"]) == run["gait_cycle"]["bins"]
    logs.clear()
    lb.run_suite(tiny_suite, ["pd", "passive"], str(tmp_path), workers=1, log=logs.append)
    assert any("nothing to recompute" in m for m in logs)
    again = json.loads((tmp_path / "runs" / "tiny" / "pd__flat-S1.json").read_text())
    assert again["summary"] == run["summary"]


def test_unknown_suite_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="unknown suite"):
        lb.run_suite("nope", ["pd"], str(tmp_path))


def test_policies_run_only_on_envs_they_support(monkeypatch, tmp_path):
    """A knee–ankle controller is not run on the ankle-only transtibial id (nor pd with the SEA), nor an agent
    trained on the transfemoral env (its config.json says where it was trained)."""
    tt = "prosthenv/TranstibialWalk-v0"
    suite = {"version": 1, "description": "test", "episodes": 1, "seed": 0, "strides": 1,
             "conditions": {"tt": {"env_id": tt, "env_kwargs": {"subject": "S1"}},
                            "tt-sea": {"env_id": tt, "env_kwargs": {"subject": "S1", "sea": True}}}}
    monkeypatch.setitem(lb.SUITES, "tiny-tt", suite)
    agent = "sb3:" + str(Path(__file__).resolve().parents[1] / "results" / "agents" / "sac_residual_pd_S1" / "model.zip")
    board = lb.run_suite("tiny-tt", ["adc", "pd", "rmraic", agent], str(tmp_path), workers=1, log=lambda m: None)
    assert sorted(r["policy"] for r in board["conditions"]["tt"]) == ["pd", "rmraic"]  # the agent is transfemoral
    assert [r["policy"] for r in board["conditions"]["tt-sea"]] == ["rmraic"]


def test_suites_sharing_condition_names_write_to_different_default_folders():
    # the per-condition plots are named by condition: two suites with the same conditions in one folder
    # would overwrite each other's (a plain `prosthenv leaderboard` runs quick, not the reference full suite)
    names = sorted(lb.SUITES)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if set(lb.SUITES[a]["conditions"]) & set(lb.SUITES[b]["conditions"]):
                assert lb.default_out(a) != lb.default_out(b), (a, b)
    assert lb.default_out("full") == "results"


def test_runs_made_by_other_code_are_reported_and_rerun_on_request(tiny_suite, tmp_path):
    from prosthenv.fingerprint import code_fingerprint

    lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=lambda m: None)
    path = tmp_path / "runs" / "tiny" / "pd__flat-S1.json"
    run = json.loads(path.read_text())
    assert run["code_fingerprint"] == code_fingerprint("pd", "prosthenv/TransfemoralWalk-v0")
    assert "1 of 1 runs were made by the current code of their policy." in (tmp_path / "leaderboard.md").read_text()
    run["code_fingerprint"] = run["code_fingerprint_all"] = "0" * 64  # as if an older version of the code had made it
    path.write_text(json.dumps(run))
    logs = []
    lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=logs.append)  # reused, but reported
    assert any("nothing to recompute" in m for m in logs)
    assert "1 by other code (`pd` on flat-S1)" in (tmp_path / "leaderboard.md").read_text()
    logs.clear()
    lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=logs.append, rerun_stale=True)
    assert any("1 to run" in m for m in logs)
    assert json.loads(path.read_text())["code_fingerprint"] == code_fingerprint("pd", "prosthenv/TransfemoralWalk-v0")


def test_documentation_edits_do_not_change_the_code_fingerprint():
    from prosthenv.fingerprint import source_digest

    code = "def f(x):\n    return 2 * x\n"
    documented = 'def f(x):\n    """Twice x (eq. 1)."""\n    # a comment\n    return 2 * x\n'
    assert source_digest(code) == source_digest(documented)
    assert source_digest(code) != source_digest("def f(x):\n    return 3 * x\n")


def test_a_run_is_stale_only_when_its_own_policy_code_or_the_environment_changes():
    # editing one baseline must not make every other policy's runs stale (a full re-run is ~50 min)
    from prosthenv.fingerprint import code_fingerprint, policy_modules

    mods = {p: {m.split(":", 1)[1] for m in policy_modules(p)}
            for p in ("pd", "pd-mode", "vi-tuned", "idclfqp-sensor", "idclfqp-oracle", "adc", "passive")}
    assert mods["pd"] == mods["pd-mode"] == {"pd.py"}
    assert mods["vi-tuned"] == {"variable_impedance.py", "pd.py"}  # its ankle is pd's PDConfig
    assert {"idclfqp.py", "desired.py"} <= mods["idclfqp-sensor"] and "pd.py" not in mods["idclfqp-sensor"]
    assert "oracle.py" in mods["idclfqp-oracle"] and "oracle.py" not in mods["idclfqp-sensor"]
    assert "adaptive.py" in mods["adc"] and "idclfqp.py" not in mods["adc"]
    assert mods["passive"] == {"passive.py"}
    assert "__init__.py" not in set().union(*mods.values())  # the registry (every import) is not a dependency
    model = Path(__file__).resolve().parents[1] / "results" / "agents" / "ppo_residual_pd_S1" / "model.zip"
    agent = {m.split(":", 1)[1] for m in policy_modules(f"sb3:{model}")}
    assert {"policy.py", "wrappers.py", "pd.py"} <= agent and "idclfqp.py" not in agent  # a residual on pd
    # the configuration a registry entry builds enters its policy's fingerprint
    tf = "prosthenv/TransfemoralWalk-v0"
    assert code_fingerprint("pd", tf) != code_fingerprint("pd-mode", tf)
    assert code_fingerprint("impedance-fsm", tf) != code_fingerprint("impedance-fsm-tuned", tf)
    assert code_fingerprint("idclfqp-sensor", tf) != code_fingerprint("idclfqp-nosensor", tf)
    with pytest.raises(ValueError, match="env id"):
        code_fingerprint("pd")


def test_a_transfemoral_run_does_not_depend_on_the_modules_only_the_transtibial_env_imports():
    # editing the transtibial env or its SEA must re-run the transtibial suite only, not the 150 min of
    # transfemoral runs; what a run's policy imports from the environment package counts for it
    from prosthenv.fingerprint import env_fingerprint, env_modules

    tf, tt = "prosthenv/TransfemoralWalk-v0", "prosthenv/TranstibialWalk-v0"
    tf_pd, tt_pd = set(env_modules(tf, "pd")), set(env_modules(tt, "pd"))
    only_tt = {"prosthenv:envs/transtibial.py", "prosthenv:sea.py"}
    assert only_tt <= tt_pd and not only_tt & tf_pd
    assert {"prosthenv:human.py", "prosthenv:sim.py", "prosthenv:evaluate.py", "prosthenv:metrics.py",
            "prosthenv:__init__.py", "prosthenv:envs/__init__.py"} <= tf_pd
    assert not {"prosthenv:cli.py", "prosthenv:leaderboard.py", "prosthenv:fingerprint.py"} & tt_pd
    # a model-based policy brings the controller-side model it imports (Pinocchio), pd does not
    assert "prosthenv:model/pinocchio_model.py" in set(env_modules(tf, "idclfqp-sensor")) - tf_pd
    # the realistic preset is the same env class: one fingerprint (its preset kwargs live in __init__)
    assert env_fingerprint("prosthenv/TransfemoralWalkRealistic-v0", "pd") == env_fingerprint(tf, "pd")
    assert env_fingerprint(tt, "pd") != env_fingerprint(tf, "pd")
    # an id this package does not register: the whole package counts
    assert set(env_modules("CartPole-v1")) >= tt_pd


def test_env_modules_define_and_never_act_at_import():
    # the env fingerprint hashes a package's __init__ but follows only the imports a run's own modules
    # make: that is sound only while importing a module runs definitions, nothing that changes another
    # module (prosthenv/__init__.py registers the env ids; it is in every run's fingerprint)
    import ast

    from prosthenv.fingerprint import _package_files

    allowed = (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.ClassDef, ast.Assign, ast.AnnAssign, ast.If, ast.Try)
    for key, path in _package_files(("prosthenv",)):
        if not key.endswith(".py") or key == "prosthenv:__init__.py":
            continue
        for node in ast.parse(Path(path).read_text()).body:
            if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
                continue  # a docstring
            assert isinstance(node, allowed), f"{key}:{node.lineno}: top-level {type(node).__name__} runs at import"


def test_runs_made_by_identical_code_before_per_policy_fingerprints_stay_current(tiny_suite, tmp_path):
    from prosthenv.fingerprint import code_fingerprint

    lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=lambda m: None)
    path = tmp_path / "runs" / "tiny" / "pd__flat-S1.json"
    run = json.loads(path.read_text())
    assert run["code_fingerprint_all"] == code_fingerprint()
    run["code_fingerprint"] = run.pop("code_fingerprint_all")  # as the leaderboard wrote it before stop 23
    path.write_text(json.dumps(run))
    logs = []
    lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=logs.append, rerun_stale=True)
    assert any("nothing to recompute" in m for m in logs)  # the whole code was the same: not re-run
    run = json.loads(path.read_text())
    assert (run["code_fingerprint"] == code_fingerprint("pd", "prosthenv/TransfemoralWalk-v0")
            and run["code_fingerprint_all"] == code_fingerprint())
    assert "1 of 1 runs were made by the current code of their policy." in (tmp_path / "leaderboard.md").read_text()


def _cycle(bins: int, knee_err: list[float], ankle_err: float, scatter: float = 0.0) -> dict:
    ref = [0.1 * b for b in range(bins)]
    return {"bins": bins, "n": [10] * bins, "knee_mean": [r + e for r, e in zip(ref, knee_err)], "knee_ref_mean": ref,
            "ankle_mean": [r + ankle_err for r in ref], "ankle_ref_mean": ref,
            "knee_sd": [scatter] * bins, "ankle_sd": [scatter] * bins}


def test_mean_cycle_rmse_is_the_rms_of_the_mean_cycles_error_and_ignores_stride_scatter():
    # a bias of +0.02 on half the bins and -0.02 on the others: RMS 0.02, whatever the scatter around the mean
    cycle = _cycle(4, [0.02, -0.02, 0.02, -0.02], 0.01, scatter=0.5)
    out = lb.mean_cycle_rmse(cycle)
    assert out["knee"] == pytest.approx(0.02) and out["ankle"] == pytest.approx(0.01)
    cycle["n"][2] = 0  # a phase bin the run never reached: no mean cycle
    assert lb.mean_cycle_rmse(cycle) == {"knee": None, "ankle": None}
    assert lb.mean_cycle_rmse(None) == {"knee": None, "ankle": None}


def test_full_suite_tables_show_the_thesis_table_9_1_beside_the_thesis_hardware_rows():
    def row(policy, fall, knee, ankle):
        return {"policy": policy, "fall_rate": fall, "rmse_knee": knee, "rmse_ankle": ankle,
                "rmse_mean_cycle_knee": knee / 2, "rmse_mean_cycle_ankle": ankle / 2}

    board = {"conditions": {"flat-S1": [row("idclfqp-sensor", 0.0, 0.011, 0.036), row("vi", 1.0, 0.5, 0.4)],
                            "flat-S2": [row("idclfqp-sensor", 0.0, 0.008, 0.065), row("vi", 0.2, 0.3, 0.2)]}}
    lines = lb.table_9_1(board)
    sensor = next(x for x in lines if x.startswith("| `idclfqp-sensor`"))
    assert sensor == "| `idclfqp-sensor` | 0.0110 (0.0055) | 0.0080 (0.0040) | 0.0360 (0.0180) | 0.0650 (0.0325) |"
    assert next(x for x in lines if x.startswith("| `vi`")) == "| `vi` | – | – | – | – |"  # runs with falls: no entry
    assert "| thesis hardware, sensor | 0.0228 | 0.0230 | 0.0179 | 0.0150 |" in lines
    assert lb.table_9_1({"conditions": {"tt-flat-S1": []}}) == []  # other suites: no such section


def test_dry_run_names_the_code_that_made_a_run_stale_and_runs_nothing(tiny_suite, tmp_path):
    # a re-run of the full suites costs hours: a user must see what would run, and why, before starting it
    lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=lambda m: None)
    path = tmp_path / "runs" / "tiny" / "pd__flat-S1.json"
    run = json.loads(path.read_text())
    assert run["code_parts"]["prosthenv:human.py"] and run["code_parts"]["prosthenv.baselines:pd.py"]
    assert "prosthenv:envs/transtibial.py" not in run["code_parts"]  # not a transfemoral run's code
    # as if the run had been made before an edit of the virtual human and of nothing else
    run["code_fingerprint"] = run["code_fingerprint_all"] = "0" * 64
    run["code_parts"]["prosthenv:human.py"] = "f" * 16
    path.write_text(json.dumps(run))
    logs = []
    assert lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=logs.append, rerun_stale=True,
                        dry_run=True) is None
    assert "would run pd on flat-S1: code: prosthenv:human.py" in logs
    assert json.loads(path.read_text())["code_fingerprint"] == "0" * 64  # nothing ran
    del run["code_parts"]
    path.write_text(json.dumps(run))
    logs.clear()
    lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=logs.append, rerun_stale=True, dry_run=True)
    assert "would run pd on flat-S1: code: unknown" in logs
    path.unlink()
    logs.clear()
    lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=logs.append, dry_run=True)
    assert "would run pd on flat-S1: missing" in logs


def test_running_one_more_policy_adds_its_rows_instead_of_replacing_the_table(tiny_suite, tmp_path):
    lb.run_suite(tiny_suite, ["pd"], str(tmp_path), workers=1, log=lambda m: None)
    board = lb.run_suite(tiny_suite, ["passive"], str(tmp_path), workers=1, log=lambda m: None)
    assert [r["policy"] for r in board["conditions"]["flat-S1"]] == ["pd", "passive"]
    assert "`pd`" in (tmp_path / "leaderboard.md").read_text()
    # a run file whose policy cannot be loaded here (a deleted agent) is left out, and said so
    gone = json.loads((tmp_path / "runs" / "tiny" / "pd__flat-S1.json").read_text())
    gone["policy"] = "sb3:deleted/model.zip"
    (tmp_path / "runs" / "tiny" / "sb3_deleted_model.zip__flat-S1.json").write_text(json.dumps(gone))
    logs = []
    board = lb.run_suite(tiny_suite, ["passive"], str(tmp_path), workers=1, log=logs.append)
    assert [r["policy"] for r in board["conditions"]["flat-S1"]] == ["pd", "passive"]
    assert any("not in the tables: sb3:deleted/model.zip" in m for m in logs)


def test_transtibial_tables_rank_on_the_device_ankle_not_the_persons_own_knee():
    # On TranstibialWalk-v0 the knee is the amputee's own (the virtual human drives it): a controller must not
    # win or lose rank by how the person's knee happens to follow the reference.
    from prosthenv.leaderboard import _score, ranked_joints

    tt, tf = "prosthenv/TranstibialWalk-v0", "prosthenv/TransfemoralWalk-v0"
    assert ranked_joints(tt, {}) == ranked_joints(tt, {"sea": True}) == ("ankle",)
    assert ranked_joints(tt, {"sea": True, "sea_command": "torque"}) == ("ankle",)
    assert ranked_joints(tf, {"terrain": "stairs"}) == ("knee", "ankle")
    better_ankle = {"fall_rate": 0.0, "rmse_knee": 0.25, "rmse_ankle": 0.05}
    better_knee = {"fall_rate": 0.0, "rmse_knee": 0.15, "rmse_ankle": 0.08}
    order = sorted([better_knee, better_ankle], key=lambda r: _score(r, ranked_joints(tt)))
    assert order[0] is better_ankle
    order = sorted([better_ankle, better_knee], key=lambda r: _score(r, ranked_joints(tf)))
    assert order[0] is better_knee
    assert _score({"fall_rate": 0.2, "rmse_knee": 0.0, "rmse_ankle": 0.0}) > _score(better_ankle)  # falls first
