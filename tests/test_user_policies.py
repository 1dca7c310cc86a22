"""A researcher's own controller, named ``py:FILE.py:FACTORY``, runs everywhere a policy name is taken."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from prosthenv import leaderboard as lb
from prosthenv.baselines import is_policy, list_policies, make_policy, policy_env_kwargs, policy_error, supports

ROOT = Path(__file__).resolve().parents[1]
TEMPLATE = f"py:{ROOT / 'examples' / 'my_controller.py'}:SpringDamper"
TF, TT = "prosthenv/TransfemoralWalk-v0", "prosthenv/TranstibialWalk-v0"


def test_the_template_controller_acts_exactly_like_the_built_in_pd_it_reimplements():
    env = gym.make(TF, subject="S2", max_strides=2)
    try:
        mine, pd = make_policy(TEMPLATE, env), make_policy("pd", env)
        obs, _ = env.reset(seed=3)
        steps = 0
        while True:
            a = mine.predict(obs)[0]
            np.testing.assert_array_equal(a, pd.predict(obs)[0])
            obs, _, term, trunc, _ = env.step(a)
            steps += 1
            if term or trunc:
                break
        assert steps > 300  # two strides walked
    finally:
        env.close()
    assert TEMPLATE not in list_policies()  # loaded on use, not listed among the built-ins


def _write(tmp_path, body: str, name: str = "ctrl.py") -> str:
    path = tmp_path / name
    path.write_text(body)
    return str(path)


CONSTANT = """
import numpy as np
class Hold:
    ENV_KWARGS = {"obs_mode": "intent"}
    ACTUATIONS = ("knee_ankle", "ankle")
    def __init__(self, env):
        if env.unwrapped.obs_mode != "intent":
            raise ValueError("made without its ENV_KWARGS")
        self.n = env.action_space.shape[0]
    def reset(self):
        pass
    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.full(self.n, TORQUE, dtype=np.float32), state
TORQUE = 1.0
"""


def test_declared_env_kwargs_and_actuations_decide_where_a_user_controller_runs(tmp_path):
    spec = f"py:{_write(tmp_path, CONSTANT)}:Hold"
    assert is_policy(spec) and policy_env_kwargs(spec) == {"obs_mode": "intent"}
    assert supports(spec, TT) and not supports(spec, TT, {"sea": True})
    from prosthenv.evaluate import evaluate

    doc = evaluate(spec, TT, {"subject": "S1"}, episodes=1, strides=1, seed=0)  # Hold checks its obs_mode
    assert doc["policy"] == spec and doc["summary"]["episodes"] == 1


@pytest.mark.parametrize("spec, why", [
    ("py:nothing_here.py:Foo", "no file"),
    ("py:ctrl.py", "expected py:"),
    ("py:ctrl.py:Missing", "defines no 'Missing'"),
    ("py:ctrl.py:TORQUE", "must be a class or function"),
    ("py:no_such_module_xyz:Foo", "cannot import module"),
])
def test_bad_user_policy_names_say_what_is_wrong(tmp_path, monkeypatch, spec, why):
    monkeypatch.chdir(tmp_path)
    _write(tmp_path, CONSTANT)
    assert why in policy_error(spec) and not is_policy(spec)
    env = gym.make(TF, max_strides=1)
    try:
        with pytest.raises(ValueError, match=why.split("'")[0]):
            make_policy(spec, env)
    finally:
        env.close()


def test_the_leaderboard_runs_a_user_controller_and_its_file_edits_make_its_runs_stale(tmp_path, monkeypatch):
    suite = {"version": 1, "description": "test", "episodes": 1, "seed": 0, "strides": 1,
             "conditions": {"flat-S1": {"env_id": TF, "env_kwargs": {"subject": "S1"}}}}
    monkeypatch.setitem(lb.SUITES, "tiny-user", suite)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine").mkdir()
    path = _write(tmp_path / "mine", CONSTANT.replace("ctrl", "x"), "hold.py")
    spec = "py:mine/hold.py:Hold"
    board = lb.run_suite("tiny-user", ["passive", spec], str(tmp_path / "out"), workers=2, log=lambda m: None)
    assert sorted(r["policy"] for r in board["conditions"]["flat-S1"]) == sorted(["passive", spec])
    assert "--policies" in lb.regenerate_command(board) and spec in lb.regenerate_command(board)
    run = json.loads(next((tmp_path / "out" / "runs" / "tiny-user").glob("py_mine*")).read_text())
    assert any(k.startswith("user:") for k in run["code_parts"])
    # editing the controller's file makes its run stale (in a fresh process: the fingerprints are cached)
    Path(path).write_text(CONSTANT.replace("TORQUE = 1.0", "TORQUE = 2.0"))
    code = ("import sys; from prosthenv import leaderboard as lb; "
            f"lb.SUITES['tiny-user'] = {suite!r}; "
            f"lb.run_suite('tiny-user', ['passive', {spec!r}], 'out', workers=1, log=print, rerun_stale=True, dry_run=True)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    stale = [line for line in r.stdout.splitlines() if "would run" in line]
    assert len(stale) == 1 and spec in stale[0] and "user:" in stale[0], r.stdout


def test_the_cli_evaluates_a_user_controller_and_reports_a_bad_one(tmp_path):
    out = tmp_path / "mine.json"
    r = subprocess.run([sys.executable, "-m", "prosthenv.cli", "evaluate", "--policy", TEMPLATE, "--episodes", "1",
                        "--strides", "1", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["policy"] == TEMPLATE
    r = subprocess.run([sys.executable, "-m", "prosthenv.cli", "evaluate", "--policy", "py:missing.py:X"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and "no file 'missing.py'" in r.stderr
