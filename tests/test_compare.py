"""``prosthenv compare``: two policies' episodes pair up by seed."""

import subprocess
import sys

import pytest

from prosthenv import leaderboard as lb
from prosthenv.compare import compare, compare_runs, sign_test_p


def _run(knee: list[float], fell: list[bool], seed0: int = 0) -> dict:
    return {"episodes": [{"seed": seed0 + i, "fell": f, "speed_mps": 1.0 + k,
                          "rmse": {"knee": {"all": k}, "ankle": {"all": 2 * k}}}
                         for i, (k, f) in enumerate(zip(knee, fell))]}


def test_paired_differences_cancel_what_the_seeds_share_and_fallen_seeds_are_left_out():
    a = _run([0.10, 0.20, 0.30, 0.40, 9.0], [False] * 4 + [True])
    b = _run([0.11, 0.21, 0.31, 0.41, 0.5], [False] * 5)
    r = compare_runs(a, b)
    knee = r["metrics"]["knee"]
    assert r["walked_both"] == 4 and knee["n"] == 4 and knee["a_lower"] == 4
    assert knee["mean_diff"] == pytest.approx(-0.01)
    lo, hi = knee["ci95"]
    assert lo == pytest.approx(-0.01) and hi == pytest.approx(-0.01)  # the seed-to-seed spread cancels
    assert r["falls"] == {"a": 1, "b": 0, "only_a": 1, "only_b": 0, "p": 1.0}
    with pytest.raises(ValueError, match="share no seed"):
        compare_runs(a, _run([0.1], [False], seed0=100))


def test_sign_test_p_values():
    assert sign_test_p(0, 0) == 1.0
    assert sign_test_p(0, 5) == pytest.approx(2 / 32)
    assert sign_test_p(5, 5) == pytest.approx(2 / 32)
    assert sign_test_p(2, 4) == 1.0


def test_compare_reads_the_leaderboard_run_files(monkeypatch, tmp_path):
    suite = {"version": 1, "description": "test", "episodes": 2, "seed": 0, "strides": 1,
             "conditions": {"flat-S1": {"env_id": "prosthenv/TransfemoralWalk-v0", "env_kwargs": {"subject": "S1"}}}}
    monkeypatch.setitem(lb.SUITES, "tiny-cmp", suite)
    with pytest.raises(ValueError, match="run `prosthenv leaderboard"):
        compare("tiny-cmp", "pd", "passive", str(tmp_path))
    lb.run_suite("tiny-cmp", ["pd", "pd-mode"], str(tmp_path), workers=1, log=lambda m: None)
    r = compare("tiny-cmp", "pd", "pd-mode", str(tmp_path))["flat-S1"]
    assert r["seeds"] == 2 and set(r["metrics"]) == {"knee", "ankle", "speed"}


def test_compare_cli_says_what_is_missing(tmp_path):
    r = subprocess.run([sys.executable, "-m", "prosthenv.cli", "compare", "pd", "nobody", "--out", str(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "has run files of both" in r.stderr
