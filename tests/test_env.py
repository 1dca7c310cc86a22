"""Behaviour of the environment a user relies on."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

from prosthenv.baselines import list_policies, make_policy


def test_gymnasium_env_checker(make_env):
    env = make_env(max_strides=2)
    gym_check_env(env.unwrapped, skip_render_check=True)


def test_sb3_env_checker(make_env):
    from stable_baselines3.common.env_checker import check_env

    check_env(make_env(max_strides=2).unwrapped, warn=True)


def test_observation_and_action_spaces(make_env):
    env = make_env()
    assert env.action_space.shape == (2,)
    assert env.action_space.dtype == np.float32
    np.testing.assert_allclose(env.action_space.high, [120.0, 175.0])
    obs, info = env.reset(seed=0)
    assert obs.shape == (19,) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)
    for key in ("phase", "domain", "desired", "actual", "fall", "strides"):
        assert key in info
    full = make_env(obs_mode="full")
    assert full.reset(seed=0)[0].shape == (45,)


def _rollout(env, seed, steps=300):
    pol = make_policy("pd", env)
    obs, _ = env.reset(seed=seed)
    traj = [obs]
    for _ in range(steps):
        obs, _, term, trunc, _ = env.step(pol.predict(obs)[0])
        traj.append(obs)
        if term or trunc:
            break
    return np.array(traj)


def test_same_seed_same_trajectory_bitwise(make_env):
    a = _rollout(make_env(), seed=3)
    b = _rollout(make_env(), seed=3)
    assert a.shape == b.shape and np.array_equal(a, b)
    env = make_env()
    c1, c2 = _rollout(env, seed=3), _rollout(env, seed=3)  # same env, reset twice
    assert np.array_equal(c1, a) and np.array_equal(c2, a)
    d = _rollout(make_env(), seed=4)
    assert not np.array_equal(a[: len(d)], d[: len(a)])


def test_bad_actions(make_env):
    env = make_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0], dtype=np.float32))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([0.0, np.inf]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))
    _, _, _, _, info = env.step(np.array([1e4, -1e4]))
    np.testing.assert_allclose(info["torque"], [120.0, -175.0])
    assert info["clipped"] == 1


def test_bad_kwargs():
    with pytest.raises(ValueError, match="obs_mode"):
        gym.make("prosthenv/TransfemoralWalk-v0", obs_mode="pixels")
    with pytest.raises(ValueError, match="reward weight"):
        gym.make("prosthenv/TransfemoralWalk-v0", reward_weights={"style": 1.0})
    with pytest.raises(ValueError, match="finite number"):
        gym.make("prosthenv/TransfemoralWalk-v0", reward_weights={"speed": float("nan")})
    with pytest.raises(ValueError, match="integer multiple"):
        gym.make("prosthenv/TransfemoralWalk-v0", control_hz=300)
    with pytest.raises(ValueError, match="human_hz"):
        gym.make("prosthenv/TransfemoralWalk-v0", human_hz=75)


def test_human_config_as_json_overrides(make_env):
    """``human_config`` as a dict of overrides (what ``--env-kwargs`` JSON gives) is the same human as
    the dataclass, a changed gain changes the walk, and an unknown key is a clear error."""
    from prosthenv.human import HumanConfig

    as_dict = _rollout(make_env(human_config={"fp_kv": 0.4, "clearance": [0.08, 0.15, 0.08]}), seed=0)
    as_obj = _rollout(make_env(human_config=HumanConfig(fp_kv=0.4)), seed=0)
    assert np.array_equal(as_dict, as_obj)
    default = _rollout(make_env(), seed=0)
    assert not np.array_equal(as_dict[: len(default)], default[: len(as_dict)])
    with pytest.raises(ValueError, match="unknown human_config keys.*fp_kv"):
        make_env(human_config={"fp_gain": 0.4})
    with pytest.raises(TypeError, match="human_config"):
        make_env(human_config=0.4)


def test_reward_terms_in_info(make_env):
    env = make_env()
    obs, _ = env.reset(seed=0)
    pol = make_policy("pd", env)
    _, r, _, _, info = env.step(pol.predict(obs)[0])
    assert set(info["reward_terms"]) == {"track", "alive", "effort", "speed"}
    assert r == pytest.approx(sum(info["reward_terms"].values()))


def test_speed_reward_term_penalises_leaving_the_target_speed(make_env):
    """``reward_weights={"speed": w}`` adds −w·((v̄ − v*)/v*)², v̄ the human's stride-averaged speed."""
    env = make_env(reward_weights={"speed": 10.0})
    obs, _ = env.reset(seed=0)
    pol = make_policy("pd", env)
    for _ in range(300):
        obs, r, term, trunc, info = env.step(pol.predict(obs)[0])
    h = env.unwrapped.human
    expected = -10.0 * ((h.mean_speed - h.speed) / h.speed) ** 2
    assert info["reward_terms"]["speed"] == pytest.approx(expected)
    assert expected < 0.0
    assert r == pytest.approx(sum(info["reward_terms"].values()))


def test_registry():
    assert {"pd", "passive"} <= set(list_policies())
    with pytest.raises(ValueError, match="unknown policy"):
        make_policy("nope", gym.make("prosthenv/TransfemoralWalk-v0"))


def test_render_rgb_array(make_env):
    pytest.importorskip("OpenGL")
    env = make_env(render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    try:
        img = env.render()
    except Exception as exc:  # no offscreen GL on this machine
        pytest.skip(f"offscreen rendering unavailable: {exc}")
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8 and img.std() > 0
