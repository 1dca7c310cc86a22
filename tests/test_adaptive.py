"""Azimi et al. 2019 adaptive family (adc, rsac, aic, rsc, rpc) and the vi baseline."""

import math
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from prosthenv.baselines import AdaptiveConfig, AdaptivePolicy, make_policy
from prosthenv.baselines.adaptive import GAINS_TUNED_DT, LAW_NAMES, LAWS, DomainGains
from prosthenv.baselines.regressor import SlotineLiRegressor, true_parameters
from prosthenv.evaluate import evaluate, run_episode
from prosthenv.model.pinocchio_model import prosthesis_model
from prosthenv.params import build_body, make_subject


def test_slotine_li_regressor_is_linear_in_the_model_parameters():
    """Y(q, q̇, v, v̇) p = M v̇ + C(q, q̇) v + g for the knee and ankle rows (Christoffel C)."""
    m = prosthesis_model(build_body(make_subject("S2")))
    d = m.createData()
    Y = SlotineLiRegressor(m)
    p = true_parameters(m)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd, v, vd = (rng.normal(size=5) for _ in range(4))
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        C = pin.computeCoriolisMatrix(m, d, q, qd)
        g = pin.computeGeneralizedGravity(m, d, q)
        expected = (M @ vd + C @ v + g)[3:5]
        assert np.allclose(Y(q, qd, v, vd) @ p, expected, atol=1e-9)


@pytest.mark.parametrize("law", LAW_NAMES)
def test_each_law_walks_on_flat_ground(law):
    doc = evaluate(law, "prosthenv/TransfemoralWalk-v0", {"subject": "S1"}, episodes=1, strides=6, seed=0)
    s = doc["summary"]
    assert s["fall_rate"] == 0.0 and s["strides_mean"] == 6
    assert s["rmse_knee"] < 0.08


def test_adaptation_moves_the_estimate_only_for_adaptive_laws(make_env):
    env = make_env(subject="S1", max_strides=3)
    for law, adapts in (("adc", True), ("aic", True), ("rsac", True), ("rsc", False), ("rpc", False)):
        pol = make_policy(law, env)
        assert isinstance(pol, AdaptivePolicy)
        assert np.allclose(pol.p_hat, 1.1 * pol.p_true)  # the deliberate 10 % initial error
        obs, _ = env.reset(seed=1)
        pol.reset()
        for _ in range(500):  # 2.5 s: RSAC adapts only once it leaves its boundary layer (step 30 on seed 1;
            # on seed 0 its error stays inside the layer for all 6 strides since stop 37's continuous toe-off phase)
            a, _ = pol.predict(obs)
            obs, _, term, trunc, _ = env.step(a)
            assert not (term or trunc)
        moved = not np.allclose(pol.p_hat, pol.p0)
        assert moved == adapts, law
        assert len(pol.param_log) == 50 and pol.param_log[-1][0] > pol.param_log[0][0]
        pol.reset()
        assert np.allclose(pol.p_hat, pol.p0)


def _knee_torque_chatter(env, policy, seed: int) -> float:
    """High-frequency knee torque [N·m]: RMS of the second difference / 4 (a ±a alternation gives a)."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    tau = []
    while True:
        a, _ = policy.predict(obs)
        obs, _, term, trunc, _ = env.step(a)
        tau.append(float(a[0]))
        if term or trunc:
            break
    return float(np.sqrt(np.mean(np.square(np.diff(tau[200:], 2))))) / 4.0


def test_kd_scales_with_the_control_period_so_the_knee_does_not_chatter_at_the_thesis_rate(make_env):
    """Gains tuned at 200 Hz are exact there (the committed runs are unchanged); at the thesis's 166 Hz K_d
    scales with the period. Unscaled, ``rsac``'s knee torque alternates step to step (about 60 N·m; 7 scaled)."""
    c = LAWS["aic"]
    assert c.gains_at(GAINS_TUNED_DT) == {True: c.stance, False: c.swing}
    assert c.gains_at(0.006)[True].kd == pytest.approx(c.stance.kd * 5 / 6)
    assert c.gains_at(0.006)[False].lam == pytest.approx(c.swing.lam * 5 / 6)  # swing Λ·Δt kept on a slower loop
    assert c.gains_at(0.006)[True].lam == c.stance.lam and c.gains_at(0.001)[False].lam == c.swing.lam
    for kept in ("rsc", "rpc"):  # saturated feedback / switching term: K_d is not their chatter
        assert LAWS[kept].gains_at(0.006) == {True: LAWS[kept].stance, False: LAWS[kept].swing}
    assert LAWS["rpc"].gains_at(0.001)[False].kd == pytest.approx(LAWS["rpc"].swing.kd * 5)  # faster loop: scaled
    assert LAWS["rsc"].gains_at(0.001)[True] == LAWS["rsc"].stance
    assert c.gains_at(0.001)[True].kd == pytest.approx(c.stance.kd * 5)
    # the reference's phase-rate low-pass: the default 0.2 at 200 Hz and slower, scaled down on a faster loop
    assert c.phase_rate_smoothing_at(GAINS_TUNED_DT) == 0.2 and c.phase_rate_smoothing_at(0.006) == 0.2
    assert c.phase_rate_smoothing_at(0.001) == pytest.approx(0.04)
    with pytest.raises(ValueError, match="period"):
        c.gains_at(0.0)
    env = make_env(subject="S1", control_hz=1000.0 / 6, max_strides=3)
    r = LAWS["rsac"]
    scaled = _knee_torque_chatter(env, AdaptivePolicy(env, r), seed=0)
    unscaled = _knee_torque_chatter(env, AdaptivePolicy(env, replace(r, kd_scaling="none")), seed=0)
    assert scaled < 20.0 < unscaled


