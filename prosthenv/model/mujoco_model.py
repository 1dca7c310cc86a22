"""MuJoCo model of the planar human–prosthesis walker, generated with ``mujoco.MjSpec``.

Built only from a :class:`prosthenv.params.BodyModel`; see :mod:`prosthenv.params` for where every
number comes from. Collision design: only the heel/toe spheres are meant to touch the ground; the
segment capsules also collide with the ground (so a fall is detected as a non-foot contact), but
never with each other.
"""

from __future__ import annotations

import mujoco
import numpy as np

from prosthenv.params import CONTACT_RADIUS, GRAVITY, BodyModel, HUMAN_JOINTS, PROSTHESIS_JOINTS

GROUND_GROUP = (1, 2)  # contype, conaffinity of the ground
BODY_GROUP = (2, 1)  # segments: collide with the ground only
ACTUATED_JOINTS = HUMAN_JOINTS + PROSTHESIS_JOINTS
"""Actuator order: the human's four joints, then prosthesis knee and ankle (``data.ctrl`` layout)."""

_SEGMENT_RADIUS = {"torso": 0.10, "l_thigh": 0.06, "r_thigh": 0.06, "l_shank": 0.045,
                   "p_thigh": 0.045, "p_shank": 0.03, "r_shank": 0.045, "l_foot": 0.03, "p_foot": 0.03}
_RGBA_HUMAN = (0.80, 0.62, 0.50, 1.0)
_RGBA_DEVICE = (0.25, 0.35, 0.55, 1.0)


def _geom(body: mujoco.MjsBody, name: str, kind: mujoco.mjtGeom, size, rgba, pos=None,
          fromto=None, collide: bool = True) -> mujoco.MjsGeom:
    g = body.add_geom(name=name, type=kind, size=list(size) + [0.0] * (3 - len(size)), rgba=list(rgba))
    if pos is not None:
        g.pos = [pos[0], 0.0, pos[1]]
    if fromto is not None:
        g.fromto = list(fromto)
    g.contype, g.conaffinity = BODY_GROUP if collide else (0, 0)
    g.mass = 0.0  # inertia is explicit
    return g


TILE_BIT = 4  # contype bit of contact point 0 (points 1–3: the next bits)
TILE_HALF_LENGTH = 0.1  # m
TILE_HALF_THICKNESS = 0.05  # m
HFIELD_Z_RANGE = 80.0  # m, default elevation range of the terrain height field (heights within ±40 m)
HFIELD_HALF_WIDTH = 0.5  # m, across the walkway (the walker is planar)


