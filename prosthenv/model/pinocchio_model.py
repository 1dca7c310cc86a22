"""Pinocchio models of the same body, for model-based controllers.

* :func:`full_model` — the whole human–prosthesis system, coordinates identical to MuJoCo's
  (:data:`prosthenv.params.JOINT_NAMES`), thesis eq. (3.22).
* :func:`prosthesis_model` — the prosthesis *subsystem* with its own planar floating base at the
  socket (x, z, pitch of the socket frame) followed by the prosthesis knee and ankle, thesis
  eq. (4.10): ``D_s q̈_s + H_s = B_s u_s + J_csᵀ λ_s + J_fsᵀ F_f``.

Both are built from a :class:`prosthenv.params.BodyModel`, the same object the MuJoCo model is
built from; a controller may be handed one built for a *different* subject (model mismatch studies).
Frames: every contact point (``l_heel``, ``l_toe``, ``p_heel``, ``p_toe``) and the ``socket``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from prosthenv.params import GRAVITY, Body, BodyModel, Joint

def _joint_model(j: Joint) -> pin.JointModel:
    if j.kind == "slide_x":
        return pin.JointModelPX()
    if j.kind == "slide_z":
        return pin.JointModelPZ()
    return pin.JointModelRY() if j.axis_sign > 0 else pin.JointModelRevoluteUnaligned(np.array([0.0, -1.0, 0.0]))


def _inertia(b: Body) -> pin.Inertia:
    return pin.Inertia(b.mass, np.array([b.com[0], 0.0, b.com[1]]), np.diag([b.inertia_yy] * 3))


def _se3(x: float, z: float) -> pin.SE3:
    return pin.SE3(np.eye(3), np.array([x, 0.0, z]))


def _build(bodies: list[Body], base_joints: tuple[Joint, ...], body_model: BodyModel,
           base_body: str, name: str) -> pin.Model:
    model = pin.Model()
    model.name = name
    model.gravity = pin.Motion(np.array([0.0, 0.0, -GRAVITY, 0.0, 0.0, 0.0]))
    joint_of: dict[str, int] = {}
    offset_of: dict[str, np.ndarray] = {}  # position of a body's frame in its supporting joint frame
    armature: list[float] = []
    for b in bodies:
        joints = base_joints if b.name == base_body else b.joints
        if b.name == base_body:
            parent_id, pos = 0, np.zeros(2)
        else:
            parent_id, pos = joint_of[b.parent], offset_of[b.parent] + np.asarray(b.pos)
        if joints:
            jid = parent_id
            for k, j in enumerate(joints):
                placement = _se3(*pos) if k == 0 else pin.SE3.Identity()
                jid = model.addJoint(jid, _joint_model(j), placement, j.name)
                armature.append(j.armature)
            model.appendBodyToJoint(jid, _inertia(b), pin.SE3.Identity())
            model.addFrame(pin.Frame(b.name, jid, pin.SE3.Identity(), pin.FrameType.BODY))
            joint_of[b.name], offset_of[b.name] = jid, np.zeros(2)
        else:  # rigidly attached body (the prosthesis knee unit at the socket)
            model.appendBodyToJoint(parent_id, _inertia(b), _se3(*pos))
            model.addFrame(pin.Frame(b.name, parent_id, _se3(*pos), pin.FrameType.BODY))
            joint_of[b.name], offset_of[b.name] = parent_id, pos
    names = {b.name for b in bodies}
    for cname, (body, (x, z)) in body_model.contact_points.items():
        if body in names:
            off = offset_of[body]
            model.addFrame(pin.Frame(cname, joint_of[body], _se3(off[0] + x, off[1] + z), pin.FrameType.OP_FRAME))
    sb, (sx, sz) = body_model.socket
    if sb in names:
        off = offset_of[sb]
        model.addFrame(pin.Frame("socket", joint_of[sb], _se3(off[0] + sx, off[1] + sz), pin.FrameType.OP_FRAME))
    model.armature = np.asarray(armature, dtype=float)
    return model


def full_model(body_model: BodyModel) -> pin.Model:
    """Whole-body model; ``q``/``v`` ordered exactly as MuJoCo's qpos/qvel."""
    torso = body_model.body("torso")
    return _build(list(body_model.bodies), torso.joints, body_model, "torso", "human_prosthesis")


SUBSYSTEM_BASE = (Joint("socket_x", "slide_x"), Joint("socket_z", "slide_z"), Joint("socket_pitch", "hinge", +1.0))
"""Planar floating base of the prosthesis subsystem: socket position (x, z) and pitch (about +y)."""


def prosthesis_model(body_model: BodyModel) -> pin.Model:
    """Prosthesis subsystem ``q_s = (x_socket, z_socket, pitch_socket, p_knee, p_ankle)``, thesis eq. (4.10).

    The socket pitch is the world rotation about +y of the prosthesis (and residual thigh) frame:
    ``pitch_socket = root_pitch - r_hip`` in full-model coordinates.
    """
    bodies = [body_model.body(n) for n in ("p_thigh", "p_shank", "p_foot")]
    bodies[0] = Body(bodies[0].name, "world", (0.0, 0.0), bodies[0].mass, bodies[0].com,
                     bodies[0].inertia_yy, (), bodies[0].length)
    return _build(bodies, SUBSYSTEM_BASE, body_model, "p_thigh", "prosthesis_subsystem")


def transtibial_prosthesis_model(body_model: BodyModel) -> pin.Model:
    """Transtibial prosthesis ``q = (x_AP, z_AP, θ, φ)``: planar floating base at the socket (the
    amputation place, AP) carrying the prosthesis shank, then the ankle φ — Heidarzadeh et al. 2019
    eq. 1 (their ``q = [x, y, θ, φ]``), built from :func:`prosthenv.params.build_transtibial_body`."""
    bodies = [body_model.body(n) for n in ("p_shank", "p_foot")]
    return _build(bodies, SUBSYSTEM_BASE, body_model, "p_shank", "transtibial_prosthesis")


def subsystem_state(model_full: pin.Model, data_full: pin.Data, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Map full-model (q, v) to the prosthesis subsystem's (q_s, v_s) (socket pose + prosthesis joints)."""
    fid = model_full.getFrameId("socket")
    pin.forwardKinematics(model_full, data_full, q, v)
    pin.updateFramePlacement(model_full, data_full, fid)
    p = data_full.oMf[fid].translation
    vel = pin.getFrameVelocity(model_full, data_full, fid, pin.LOCAL_WORLD_ALIGNED)
    pitch = q[2] - q[6]
    qs = np.array([p[0], p[2], pitch, q[7], q[8]])
    vs = np.array([vel.linear[0], vel.linear[2], v[2] - v[6], v[7], v[8]])
    return qs, vs


def dynamics_terms(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mass matrix (symmetric) and bias forces ``h = C q̇ + g`` at (q, v); also leaves the joint
    Jacobians, frame placements and the zero-acceleration kinematics (for ``J̇q̇``) in ``data``."""
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    return M, pin.nonLinearEffects(model, data, q, v)
