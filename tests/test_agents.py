"""SB3 path end to end: train (short), evaluate periodically, resume, save, load as a policy, evaluate
through the shared protocol; the same YAML trains under rl-zoo3 and its output loads as a policy."""

import json
import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

from prosthenv.agents import (HYPERPARAMS_DIR, ResidualAction, SB3Policy, load_hyperparams, residual_of,
                              resolve_wrapper, train, wrap_for_agent, wrap_from_spec)
from prosthenv.evaluate import evaluate

ENV = "prosthenv/TransfemoralWalk-v0"


def test_residual_action_is_baseline_plus_scaled_correction():
    env = wrap_for_agent(gym.make(ENV), residual="pd", residual_scale=0.3)
    assert isinstance(env, ResidualAction) and env.action_space.shape == (2,)
    obs, _ = env.reset(seed=0)
    base, _ = env.baseline.predict(obs)
    assert np.allclose(env.action(np.zeros(2)), base, atol=1e-5)
    assert np.all(np.abs(env.action(np.ones(2))) <= env.tau_max + 1e-6)


def test_unit_action_fits_the_transtibial_ankle_only_action():
    env = wrap_from_spec(gym.make("prosthenv/TranstibialWalk-v0"), ["prosthenv.agents.UnitAction"])
    assert env.action_space.shape == (1,)
    assert np.allclose(env.action(np.ones(1)), env.unwrapped.torque_limit)


def test_hyperparams_are_versioned_yaml_and_bad_input_is_rejected():
    for algo in ("ppo", "sac", "td3"):
        hp = load_hyperparams(algo, ENV)
        assert hp["policy"] == "MlpPolicy" and hp["n_timesteps"] > 0 and "env_wrapper" in hp
    with pytest.raises(ValueError, match="unknown algorithm"):
        load_hyperparams("dqn", ENV)
    with pytest.raises(ValueError, match="cannot be imported"):
        wrap_from_spec(gym.make(ENV), ["prosthenv.agents.NoSuchWrapper"])
    with pytest.raises(ValueError, match="residual scale"):
        wrap_for_agent(gym.make(ENV), residual="pd", residual_scale=2.0)
    yaml_spec = load_hyperparams("ppo", ENV)["env_wrapper"]
    assert residual_of(resolve_wrapper(yaml_spec, "none", None)) == (None, 1.0)
    assert residual_of(resolve_wrapper(yaml_spec, "impedance-fsm", 0.2)) == ("impedance-fsm", 0.2)


@pytest.mark.parametrize("total", [6144, pytest.param(20480, marks=pytest.mark.slow)])
def test_train_evaluate_resume_load(tmp_path, total):
    """A short PPO run (20k steps in the slow suite): periodic benchmark evaluation, checkpoints,
    resume, best and final agents load and are evaluated by the same `evaluate` as the baselines."""
    out = str(tmp_path / "ppo")
    first = total * 4 // 5
    kw = dict(n_envs=1, out=out, residual="pd", residual_scale=0.1, seed=0, eval_freq=total * 3 // 10,
              eval_episodes=1, eval_strides=2)
    train("ppo", timesteps=first, **kw)
    path = train("ppo", timesteps=total, resume=True, **kw)
    cfg = json.loads((tmp_path / "ppo" / "config.json").read_text())
    assert cfg["status"] == "done" and cfg["trained_timesteps"] == total and cfg["residual"] == "pd"
    evals = json.loads((tmp_path / "ppo" / "evaluations.json").read_text())
    assert [e["timesteps"] for e in evals] == sorted(e["timesteps"] for e in evals) and len(evals) >= 2
    assert evals[-1]["timesteps"] > first  # the resumed part evaluated too
    for model in (path, os.path.join(out, "best_model.zip")):
        doc = evaluate(f"sb3:{model}", ENV, {}, episodes=1, strides=2, seed=0)
        assert doc["episodes"][0]["strides"] >= 1 and doc["summary"]["rmse_knee"] is not None
    with pytest.raises(ValueError, match="cannot resume"):
        train("ppo", timesteps=24576, resume=True, **{**kw, "residual": "impedance-fsm"})
    with pytest.raises(ValueError, match="sb3 policy"):
        evaluate(f"sb3:{tmp_path}/missing.zip", ENV, {}, episodes=1, strides=1)