def build_spec(body_model: BodyModel, timestep: float = 0.001, friction: float = 0.9,
               solref: tuple[float, float] = (0.03, 1.0),
               terrain_grid: tuple[float, float, int] | tuple[float, float, int, float] | None = None,
               obstacle: tuple[float, float] | None = None) -> mujoco.MjSpec:
    """Return the ``MjSpec`` of the walker on flat ground.

    :param timestep: physics step [s] (1 kHz default).
    :param friction: ground–foot sliding friction coefficient.
    :param solref: MuJoCo contact (time constant [s], damping ratio) of the ground. 0.03 s,
        critically damped: a compliant foot–ground contact (shoe/heel pad, prosthetic keel).
        With MuJoCo's stiffer default-like 0.01 s the heel-strike transient reached 3–6 body
        weights and its collision losses stalled the small subject S1 (measured: 3/10 falls in
        100 strides vs 0/10 at 0.03 s).
    :param terrain_grid: ``(x0, length, ncol[, z_range])`` — the ground becomes a height field named
        ``terrain`` of ``ncol`` samples over ``[x0, x0 + length]`` (heights written at run time by
        :meth:`prosthenv.sim.WalkerSim.set_terrain`, so one compiled model serves every reset);
        ``None``: the flat ground plane.
    :param obstacle: ``(length, height)`` [m] — add a box obstacle on a mocap body ``obstacle``, parked
        below the floor, that the disturbance protocol moves onto the walkway
        (:mod:`prosthenv.disturbance`); it counts as ground for the feet, a segment touching it is a fall.
    """
    spec = mujoco.MjSpec()
    spec.modelname = f"prosthenv_{body_model.subject.name}"
    spec.option.timestep = timestep
    spec.option.gravity = [0.0, 0.0, -GRAVITY]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.compiler.autolimits = True
    spec.compiler.degree = False  # every angle in this package is in radians
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480

    # A 0.5 m checker (visual only) so that walking speed is visible in videos.
    spec.add_texture(name="floor_checker", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=[0.50, 0.55, 0.50], rgb2=[0.38, 0.42, 0.38],
                     width=64, height=64)
    mat = spec.add_material(name="floor", texrepeat=[1.0, 1.0], texuniform=True)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor_checker"
    if terrain_grid is None:
        ground = spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.5],
                                         material="floor")
    else:
        x0, length, ncol = terrain_grid[:3]
        z_range = terrain_grid[3] if len(terrain_grid) > 3 else HFIELD_Z_RANGE  # heights within ±z_range/2
        spec.add_hfield(name="terrain", size=[length / 2, HFIELD_HALF_WIDTH, z_range, 0.1], nrow=3,
                        ncol=int(ncol), userdata=[0.5] * (3 * int(ncol)))
        ground = spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname="terrain",
                                         pos=[x0 + length / 2, 0.0, -z_range / 2], material="floor")
    ground.contype, ground.conaffinity = GROUND_GROUP
    ground.friction = [friction, 0.005, 0.0001]
    ground.solref = list(solref)
    spec.worldbody.add_light(name="sun", pos=[0, -3, 4], dir=[0, 0.6, -0.8])

    mj_bodies: dict[str, mujoco.MjsBody] = {"world": spec.worldbody}
    for b in body_model.bodies:
        parent = mj_bodies[b.parent]
        mb = parent.add_body(name=b.name, pos=[b.pos[0], 0.0, b.pos[1]])
        mb.explicitinertial = True
        mb.mass = b.mass
        mb.ipos = [b.com[0], 0.0, b.com[1]]
        # Planar model: only I_yy matters; the other two axes get the same value (never excited).
        mb.inertia = [b.inertia_yy, b.inertia_yy, b.inertia_yy]
        for j in b.joints:
            if j.kind == "hinge":
                mj = mb.add_joint(name=j.name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, j.axis_sign, 0])
            else:
                axis = [1, 0, 0] if j.kind == "slide_x" else [0, 0, 1]
                mj = mb.add_joint(name=j.name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
            if j.range is not None:
                mj.range = list(j.range)
                mj.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            mj.armature = j.armature
            mj.damping = [j.damping, 0.0, 0.0]
            mj.frictionloss = j.frictionloss
        mj_bodies[b.name] = mb
        rgba = _RGBA_DEVICE if b.name.startswith("p_") else _RGBA_HUMAN
        r = _SEGMENT_RADIUS[b.name]
        if b.name == "torso":
            _geom(mb, "torso_geom", mujoco.mjtGeom.mjGEOM_CAPSULE, [r], rgba,
                  fromto=[0, 0, 0.12, 0, 0, b.length])
            _geom(mb, "head_geom", mujoco.mjtGeom.mjGEOM_SPHERE, [0.1], rgba, pos=(0.0, b.length + 0.14))
        elif b.name.endswith("foot"):
            g = body_model.geometry
            h = g["ankle_height"]
            _geom(mb, f"{b.name}_geom", mujoco.mjtGeom.mjGEOM_CAPSULE, [0.6 * r], rgba,
                  fromto=[g["heel_x"], 0, -h + CONTACT_RADIUS, g["toe_x"], 0, -h + CONTACT_RADIUS],
                  collide=False)
            _geom(mb, f"{b.name}_ankle_geom", mujoco.mjtGeom.mjGEOM_CAPSULE, [0.5 * r], rgba,
                  fromto=[0, 0, 0, g["heel_x"] * 0.5, 0, -h + CONTACT_RADIUS], collide=False)
        else:
            # Keep the capsule clear of the joint ends so knee contact means a real fall.
            _geom(mb, f"{b.name}_geom", mujoco.mjtGeom.mjGEOM_CAPSULE, [r], rgba,
                  fromto=[0, 0, -0.02, 0, 0, -b.length + 0.02])
    for k, (name, (body, (x, z))) in enumerate(body_model.contact_points.items()):
        g = mj_bodies[body].add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                     size=[CONTACT_RADIUS, 0, 0], pos=[x, 0.0, z], rgba=[0.2, 0.2, 0.2, 1])
        g.contype, g.conaffinity = BODY_GROUP if terrain_grid is None else (TILE_BIT << k, 0)
        g.mass = 0.0
        g.condim = 3
        if terrain_grid is not None:
            # Foot point k touches the terrain through its own tile: a mocap box whose top face is the
            # terrain's tangent plane under the point (moved by WalkerSim before every physics step).
            # One contact per point, exactly like the plane; a height field's per-triangle duplicate
            # contacts made the ground N× stiffer (measured: 10–15 % slower gait on a flat field).
            tile = spec.worldbody.add_body(name=f"tile_{name}", mocap=True, pos=[0, 0, -1.0])
            t = tile.add_geom(name=f"tile_{name}", type=mujoco.mjtGeom.mjGEOM_BOX,
                              size=[TILE_HALF_LENGTH, HFIELD_HALF_WIDTH, TILE_HALF_THICKNESS], rgba=[0, 0, 0, 0])
            t.contype, t.conaffinity = 0, TILE_BIT << k
            t.friction = [friction, 0.005, 0.0001]
            t.solref = list(solref)
    if obstacle is not None:
        ob = spec.worldbody.add_body(name="obstacle", mocap=True, pos=[0, 0, -1.0])
        g = ob.add_geom(name="obstacle", type=mujoco.mjtGeom.mjGEOM_BOX,
                        size=[obstacle[0] / 2, HFIELD_HALF_WIDTH, obstacle[1] / 2], rgba=[0.75, 0.45, 0.15, 1])
        # Collides with the segments (BODY_GROUP) and with every foot point (flat: BODY_GROUP; terrain:
        # the tile bits), never with the ground or the tiles.
        g.contype, g.conaffinity = 1, 2 | sum(TILE_BIT << k for k in range(4))
        g.friction = [friction, 0.005, 0.0001]
        g.solref = list(solref)
    sb, (sx, sz) = body_model.socket
    mj_bodies[sb].add_site(name="socket", pos=[sx, 0.0, sz], size=[0.02, 0, 0])
    for name in ("l_foot", "p_foot"):
        mj_bodies[name].add_site(name=f"{name}_ankle", pos=[0, 0, 0], size=[0.01, 0, 0])

    for j in ACTUATED_JOINTS:
        a = spec.add_actuator(name=j, target=j, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.gainprm[0] = 1.0
    S = mujoco.mjtSensor
    for name, kind in (("socket_force", S.mjSENS_FORCE), ("socket_torque", S.mjSENS_TORQUE),
                       ("socket_acc", S.mjSENS_ACCELEROMETER), ("socket_gyro", S.mjSENS_GYRO)):
        spec.add_sensor(name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="socket")
    cam = mj_bodies["torso"].add_camera(name="side", pos=[0.3, -3.2, 0.1], xyaxes=[1, 0, 0, 0, 0, 1])
    cam.mode = mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM
    return spec


def build_model(body_model: BodyModel, **kwargs) -> mujoco.MjModel:
    """Compile :func:`build_spec`."""
    return build_spec(body_model, **kwargs).compile()


def joint_qpos_index(model: mujoco.MjModel, name: str) -> int:
    return int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)])


def check_layout(model: mujoco.MjModel) -> None:
    """Assert that qpos follows :data:`prosthenv.params.JOINT_NAMES` (planar: nq == nv)."""
    from prosthenv.params import JOINT_NAMES
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(model.njnt)]
    assert tuple(names) == JOINT_NAMES and model.nq == model.nv == len(JOINT_NAMES), names
    assert np.all(model.jnt_qposadr == np.arange(model.njnt))
