"""Disturbance protocol (Azimi et al. 2019): pushes at prosthesis toe-off, obstacles, MDT search."""

import numpy as np
import pytest

from prosthenv.baselines import make_policy
from prosthenv.cli import main
from prosthenv.disturbance import max_tolerated, parse_disturbance


def test_disturbance_kwargs_are_validated():
    assert parse_disturbance(None) is None
    assert parse_disturbance({"push_x_n": 0.0}) is None
    assert parse_disturbance({"push_x_n": 20})["push_duration_s"] == 0.01
    with pytest.raises(ValueError, match="unknown disturbance keys"):
        parse_disturbance({"push_y_n": 3})
    with pytest.raises(ValueError, match="obstacle_m"):
        parse_disturbance({"obstacle_m": 0.5})
    with pytest.raises(ValueError, match="number"):
        parse_disturbance({"push_x_n": "strong"})


def _run(env, steps=600, seed=0):
    pol = make_policy("pd", env)
    obs, info = env.reset(seed=seed)
    xs, fell = [], False
    for _ in range(steps):
        a, _ = pol.predict(obs)
        obs, _, term, trunc, info = env.step(a)
        xs.append(env.unwrapped.sim.qpos[:3].copy())
        if term or trunc:
            fell = term
            break
    return np.array(xs), fell


def test_push_at_prosthesis_toe_off_acts_and_a_strong_push_fells_the_walker(make_env):
    base, _ = _run(make_env(subject="S1", max_strides=4))
    env = make_env(subject="S1", max_strides=4, disturbance={"push_x_n": 60, "start_stride": 0})
    small, fell = _run(env)
    assert not fell and not np.allclose(base, small[:len(base)])
    assert env.unwrapped.reset(seed=0)[1]["disturbance"]["push_x_n"] == 60
    _, fell = _run(make_env(subject="S1", max_strides=8, disturbance={"push_x_n": -4000, "start_stride": 0}), 2000)
    assert fell


def test_random_pushes_are_seeded_and_act(make_env):
    """Training-time domain randomisation: pushes at random times, reproducible from the seed."""
    kw = {"subject": "S1", "max_strides": 4, "disturbance": {"random_push_n": 150, "random_push_rate_hz": 2.0,
                                                             "start_stride": 0}}
    base, _ = _run(make_env(subject="S1", max_strides=4))
    a, _ = _run(make_env(**kw))
    b, _ = _run(make_env(**kw))
    n = min(len(a), len(base))
    assert np.array_equal(a, b)  # same seed, same pushes
    assert not np.allclose(a[:n], base[:n])  # the pushes act
    with pytest.raises(ValueError, match="random_push"):
        parse_disturbance({"random_push_n": -1.0, "random_push_rate_hz": 1.0})


def test_obstacle_appears_ahead_of_the_prosthetic_toe(make_env):
    env = make_env(subject="S1", max_strides=4, disturbance={"obstacle_m": 0.01, "start_stride": 0})
    pol = make_policy("pd", env)
    obs, _ = env.reset(seed=0)
    sim = env.unwrapped.sim
    parked = sim.data.mocap_pos[sim.obstacle_mocap].copy()
    for _ in range(400):
        a, _ = pol.predict(obs)
        obs, _, term, trunc, _ = env.step(a)
        pos = sim.data.mocap_pos[sim.obstacle_mocap]
        if not np.allclose(pos, parked):
            toe = sim.contact_point_pos()[3, 0]
            top = pos[2] + sim.obstacle_half[1]
            assert pos[0] - sim.obstacle_half[0] > toe and abs(top - 0.01) < 1e-9
            return
    pytest.fail("no obstacle was placed within 400 steps")


def test_mdt_search_finds_the_threshold_at_the_resolution():
    calls = []

    def falls(v):
        calls.append(v)
        return v > 37.4

    r = max_tolerated(falls, "push_x", resolution=1.0, start=8.0, upper=2000.0)
    assert r.value == 37.0 and len(calls) < 12 and not r.capped
    capped = max_tolerated(lambda v: False, "push_x", 1.0, 8.0, 100.0)
    assert capped.value == 64.0 and capped.capped  # never fell up to the bound: MDT ≥ 64


def test_cli_mdt_and_disturbance_errors(capsys):
    assert main(["evaluate", "--policy", "pd", "--disturbance", '{"push_q": 1}']) == 2
    assert "allowed" in capsys.readouterr().err
    assert main(["evaluate", "--policy", "pd", "--mdt", "wind"]) == 2
    assert "push_x" in capsys.readouterr().err