def _tabled_and_shipped(env, tabled: AdaptiveConfig, shipped: AdaptiveConfig, seed: int) -> tuple[dict, dict]:
    """One episode each of a law's published configuration and of the shipped one, on the same seed."""
    return tuple(run_episode(env, AdaptivePolicy(env, c), seed=seed) for c in (tabled, shipped))


def test_rsac_keeps_its_swing_damping_per_step_on_the_thesis_rate(make_env):
    """On the 166 Hz loop (ideal sensors) ``rsac``'s swing Λ scales to 33.3 (Λ·Δt kept, :data:`LAM_SCALINGS`). With the
    tabled 40 it falls on training seed 106 at stride 20; scaled it walks (seeds 100–109 × 100 strides: 7/10 → 1/10)."""
    env = make_env(subject="S1", control_hz=1000.0 / 6, max_strides=24)
    c = LAWS["rsac"]
    fell, walked = _tabled_and_shipped(env, replace(c, swing_lam_scaling="none"), c, seed=106)
    assert fell["fell"] and fell["strides"] >= 15, fell["strides"]
    assert not walked["fell"] and walked["strides"] == 24


def test_rpc_walks_where_its_table_ii_swing_gain_falls(make_env):
    """``rpc``'s re-tuned swing Λ (20; Table II: 10, :data:`RPC_SWING_LAM`): with the published value the swing knee
    lands more flexed stride after stride and the walker falls undisturbed on seed 0 at stride 10 (stop 37's MDT
    table); the shipped gain walks it (stop 38: 0 / 20 training seeds × 40 strides against 2 / 20)."""
    env = make_env(subject="S1", max_strides=12)
    c = LAWS["rpc"]
    fell, walked = _tabled_and_shipped(env, replace(c, swing=replace(c.swing, lam=10.0)), c, seed=0)
    assert fell["fell"] and fell["strides"] >= 8, fell["strides"]
    assert not walked["fell"]


def test_rpc_walks_a_1khz_device_loop(make_env):
    """The shipped ``rpc`` on a 1 kHz device loop (human at 200 Hz; K_d scaled with 1/Δt there, ``kd_scaling="faster"``,
    and the reference's phase-rate low-pass scaled): it walks (training seeds 100–104 × 20 strides: 0 / 5 falls;
    results/STATUS.md "Stop 34" and "Stop 38")."""
    env = make_env(subject="S1", control_hz=1000.0, human_hz=200.0, max_strides=10)
    doc = run_episode(env, make_policy("rpc", env), seed=103)
    assert not doc["fell"] and doc["strides"] == 10


def test_bad_adaptive_configs_are_rejected():
    with pytest.raises(ValueError, match="unknown adaptive law"):
        AdaptiveConfig("mrac", DomainGains(1, 1), DomainGains(1, 1))
    with pytest.raises(ValueError, match="boundary layer"):
        AdaptiveConfig("rsc", DomainGains(1, 1, math.inf, 0.0), DomainGains(1, 1, math.inf, 0.5))
    with pytest.raises(ValueError, match="kd_scaling must be one of"):
        AdaptiveConfig("adc", DomainGains(1, 1), DomainGains(1, 1), kd_scaling="always")
    with pytest.raises(ValueError, match="swing_lam_scaling must be one of"):
        AdaptiveConfig("adc", DomainGains(1, 1), DomainGains(1, 1), swing_lam_scaling="faster")
    with pytest.raises(ValueError, match="lam > 0"):
        AdaptiveConfig("adc", DomainGains(-1, 1), DomainGains(1, 1))


def test_vi_runs_with_the_published_parameters(make_env):
    """vi keeps A19's published numbers (it falls on our walker, see results/STATUS.md); it must
    still be a well-formed policy: finite, clipped torques and a stance → swing-back → swing-forward cycle."""
    env = make_env(subject="S1", max_strides=2)
    pol = make_policy("vi", env)
    obs, _ = env.reset(seed=0)
    seen = set()
    for _ in range(200):
        a, _ = pol.predict(obs)
        assert np.all(np.isfinite(a)) and np.all(np.abs(a) <= env.action_space.high)
        seen.add(pol.phase)
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    assert seen == {0, 1, 2}


def test_vi_tuned_walks_where_the_published_vi_falls(make_env):
    """The re-tuned variable-impedance knee (``vi-tuned``, tuned on training seeds 100–107) walks S1's
    benchmark seed 0 for 8 strides; the published numbers fall within two."""
    env = make_env(subject="S1", max_strides=8)
    tuned = run_episode(env, make_policy("vi-tuned", env), 0)
    published = run_episode(env, make_policy("vi", env), 0)
    assert not tuned["fell"] and tuned["strides"] == 8
    assert published["fell"] and published["strides"] <= 2
