"""Physics layer: the compiled MuJoCo walker plus named, cheap accessors (dm_control-style physics).

The task (rewards, termination, observations) lives in :mod:`prosthenv.envs`; the virtual human in
:mod:`prosthenv.human`. This module only knows the body.

Control-step protocol: :meth:`WalkerSim.begin_step` runs ``mj_step1`` so that every
position/velocity-dependent quantity (mass matrix, bias forces, contacts, Jacobians) is current for
the controllers; :meth:`WalkerSim.finish_step` applies the torques and integrates ``n_substeps``
physics steps (the first one completes ``mj_step2``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from prosthenv.model.mujoco_model import ACTUATED_JOINTS, build_model, check_layout
from prosthenv.params import CONTACT_RADIUS, GRAVITY, BodyModel

CONTACT_NAMES = ("l_heel", "l_toe", "p_heel", "p_toe")
"""Order of the contact points in every per-contact array."""


@dataclass
class ContactState:
    """Contacts at the current state: which points touch, and the foot wrenches on the ground."""

    active: np.ndarray  # (4,) bool, CONTACT_NAMES order
    force: np.ndarray  # (4, 2) world (x, z) contact force on each point [N]
    other: bool  # a non-foot geom touches the ground (a fall)


class WalkerSim:
    """Owns ``MjModel``/``MjData`` of one walker and exposes what controllers and the env need."""

    def __init__(self, body_model: BodyModel, timestep: float = 0.001, **model_kwargs) -> None:
        self.body_model = body_model
        self.model = build_model(body_model, timestep=timestep, **model_kwargs)
        check_layout(self.model)
        self.data = mujoco.MjData(self.model)
        m = self.model
        gid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)  # noqa: E731
        self.contact_geoms = np.array([gid(n) for n in CONTACT_NAMES])
        self.contact_body = m.geom_bodyid[self.contact_geoms]
        self.ground_geom = gid("ground")
        self._geom_to_contact = -np.ones(m.ngeom, dtype=int)
        self._geom_to_contact[self.contact_geoms] = np.arange(4)
        # The walker's mass: mocap bodies (the foot tiles under the terrain contacts, an obstacle) are
        # kinematic scenery, not part of the body.
        self.total_mass = float(np.sum(m.body_mass[m.body_mocapid < 0]))
        self.weight = self.total_mass * GRAVITY
        self.socket_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "socket")
        self.ankle_site = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{n}_ankle")
                           for n in ("l_foot", "p_foot")}
        self.torso_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
        sid = lambda n: m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, n)]  # noqa: E731
        self.sensor_adr = {n: sid(n) for n in ("socket_force", "socket_torque", "socket_acc", "socket_gyro")}
        self._jac = np.zeros((3, m.nv))
        self._jp = np.zeros((4, 3, m.nv))
        self._jpd = np.zeros((4, 3, m.nv))
        self._f6 = np.zeros(6)
        self.hfield = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_HFIELD, "terrain")
        self._is_ground = np.zeros(m.ngeom, dtype=bool)
        self._is_ground[self.ground_geom] = True
        self.terrain = None  # a prosthenv.terrain.Terrain when the model has a height field
        if self.hfield >= 0:
            self.tile_geoms = np.array([gid(f"tile_{n}") for n in CONTACT_NAMES])
            self._is_ground[self.tile_geoms] = True
            self._tile_mocap = [int(b) for b in m.body_mocapid[m.geom_bodyid[self.tile_geoms]]]
        og = gid("obstacle")
        self.obstacle_mocap = int(m.body_mocapid[m.geom_bodyid[og]]) if og >= 0 else -1
        if og >= 0:
            self._is_ground[og] = True
            self.obstacle_half = m.geom_size[og, [0, 2]].copy()
        assert tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu)) == ACTUATED_JOINTS

    # -- state ---------------------------------------------------------------------------------
    @property
    def qpos(self) -> np.ndarray:
        return self.data.qpos

    @property
    def qvel(self) -> np.ndarray:
        return self.data.qvel

    def set_state(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        if self.terrain is not None:
            mujoco.mj_kinematics(self.model, self.data)
            self.update_tiles()
        mujoco.mj_forward(self.model, self.data)

    def set_terrain(self, heights: np.ndarray) -> None:
        """Write a height profile (``ncol`` samples along x, metres) into the terrain height field."""
        if self.hfield < 0:
            raise ValueError("this model has a flat ground plane; build it with terrain_grid for a terrain")
        m = self.model
        ncol, nrow = int(m.hfield_ncol[self.hfield]), int(m.hfield_nrow[self.hfield])
        z_range = float(m.hfield_size[self.hfield, 2])
        h = np.asarray(heights, dtype=float)
        if h.shape != (ncol,) or np.max(np.abs(h)) > z_range / 2:
            raise ValueError(f"terrain heights must have shape ({ncol},) and |h| <= {z_range / 2} m")
        adr = int(m.hfield_adr[self.hfield])
        m.hfield_data[adr:adr + nrow * ncol] = np.tile(h / z_range + 0.5, nrow)

    def use_terrain(self, terrain) -> None:
        """Simulate on ``terrain`` (a :class:`prosthenv.terrain.Terrain` on this model's grid): heights
        into the height field (visual, and the ground for every non-foot geom) and the foot tiles."""
        self.set_terrain(terrain.heights)
        self.terrain = terrain
        self.data.mocap_pos[self._tile_mocap, 1] = 0.0
        self.data.mocap_quat[self._tile_mocap, 1] = 0.0
        self.data.mocap_quat[self._tile_mocap, 3] = 0.0

    def update_tiles(self) -> None:
        """Put each foot point's tile under it: top face = the terrain's tangent plane at the point's x
        (slope from ±CONTACT_RADIUS; inside a stair riser it is the riser's slope). Done once per
        control step (:meth:`begin_step`): within a control period a foot on the ground moves millimetres."""
        from prosthenv.model.mujoco_model import TILE_HALF_THICKNESS

        t, d = self.terrain, self.data
        r, T = CONTACT_RADIUS, TILE_HALF_THICKNESS
        pos, quat = d.mocap_pos, d.mocap_quat
        height = t.height_at
        for x, b in zip(d.geom_xpos[self.contact_geoms, 0].tolist(), self._tile_mocap):
            h = height(x)
            rise = height(x + r) - height(x - r)
            # Tile x-axis along (cos θ, 0, sin θ): rotation about +y by −θ; centre half a thickness below.
            if rise == 0.0:  # level (θ = 0: the same numbers as the general case, without the trigonometry)
                pos[b, 0], pos[b, 2], quat[b, 0], quat[b, 2] = x, h - T, 1.0, -0.0
                continue
            theta = math.atan(rise / (2 * r))
            pos[b, 0] = x + math.sin(theta) * T
            pos[b, 2] = h - math.cos(theta) * T
            quat[b, 0] = math.cos(-theta / 2)
            quat[b, 2] = math.sin(-theta / 2)

    def set_surface(self, friction: float, timeconst: float, dampratio: float) -> None:
        """Ground contact properties: sliding friction and MuJoCo soft-contact (time constant, damping ratio)."""
        self.model.geom_friction[self.ground_geom, 0] = friction
        self.model.geom_solref[self.ground_geom] = (timeconst, dampratio)

    def place_obstacle(self, x_front: float, ground: float, height: float) -> None:
        """Put the obstacle box with its near (rear) face at ``x_front`` and its top ``height`` above
        ``ground`` (the box is lowered into the floor for smaller heights)."""
        hx, hz = self.obstacle_half
        self.data.mocap_pos[self.obstacle_mocap] = (x_front + hx, 0.0, ground + height - hz)

    def push(self, force_xz: tuple[float, float] | None) -> None:
        """External force (x, z) [N] on the torso COM until changed (``None``: remove)."""
        f = self.data.xfrc_applied[self.torso_body]
        f[:] = 0.0
        if force_xz is not None:
            f[0], f[2] = force_xz

    # -- stepping ------------------------------------------------------------------------------
    def begin_step(self) -> None:
        """Bring kinematics, M, bias forces and contacts up to date with the current state."""
        if self.terrain is not None:
            self.update_tiles()
        mujoco.mj_step1(self.model, self.data)

    def finish_step(self, ctrl: np.ndarray, n_substeps: int, substep_hook=None) -> None:
        """Apply actuator torques ``ctrl`` (ACTUATED_JOINTS order) and integrate ``n_substeps`` steps."""
        d = self.data
        d.ctrl[:] = ctrl
        mujoco.mj_step2(self.model, d)
        for _ in range(n_substeps - 1):
            if substep_hook is not None:
                substep_hook()
            mujoco.mj_step(self.model, d)

    # -- quantities (valid after begin_step / mj_forward) --------------------------------------
    def point_jacobian(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(2×nv Jacobian, 2-vector J̇q̇) of contact point k in world x–z."""
        return self.point_jacobians()[k]

    def point_jacobians(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(2×nv Jacobian, J̇q̇) of all four contact points in world x–z, CONTACT_NAMES order
        (the MuJoCo calls write into one preallocated buffer)."""
        m, d = self.model, self.data
        pos = d.geom_xpos[self.contact_geoms]
        for k in range(4):
            b = int(self.contact_body[k])
            mujoco.mj_jac(m, d, self._jp[k], None, pos[k], b)
            mujoco.mj_jacDot(m, d, self._jpd[k], None, pos[k], b)
        J = self._jp[:, [0, 2], :]  # (4, 2, nv) copy
        jd = self._jpd[:, [0, 2], :] @ d.qvel  # (4, 2)
        return [(J[k], jd[k]) for k in range(4)]

    def contact_point_pos(self) -> np.ndarray:
        """(4, 2) world x–z of the contact-sphere centres."""
        return self.data.geom_xpos[self.contact_geoms][:, [0, 2]]

    def contacts(self, forces: bool = True) -> ContactState:
        """Active contact points and their ground-reaction forces (world frame).

        A point is active when its sphere touches or penetrates the ground (geometry, always
        current). Forces come from the constraint solver and are only consistent with the contact
        list after a full ``mj_step``/``mj_forward`` — *not* right after ``mj_step1`` (the solver has
        not run yet for the new contact set); pass ``forces=False`` there.
        """
        m, d = self.model, self.data
        active = np.zeros(4, dtype=bool)
        force = np.zeros((4, 2))
        other = False
        f6 = self._f6
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = c.geom[0], c.geom[1]
            ground1 = self._is_ground[g1]
            g = g2 if ground1 else g1
            k = self._geom_to_contact[g]
            if k < 0:
                if c.dist < 0.0:
                    other = True
                continue
            if c.dist <= 0.0:
                active[k] = True
            if not forces:
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            # f6 is in the contact frame (normal first); rotate to world. frame rows = axes.
            fw = c.frame.reshape(3, 3).T @ f6[:3]
            if not ground1:  # force on geom2 by geom1 convention: make it "ground on foot"
                fw = -fw
            force[k] += fw[[0, 2]]
        return ContactState(active, force, other)

    def com_jacobian(self) -> np.ndarray:
        """2×nv Jacobian of the whole-body centre of mass (x, z)."""
        mujoco.mj_jacSubtreeCom(self.model, self.data, self._jac, self.torso_body)
        return self._jac[[0, 2]].copy()

    def socket_wrench(self) -> np.ndarray:
        """Load-cell wrench (Fx, Fz, My) in the socket frame: force/torque of the residual limb on
        the prosthesis, as MuJoCo's site force/torque sensors report it (child-on-parent sign)."""
        s, a = self.data.sensordata, self.sensor_adr
        f, t = s[a["socket_force"]:a["socket_force"] + 3], s[a["socket_torque"]:a["socket_torque"] + 3]
        return np.array([f[0], f[2], t[1]])

    def socket_imu(self) -> np.ndarray:
        """(pitch, pitch rate, acc_x, acc_z) of the socket frame; acc is specific force in the frame."""
        q = self.data.qpos
        s, a = self.data.sensordata, self.sensor_adr
        acc = s[a["socket_acc"]:a["socket_acc"] + 3]
        gyro = s[a["socket_gyro"]:a["socket_gyro"] + 3]
        return np.array([q[2] - q[6], gyro[1], acc[0], acc[2]])

    def foot_load(self, contacts: ContactState, foot: str = "p") -> tuple[float, float]:
        """Insole reading of a foot: vertical ground force [N] and pitch moment about the ankle [N·m]
        (positive = dorsiflexing, i.e. the ground pushes the toe up, as in push-off)."""
        ks = (2, 3) if foot == "p" else (0, 1)
        ankle = self.data.site_xpos[self.ankle_site["p_foot" if foot == "p" else "l_foot"]][[0, 2]]
        pts = self.contact_point_pos()
        fz = 0.0
        my = 0.0
        for k in ks:
            f = contacts.force[k]
            r = pts[k] - ankle
            r[1] -= CONTACT_RADIUS  # force acts at the bottom of the sphere
            fz += f[1]
            # moment about +y of r × f in x–z: M_y = r_z f_x − r_x f_z; dorsiflexing = toe up = about −y.
            my += r[1] * f[0] - r[0] * f[1]
        return fz, -my
