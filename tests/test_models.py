"""The MuJoCo model (simulation) and the Pinocchio models (controllers) describe the same body."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from prosthenv.model.mujoco_model import build_model
from prosthenv.model.pinocchio_model import full_model, prosthesis_model, subsystem_state
from prosthenv.params import SUBJECTS, Prosthesis, Subject, build_body, make_subject
from prosthenv.sim import CONTACT_NAMES


@pytest.mark.parametrize("name", ["S1", "S2"])
def test_mujoco_and_pinocchio_agree(name):
    bm = build_body(SUBJECTS[name])
    m = build_model(bm)
    d = mujoco.MjData(m)
    pm = full_model(bm)
    pd = pm.createData()
    rng = np.random.default_rng(0)
    M = np.zeros((m.nv, m.nv))
    for _ in range(10):
        q = rng.uniform(-1.0, 1.0, m.nq)
        v = rng.uniform(-3.0, 3.0, m.nv)
        d.qpos[:], d.qvel[:] = q, v
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, M)
        Mp = pin.crba(pm, pd, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        assert np.abs(M - Mp).max() <= 1e-8 * np.abs(M).max()
        h = pin.rnea(pm, pd, q, v, np.zeros(m.nv))
        assert np.abs(d.qfrc_bias - h).max() <= 1e-8 * np.abs(h).max()
        pin.computeJointJacobians(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        for c in CONTACT_NAMES:
            gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, c)
            jp = np.zeros((3, m.nv))
            mujoco.mj_jac(m, d, jp, None, d.geom_xpos[gid], m.geom_bodyid[gid])
            Jp = pin.getFrameJacobian(pm, pd, pm.getFrameId(c), pin.LOCAL_WORLD_ALIGNED)[:3]
            assert np.abs(jp - Jp).max() <= 1e-8 * max(np.abs(jp).max(), 1.0)


def test_prosthesis_subsystem_matches_full_model():
    """The subsystem with its floating base at the socket (thesis eq. 4.10) has the prosthesis's
    mass matrix: its socket-pose block is the device's total mass, and kinetic energies agree."""
    bm = build_body(SUBJECTS["S1"])
    pm, sm = full_model(bm), prosthesis_model(bm)
    pdat, sdat = pm.createData(), sm.createData()
    assert sm.nq == 5
    Ms = pin.crba(sm, sdat, np.array([0.1, 0.5, 0.2, 0.4, -0.1]))
    assert Ms[0, 0] == pytest.approx(Prosthesis().mass)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, v = rng.uniform(-1, 1, 9), rng.uniform(-2, 2, 9)
        qs, vs = subsystem_state(pm, pdat, q, v)
        # Kinetic energy of the prosthesis bodies computed in both models.
        pin.forwardKinematics(pm, pdat, q, v)
        ke_full = 0.0
        for name in ("p_thigh", "p_shank", "p_foot"):
            b = bm.body(name)
            fid = pm.getFrameId(name)
            pin.updateFramePlacement(pm, pdat, fid)
            vel = pin.getFrameVelocity(pm, pdat, fid, pin.WORLD)
            I = pin.Inertia(b.mass, np.array([b.com[0], 0, b.com[1]]), np.diag([b.inertia_yy] * 3))
            Iw = pdat.oMf[fid].act(I)
            ke_full += 0.5 * vel.dot(Iw * vel)
        ke_full += 0.5 * (bm.prosthesis.armature @ (v[7:9] ** 2))
        Msub = pin.crba(sm, sdat, qs)
        Msub = np.triu(Msub) + np.triu(Msub, 1).T
        assert 0.5 * vs @ Msub @ vs == pytest.approx(ke_full, rel=1e-9)


def test_subject_validation_and_sex_matters():
    with pytest.raises(ValueError, match="height"):
        Subject(height=3.0)
    with pytest.raises(ValueError, match="unknown subject"):
        make_subject("S9")
    with pytest.raises(ValueError, match="unknown subject keys"):
        make_subject({"height": 1.7, "weight": 60})
    f = build_body(Subject(height=1.75, mass=70, sex="female"))
    m = build_body(Subject(height=1.75, mass=70, sex="male"))
    assert f.geometry["thigh"] != m.geometry["thigh"]
    assert Prosthesis().torque_limit.tolist() == [120.0, 175.0]