def test_deployed_agent_acts_as_trained(tmp_path):
    """SB3Policy's action = the training wrapper's action for the same agent output."""
    path = train("ppo", timesteps=256, n_envs=1, out=str(tmp_path / "a"), residual="pd", residual_scale=0.1,
                 env_kwargs={"subject": "S2"})
    with open(tmp_path / "a" / "config.json") as f:  # the YAML's env_kwargs (reward's speed term) + the caller's
        assert json.load(f)["env_kwargs"] == {**load_hyperparams("ppo", ENV)["env_kwargs"], "subject": "S2"}
    env = gym.make(ENV)
    policy = SB3Policy(env, path)
    wrapped = wrap_for_agent(gym.make(ENV), residual="pd", residual_scale=0.1)
    obs, _ = env.reset(seed=3)
    wrapped.reset(seed=3)
    policy.reset()
    torque, _ = policy.predict(obs)
    x = np.clip((obs - policy.obs_rms.mean) / np.sqrt(policy.obs_rms.var + policy.eps), -policy.clip, policy.clip)
    a, _ = policy.model.predict(x.astype(np.float32), deterministic=True)
    assert np.allclose(torque, wrapped.action(a), atol=1e-5)


def test_rl_zoo3_trains_with_our_yaml_and_its_agent_is_a_policy(tmp_path):
    pytest.importorskip("rl_zoo3")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", ENV, "--gym-packages", "prosthenv",
           "--conf-file", os.path.join(HYPERPARAMS_DIR, "ppo.yml"), "-n", "1024", "-params", "n_envs:1",
           "--eval-freq", "-1", "-f", str(tmp_path / "logs"), "--seed", "0"]
    subprocess.run(cmd, check=True, capture_output=True, cwd=tmp_path, timeout=600)
    (zip_path,) = list((tmp_path / "logs" / "ppo").glob("*/*.zip"))
    env = gym.make(ENV)
    policy = SB3Policy(env, str(zip_path))
    name, scale = residual_of(load_hyperparams("ppo", ENV)["env_wrapper"])
    assert policy.residual is not None and policy.scale == scale and policy.obs_rms is not None
    doc = evaluate(f"sb3:{zip_path}", ENV, {}, episodes=1, strides=2, seed=0)
    assert doc["episodes"][0]["strides"] >= 1


def test_leaderboard_reruns_an_agent_retrained_under_the_same_path(tmp_path, monkeypatch):
    from prosthenv import leaderboard as lb

    suite = {"version": 1, "description": "test", "episodes": 1, "seed": 0, "strides": 1,
             "conditions": {"flat-S1": {"env_id": ENV, "env_kwargs": {"subject": "S1"}}}}
    monkeypatch.setitem(lb.SUITES, "tiny-agent", suite)
    kw = dict(timesteps=256, n_envs=1, out=str(tmp_path / "a"), residual="pd", residual_scale=0.1)
    name = f"sb3:{train('ppo', seed=0, **kw)}"
    logs: list[str] = []
    board = lb.run_suite("tiny-agent", [name], str(tmp_path / "lb"), workers=1, log=logs.append)
    assert [r["policy"] for r in board["conditions"]["flat-S1"]] == [name]  # the agent is on the board
    lb.run_suite("tiny-agent", [name], str(tmp_path / "lb"), workers=1, log=logs.append)
    assert any("nothing to recompute" in m for m in logs)
    train("ppo", seed=1, **kw)  # a different agent, same file name
    logs.clear()
    lb.run_suite("tiny-agent", [name], str(tmp_path / "lb"), workers=1, log=logs.append)
    assert any("0 already done, 1 to run" in m for m in logs)
    board = lb.write_tables("tiny-agent", [name], str(tmp_path / "lb"))
    assert [r["policy"] for r in board["conditions"]["flat-S1"]] == [name]
