"""SB3 path end to end: train (tiny), save, load as a policy, evaluate through the shared protocol."""

import json

import gymnasium as gym
import numpy as np
import pytest

from prosthenv.agents import ResidualAction, load_hyperparams, train, wrap_for_agent
from prosthenv.evaluate import evaluate


def test_residual_action_is_baseline_plus_scaled_correction():
    env = wrap_for_agent(gym.make("prosthenv/TransfemoralWalk-v0"), residual="pd", residual_scale=0.3)
    assert isinstance(env, ResidualAction) and env.action_space.shape == (2,)
    obs, _ = env.reset(seed=0)
    base, _ = env.baseline.predict(obs)
    assert np.allclose(env.action(np.zeros(2)), base, atol=1e-5)
    assert np.all(np.abs(env.action(np.ones(2))) <= env.tau_max + 1e-6)


def test_hyperparams_are_versioned_yaml_and_bad_algo_is_rejected():
    hp = load_hyperparams("ppo", "prosthenv/TransfemoralWalk-v0")
    assert hp["policy"] == "MlpPolicy" and hp["n_timesteps"] > 0
    with pytest.raises(ValueError, match="unknown algorithm"):
        load_hyperparams("dqn", "prosthenv/TransfemoralWalk-v0")


def test_train_save_load_evaluate(tmp_path):
    path = train("ppo", timesteps=1024, n_envs=1, out=str(tmp_path / "ppo"), residual="pd", seed=0)
    cfg = json.loads((tmp_path / "ppo" / "config.json").read_text())
    assert cfg["algo"] == "ppo" and cfg["residual"] == "pd"
    doc = evaluate(f"sb3:{path}", "prosthenv/TransfemoralWalk-v0", {}, episodes=1, strides=2, seed=0)
    assert doc["policy"] == f"sb3:{path}" and doc["episodes"][0]["strides"] >= 1
    with pytest.raises(ValueError, match="sb3 policy"):
        evaluate(f"sb3:{tmp_path}/missing.zip", "prosthenv/TransfemoralWalk-v0", {}, episodes=1, strides=1)
