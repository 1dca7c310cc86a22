"""The impedance state machine walks through its four states on a gait-like sensor sequence."""

import math

import gymnasium as gym
import numpy as np

from prosthenv.baselines import make_policy
from prosthenv.baselines.impedance import EARLY_STANCE, EARLY_SWING, LATE_STANCE, LATE_SWING
from prosthenv.envs.observation import index


def _obs(knee_deg, ankle_deg, knee_vel_dps, load_bw, bw, stance):
    o = np.zeros(19, dtype=np.float32)
    o[index("knee_angle")] = math.radians(knee_deg)
    o[index("ankle_angle")] = math.radians(ankle_deg)
    o[index("knee_velocity")] = math.radians(knee_vel_dps)
    o[index("socket_fz")] = -load_bw * bw  # load-cell axial force is negative under load
    o[index("domain")] = float(stance)
    return o


def test_fsm_cycles_through_states_and_scales_thresholds_with_weight():
    env = gym.make("prosthenv/TransfemoralWalk-v0")
    pol = make_policy("impedance-fsm", env)
    bw = pol.bw
    assert abs(bw - env.unwrapped.subject.mass * 9.81) < 1.0
    pol.reset()
    seq = [  # (knee, ankle, knee velocity, load [BW], stance flag) -> expected state
        ((5, 0, 0, 0.5, True), EARLY_STANCE),   # loaded, ankle not yet dorsiflexed
        ((5, 8, 0, 0.5, True), LATE_STANCE),    # foot flat: load > 0.25 BW and ankle > 6°
        ((10, -10, 0, 0.10, True), EARLY_SWING),  # unloaded below 0.15 BW
        ((55, 10, 100, 0.0, False), EARLY_SWING),  # still flexing
        ((55, 10, -50, 0.0, False), LATE_SWING),  # extending above 50°
        ((40, 5, -200, 0.0, False), LATE_SWING),
        ((25, 5, -200, 0.0, False), EARLY_STANCE),  # knee below 30°: heel strike expected
    ]
    for (k, a, kv, load, st), expected in seq:
        tau, _ = pol.predict(_obs(k, a, kv, load, bw, st))
        assert pol.state == expected, (k, a, kv, load)
        assert tau.shape == (2,) and np.all(np.isfinite(tau))
    # The law itself: early stance knee τ = −K (θ − θ_eq) − B θ̇ with the published numbers.
    pol.reset()
    tau, _ = pol.predict(_obs(15, -2, 0, 0.5, bw, True))
    assert abs(tau[0] - (-99.372 * math.radians(15 - 5))) < 1e-3


def test_published_gains_fall_tuned_gains_walk():
    from prosthenv.evaluate import evaluate

    pub = evaluate("impedance-fsm", "prosthenv/TransfemoralWalk-v0", {}, episodes=1, strides=10, seed=0)
    tuned = evaluate("impedance-fsm-tuned", "prosthenv/TransfemoralWalk-v0", {}, episodes=1, strides=10, seed=0)
    assert pub["episodes"][0]["fell"] and pub["episodes"][0]["strides"] < 3
    assert not tuned["episodes"][0]["fell"] and tuned["episodes"][0]["strides"] == 10


def test_tuned_fsm_lands_before_entering_stance_on_the_thesis_166_hz_loop():
    # with the published 30° knee threshold the machine entered early stance in late swing, in the air,
    # and on the realistic loop this training seed fell at its first heel strike (stop 26); the tuned
    # machine waits for the knee to reach 10° (or for the load) and walks
    import dataclasses

    from prosthenv.baselines.impedance import TUNED, ImpedanceFSMPolicy
    from prosthenv.evaluate import run_episode

    env = gym.make("prosthenv/TransfemoralWalkRealistic-v0", subject="S1", max_strides=3)
    try:
        assert TUNED.knee_heel_strike_deg == 10.0
        tuned = run_episode(env, make_policy("impedance-fsm-tuned", env), 105)
        at_30 = run_episode(env, ImpedanceFSMPolicy(env, dataclasses.replace(TUNED, knee_heel_strike_deg=30.0)), 105)
    finally:
        env.close()
    assert not tuned["fell"] and tuned["strides"] >= 3
    assert at_30["fell"] and at_30["strides"] <= 1
