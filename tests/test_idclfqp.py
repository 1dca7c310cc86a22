"""ID-CLF-QP family: one configured implementation, consistent sensor conventions, thesis ordering."""

import gymnasium as gym
import mujoco
import numpy as np
import pinocchio as pin
import pytest

from prosthenv.baselines import IDCLFQPConfig, IDCLFQPPolicy, make_policy
from prosthenv.baselines.idclfqp import VARIANTS, res_clf
from prosthenv.evaluate import evaluate
from prosthenv.model.pinocchio_model import full_model, prosthesis_model, subsystem_state


def test_variants_are_one_configured_policy_and_bad_config_is_rejected():
    env = gym.make("prosthenv/TransfemoralWalk-v0")
    for v in VARIANTS:
        pol = make_policy(f"idclfqp-{v}", env)
        assert isinstance(pol, IDCLFQPPolicy) and pol.config.variant == v
    with pytest.raises(ValueError, match="variant"):
        IDCLFQPConfig(variant="magic")
    with pytest.raises(ValueError, match="eps"):
        IDCLFQPConfig(eps=2.0)
    with pytest.raises(ValueError, match="estimate_gain"):
        IDCLFQPConfig(variant="forceest", estimate_gain=1.5)


def test_res_clf_is_a_lyapunov_function_of_the_output_dynamics():
    P_eps, gamma = res_clf(0.05, (1.0, 1.0))
    assert np.all(np.linalg.eigvalsh(P_eps) > 0) and gamma > 0


def test_subsystem_dynamics_close_with_the_observed_load_cell():
    """D a + H = B τ + J_gᵀ f_ground + F_socket, with F_socket built exactly as the controller builds it
    from the observation's load-cell wrench (sign and frame conventions of the sensors)."""
    env = gym.make("prosthenv/TransfemoralWalk-v0")
    u = env.unwrapped
    pd = make_policy("pd", env)
    pol = make_policy("idclfqp-sensor", env)
    ms, mf = prosthesis_model(u.body_model), full_model(u.body_model)
    ds, df = ms.createData(), mf.createData()
    obs, _ = env.reset(seed=0)
    m, d = u.sim.model, u.sim.data
    worst = 0.0
    for k in range(240):
        obs, *_ = env.step(pd.predict(obs)[0])
        if k % 20:
            continue
        mujoco.mj_forward(m, d)
        q, v, a = d.qpos.copy(), d.qvel.copy(), d.qacc.copy()
        qs, vs = subsystem_state(mf, df, q, v)
        pin.forwardKinematics(mf, df, q, v, a)
        acc = pin.getFrameClassicalAcceleration(mf, df, mf.getFrameId("socket"), pin.LOCAL_WORLD_ALIGNED)
        a_s = np.array([acc.linear[0], acc.linear[2], a[2] - a[6], a[7], a[8]])
        D = pin.crba(ms, ds, qs)
        D = np.triu(D) + np.triu(D, 1).T
        H = pin.nonLinearEffects(ms, ds, qs, vs)
        c = u.sim.contacts()
        fcon = sum(u.sim.point_jacobian(j)[0].T @ c.force[j] for j in range(4))
        tau = d.qfrc_actuator[7:9] + d.qfrc_passive[7:9] + d.qfrc_constraint[7:9] - fcon[7:9]
        pin.computeJointJacobians(ms, ds, qs)
        pin.updateFramePlacements(ms, ds)
        fg = sum(pin.getFrameJacobian(ms, ds, ms.getFrameId(n), pin.LOCAL_WORLD_ALIGNED)[[0, 2]].T @ c.force[j]
                 for j, n in ((2, "p_heel"), (3, "p_toe")))
        sensed = np.concatenate([u.sim.socket_imu(), u.sim.socket_wrench()])
        ob = np.zeros(19)
        ob[4:11] = sensed
        f_socket = pol._socket_force(ob, qs[2])
        res = D @ a_s + H - np.r_[0, 0, 0, tau] - fg - f_socket
        scale = 1.0 + np.abs(f_socket).max() + np.abs(fg).max()
        # Row 2 (socket pitch) is left out: MuJoCo applies each contact force at the contact point,
        # fg here at the sphere centre (a radius × friction-force moment, a few N·m).
        worst = max(worst, float(np.abs(res[[0, 1, 3, 4]]).max() / scale))
    assert worst < 1e-6


def test_force_sensing_tracks_the_stance_knee_better_than_no_sensor():
    kw = {"subject": "S1"}
    sensor = evaluate("idclfqp-sensor", "prosthenv/TransfemoralWalk-v0", kw, episodes=1, strides=5, seed=0)
    nosensor = evaluate("idclfqp-nosensor", "prosthenv/TransfemoralWalk-v0", kw, episodes=1, strides=5, seed=0)
    assert not sensor["episodes"][0]["fell"] and not nosensor["episodes"][0]["fell"]
    assert sensor["summary"]["rmse_knee_stance"] < 0.5 * nosensor["summary"]["rmse_knee_stance"]


