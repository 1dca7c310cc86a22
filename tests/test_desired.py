"""The desired-trajectory helper shared by the model-based tracking baselines (baselines/desired.py)."""

import gymnasium as gym
import numpy as np

import prosthenv  # noqa: F401
from prosthenv.baselines.desired import DesiredJoints
from prosthenv.envs.observation import OBS_MODES, index


def _obs(s: float, domain: float) -> np.ndarray:
    o = np.zeros(len(OBS_MODES["prosthesis"]))
    o[index("phase")], o[index("domain")] = s, domain
    return o


def test_phase_rate_ignores_the_toe_off_jump():
    """At toe-off the device's phase estimate jumps (≈ 0.05 in one control period) as its domain switches;
    that step is not a phase velocity, so ṡ — and q̈_d = q''(s) ṡ² — stays at the steady rate."""
    env = gym.make("prosthenv/TransfemoralWalk-v0")
    ref, dt = env.unwrapped.reference, env.unwrapped.dt
    env.close()
    nominal = 1.0 / ref.stride_time
    d = DesiredJoints(ref, dt)
    s = 0.50
    while s < 0.575:  # steady stance progression at the nominal rate
        d(_obs(s, 1.0))
        s += nominal * dt
    assert abs(d.s_dot - nominal) < 1e-6 * nominal
    _, _, acc = d(_obs(0.62, 0.0))  # the toe-off jump: Δs ≈ 0.045 < 0.05, domain stance → swing
    assert abs(d.s_dot - nominal) < 1e-6 * nominal
    np.testing.assert_allclose(acc, ref.leg_at(0.62)[7:9] * nominal**2)
    d(_obs(0.62 + 2.0 * nominal * dt, 0.0))  # a real rate change within a domain is still followed
    assert d.s_dot > nominal


def test_phase_rate_limit_is_per_second_and_legacy_keeps_the_old_estimate():
    """The fastest step counted as a rate is 10 /s at any control rate (0.05 per step at 200 Hz, 0.01 at
    1 kHz); ``legacy_switch_rate`` reproduces the estimate the Azimi family was tuned with."""
    env = gym.make("prosthenv/TransfemoralWalk-v0")
    ref = env.unwrapped.reference
    env.close()
    nominal = 1.0 / ref.stride_time
    dt = 1e-3
    new, legacy = DesiredJoints(ref, dt), DesiredJoints(ref, dt, legacy_switch_rate=True)
    for d in (new, legacy):
        d(_obs(0.50, 1.0))
        d(_obs(0.52, 1.0))  # Δs = 0.02 in 1 ms: 20 /s, not a rate; the legacy per-step limit 0.05 takes it
    assert abs(new.s_dot - nominal) < 1e-6 * nominal
    assert legacy.s_dot > 2.0 * nominal
    for d in (new, legacy):
        d.reset()
        d(_obs(0.575, 1.0))
        d(_obs(0.62, 0.0))  # the toe-off jump
    assert abs(new.s_dot - nominal) < 1e-6 * nominal
    assert legacy.s_dot > 5.0 * nominal