def test_force_estimating_variant_walks_and_tracks_close_to_the_sensor():
    """The thesis's finding (ch. 7): the residual-dynamics estimate with N = 1 comes close to measuring the
    force — here within 1.5× of the sensor variant's stance-knee RMSE, and far better than no sensing."""
    kw = {"subject": "S1"}
    est = evaluate("idclfqp-forceest", "prosthenv/TransfemoralWalk-v0", kw, episodes=1, strides=10, seed=1)
    sensor = evaluate("idclfqp-sensor", "prosthenv/TransfemoralWalk-v0", kw, episodes=1, strides=10, seed=1)
    assert not est["episodes"][0]["fell"] and est["episodes"][0]["strides"] == 10
    assert est["summary"]["rmse_knee_stance"] < 1.5 * sensor["summary"]["rmse_knee_stance"]


def test_force_estimator_keeps_the_thesis_holonomic_form_as_an_option():
    literal = IDCLFQPConfig(variant="forceest", estimate_ground=False)
    assert (literal.eps, literal.estimate_gain) == (0.03, 0.4)  # its own stable defaults
    shipped = IDCLFQPConfig(variant="forceest")
    assert shipped.estimate_ground and (shipped.eps, shipped.estimate_gain) == (0.01, 1.0)


def test_oracle_requires_the_privileged_observation_and_walks():
    with pytest.raises(ValueError, match="obs_mode"):
        make_policy("idclfqp-oracle", gym.make("prosthenv/TransfemoralWalk-v0"))
    doc = evaluate("idclfqp-oracle", "prosthenv/TransfemoralWalk-v0", {"obs_mode": "full"}, episodes=1,
                   strides=3, seed=0)
    assert not doc["episodes"][0]["fell"] and doc["episodes"][0]["strides"] == 3


def test_oracle_constraint_matrix_never_leaves_its_structural_sparsity_pattern():
    """The oracle hands osqp only the entries its kinematic tree allows; an entry outside that pattern would
    be silently dropped from the QP, so it must be exactly zero on every step (both legs in contact)."""
    env = gym.make("prosthenv/TransfemoralWalk-v0", obs_mode="full", max_strides=2)
    pol = make_policy("idclfqp-oracle", env)
    obs, _ = env.reset(seed=2)
    pol.reset()
    assert pol._A_mask.sum() < 0.3 * pol._A_mask.size
    for _ in range(300):
        a = pol.predict(obs)[0]
        assert not np.any(pol._A[~pol._A_mask])
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    env.close()


def test_default_eps_scales_up_on_a_slower_loop_and_the_sensor_variant_walks_at_166_hz_and_1_khz():
    """ε defaults were tuned at 200 Hz; at the thesis's 166 Hz hardware loop they grow with the period (the
    unscaled ε = 0.01 fell in the first stride on seed 1); on a 1 kHz loop they stay as tuned (scaled down
    to 0.002, the walk fell in the first stride on seed 0); an ε given explicitly is used as given."""
    from prosthenv.baselines.idclfqp import DEFAULT_EPS, EPS_TUNED_DT

    c = IDCLFQPConfig(variant="sensor")
    assert c.eps_at(EPS_TUNED_DT) == DEFAULT_EPS["sensor"]  # bitwise: the committed 200 Hz runs are unchanged
    assert c.eps_at(0.006) == pytest.approx(1.2 * DEFAULT_EPS["sensor"])
    assert c.eps_at(0.001) == DEFAULT_EPS["sensor"]
    assert IDCLFQPConfig(variant="sensor", eps=0.01).eps_at(0.006) == 0.01
    with pytest.raises(ValueError, match="period"):
        c.eps_at(0.0)
    for rates, seed in (({"control_hz": 1000.0 / 6}, 1), ({"control_hz": 1000.0, "human_hz": 200.0}, 0)):
        r = evaluate("idclfqp-sensor", "prosthenv/TransfemoralWalk-v0", {"subject": "S1", **rates},
                     episodes=1, strides=3, seed=seed)
        assert r["summary"]["fall_rate"] == 0.0 and r["summary"]["rmse_knee"] < 0.05, rates


@pytest.mark.xfail(strict=True, reason="known gap (results/STATUS.md, stop 24): the ID-CLF-QP walker vaults over "
                                       "the stiffly tracked prosthesis and has a flight phase every stride")
def test_the_sensor_variants_walk_always_has_a_foot_on_the_ground():
    """A walk has no flight phase. Strict xfail: when the virtual human or the controller is fixed this
    passes, and the mark has to go."""
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject="S1", max_strides=6)
    pol = make_policy("idclfqp-sensor", env)
    obs, _ = env.reset(seed=0)
    pol.reset()
    u, airborne = env.unwrapped, 0
    while True:
        obs, _, term, trunc, info = env.step(pol.predict(obs)[0])
        if info["strides"] >= 2:  # after the start transient
            airborne += u._contacts.force[:, 1].sum() < 0.02 * info["weight"]
        if term or trunc:
            break
    env.close()
    assert not term and airborne == 0
