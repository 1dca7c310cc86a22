"""Human-like periodic reference gait from the WBDS normative data (Fukuchi et al. 2018, CC BY 4.0).

Fit: each joint's mean curve is fitted, over the gait cycle, with a truncated Fourier series of
``harmonics`` terms (least squares; smooth, periodic, analytic derivatives — the route Heidarzadeh et
al. 2019 take with 20 terms on Winter's data; the thesis fits Bézier polynomials per domain instead,
which is equivalent for a periodic level-ground gait and needs no domain-boundary continuity
constraints).

Model conventions (see :mod:`prosthenv.params`): the model's torso is one head–arms–trunk segment,
so its hip angle is the thigh relative to the *trunk*, while the data's is relative to the *pelvis*
(≈ 10° anterior tilt). With the trunk held at a forward lean ``torso_lean`` the model hip reference
is ``hip_data − pelvis_tilt_data + torso_lean`` (the thigh keeps its measured world orientation).
Knee and ankle are used as measured.

Phase: ``s ∈ [0, 1)`` is the gait cycle of the *prosthesis* side, 0 = prosthesis heel strike. The
left (sound) leg runs half a cycle ahead: ``s_left = s + 0.5``. Prosthesis domains: stance
``[0, toe_off)`` and swing ``[toe_off, 1)`` with ``toe_off = 0.62`` (Perry's phases, the thesis's
12/19/19/12 % stance split, Sec. 9.2).

Kinematic consistency (documented adaptation of the data): with rigid model segments in de Leva
proportions the measured late-swing leg extension puts the swing heel on the ground at ≈ 90 % of
the cycle, i.e. before the reference heel strike. A late-swing hip flexion offset
``A · sin²(π (s − 0.75) / 0.25)`` for ``s ∈ [0.75, 1]`` (zero at heel strike) is added, with ``A`` the
smallest multiple of 1° (≤ 15°) for which the heel of the kinematic reference walk stays at least
``LATE_SWING_CLEARANCE`` above the ground until 97 % of the cycle. :attr:`GaitReference.hip_offset`
reports ``A`` (S1: see ``results/``).

Scaling to the subject: angles are scale-free; the stride length comes from the model's own
kinematics (heel-to-heel distance at double support in the reference pose, ×2) and the stride time
from the target speed, which by default is scaled with leg length at a constant Froude number
(``v = sqrt(Fr · g · leg_length)`` with Fr = 0.163, i.e. 1.2 m/s for a 0.90 m leg).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from importlib import resources

import mujoco
import numpy as np

from prosthenv.params import CONTACT_RADIUS, GRAVITY, BodyModel

CONDITIONS = ("slow", "comfortable", "fast")
TOE_OFF = 0.62
FROUDE = 0.163
LATE_SWING_CLEARANCE = 0.01  # m
TABLE_SIZE = 4096  # points per cycle of the run-time joint-reference table
REF_JOINTS = ("l_hip", "l_knee", "l_ankle", "r_hip", "p_knee", "p_ankle")
"""Order of the joints returned by :meth:`GaitReference.evaluate` (human joints, then prosthesis)."""


def load_wbds(condition: str = "comfortable") -> dict[str, np.ndarray]:
    """Return ``{pct, pelvis_tilt, hip, knee, ankle}`` (+ ``*_sd``) in DEGREES for one condition."""
    if condition not in CONDITIONS:
        raise ValueError(f"unknown gait condition {condition!r}; allowed: {CONDITIONS}")
    text = resources.files("prosthenv.data").joinpath("wbds_level_walking.csv").read_text()
    rows = [r for r in csv.DictReader(text.splitlines()) if r["condition"] == condition]
    out = {"pct": np.array([float(r["pct"]) for r in rows])}
    for k in ("pelvis_tilt", "hip", "knee", "ankle"):
        out[k] = np.array([float(r[f"{k}_mean"]) for r in rows])
        out[f"{k}_sd"] = np.array([float(r[f"{k}_sd"]) for r in rows])
    return out


def fit_fourier(s: np.ndarray, y: np.ndarray, harmonics: int) -> np.ndarray:
    """Least-squares coefficients ``[a0, a1, b1, …, aK, bK]`` of ``a0 + Σ a_k cos 2πks + b_k sin 2πks``."""
    cols = [np.ones_like(s)]
    for k in range(1, harmonics + 1):
        cols += [np.cos(2 * np.pi * k * s), np.sin(2 * np.pi * k * s)]
    coef, *_ = np.linalg.lstsq(np.stack(cols, axis=1), y, rcond=None)
    return coef


@dataclass
class ReferenceSample:
    """Reference at one phase: angles [rad], and first/second derivatives w.r.t. the phase s."""

    q: np.ndarray
    dq_ds: np.ndarray
    d2q_ds2: np.ndarray


class GaitReference:
    """Periodic joint references for all six actuated joints as a function of the phase ``s``.

    :param body_model: the body the reference is scaled to.
    :param speed: target walking speed [m/s]; ``None`` = Froude-scaled comfortable speed.
    :param condition: WBDS speed condition whose curves are used.
    :param harmonics: number of Fourier harmonics of the fit.
    :param torso_lean_deg: trunk forward lean held by the virtual human [deg].
    """

    def __init__(self, body_model: BodyModel, speed: float | None = None, condition: str = "comfortable",
                 harmonics: int = 10, torso_lean_deg: float = 3.0) -> None:
        data = load_wbds(condition)
        self.body_model = body_model
        self.condition = condition
        self.harmonics = harmonics
        self.torso_lean = math.radians(torso_lean_deg)
        self.toe_off = TOE_OFF
        pct = data["pct"][:-1] / 100.0  # 100 % duplicates 0 %
        deg = np.pi / 180.0
        hip = (data["hip"] - data["pelvis_tilt"])[:-1] * deg + self.torso_lean
        knee = data["knee"][:-1] * deg
        ankle = data["ankle"][:-1] * deg
        # One leg's curves (hip, knee, ankle); the left leg is evaluated half a cycle ahead.
        self._coef = np.stack([fit_fourier(pct, y, harmonics) for y in (hip, knee, ankle)])  # (3, 2K+1)
        self._k = 2 * np.pi * np.arange(1, harmonics + 1)
        self.sd = {k: data[f"{k}_sd"][:-1] * deg for k in ("hip", "knee", "ankle")}
        self.hip_offset = 0.0
        self.leg_length = body_model.subject.leg_length
        self.speed = float(speed) if speed is not None else math.sqrt(FROUDE * GRAVITY * self.leg_length)
        if not 0.3 <= self.speed <= 2.5:
            raise ValueError(f"target speed must be in [0.3, 2.5] m/s, got {self.speed}")
        self.stride_length, self.hip_height = self._stride_geometry()
        for a_deg in range(1, 16):
            if self._late_swing_clearance() >= LATE_SWING_CLEARANCE:
                break
            self.hip_offset = math.radians(a_deg)
            self.stride_length, self.hip_height = self._stride_geometry()
        self.stride_time = self.stride_length / self.speed
        # Run-time tables on uniform phase grids (linear interpolation): the joint reference on
        # TABLE_SIZE points (max. error vs. the Fourier series < 1e-5 rad, tested) and the
        # kinematic-walk geometry on its own grid (identical to np.interp on that grid).
        g = np.linspace(0.0, 1.0, TABLE_SIZE + 1)
        r = self.leg(g)
        self._leg_table = np.concatenate([r.q, r.dq_ds, r.d2q_ds2], axis=1)  # (N+1, 9)
        self._geo = np.stack([self._hip_x, self._hip_z, self._hip_dx, self._heel_rel_x, self._heel_height,
                              self._heel_rel_dx, self._heel_dz, self._toe_height, self._toe_dz], axis=1)

    # -- evaluation --------------------------------------------------------------------------
    def leg(self, s: float | np.ndarray) -> ReferenceSample:
        """(hip, knee, ankle) reference of *one* leg at its own gait phase s (model conventions)."""
        s = np.asarray(s, dtype=float)
        ks = np.multiply.outer(s, self._k)
        c, sn = np.cos(ks), np.sin(ks)
        a, b = self._coef[:, 1::2], self._coef[:, 2::2]
        q = self._coef[:, 0] + c @ a.T + sn @ b.T
        dq = (-sn * self._k) @ a.T + (c * self._k) @ b.T
        d2q = (-c * self._k**2) @ a.T + (-sn * self._k**2) @ b.T
        if self.hip_offset:
            w = np.clip((s - 0.75) / 0.25, 0.0, 1.0)
            on = (w > 0.0) & (w < 1.0)
            ph = np.pi * w
            q[..., 0] += self.hip_offset * np.sin(ph) ** 2
            dq[..., 0] += on * self.hip_offset * np.pi / 0.25 * np.sin(2 * ph)
            d2q[..., 0] += on * self.hip_offset * 2 * (np.pi / 0.25) ** 2 * np.cos(2 * ph)
        return ReferenceSample(q, dq, d2q)

    def leg_at(self, s: float) -> np.ndarray:
        """Tabulated :meth:`leg` at one phase: ``[q(3), dq/ds(3), d²q/ds²(3)]`` (the run-time path)."""
        x = (s % 1.0) * TABLE_SIZE
        i = min(int(x), TABLE_SIZE - 1)
        f = x - i
        t = self._leg_table
        return t[i] + f * (t[i + 1] - t[i])

    def evaluate(self, s: float) -> ReferenceSample:
        """Reference of :data:`REF_JOINTS` at prosthesis phase s (left leg at s + 0.5; tabulated)."""
        left, right = self.leg_at(s + 0.5), self.leg_at(s)
        return ReferenceSample(np.concatenate([left[0:3], right[0:3]]), np.concatenate([left[3:6], right[3:6]]),
                               np.concatenate([left[6:9], right[6:9]]))

    def prosthesis(self, s: float | np.ndarray) -> np.ndarray:
        """Desired prosthesis (knee, ankle) angles [rad] at phase s — what RMSE is measured against."""
        if np.ndim(s) == 0:
            return self.leg_at(float(s))[1:3]
        return self.leg(np.asarray(s) % 1.0).q[..., 1:]

    # -- geometry ----------------------------------------------------------------------------
    def pose(self, s: float) -> np.ndarray:
        """Full qpos of the reference posture at phase s, hip at the kinematic reference position."""
        q = np.zeros(9)
        q[0] = float(np.interp(s % 1.0, self._grid, self._hip_x)) + np.floor(s) * self.stride_length
        q[1] = float(np.interp(s % 1.0, self._grid, self._hip_z))
        q[2] = self.torso_lean
        q[3:] = self.evaluate(s % 1.0).q
        return q

    def _geo_at(self, s: float) -> np.ndarray:
        """Kinematic-walk geometry row at phase s (linear interpolation on the uniform walk grid)."""
        n = len(self._grid) - 1
        x = (s % 1.0) * n
        i = min(int(x), n - 1)
        f = x - i
        g = self._geo
        return g[i] + f * (g[i + 1] - g[i])

    def hip(self, s: float) -> tuple[float, float, float]:
        """Kinematic reference hip (x within the stride, height, dx/ds) at phase s ∈ [0, 1)."""
        r = self._geo_at(s)
        return float(r[0]), float(r[1]), float(r[2])

    def sound_heel(self, s: float) -> tuple[float, float, float, float]:
        """Sound-side heel in the kinematic reference walk at prosthesis phase s: (x relative to the
        hip, height of the sphere bottom above the ground, and their derivatives w.r.t. s)."""
        r = self._geo_at(s)
        return float(r[3]), float(r[4]), float(r[5]), float(r[6])

    def sound_toe(self, s: float) -> tuple[float, float]:
        """Sound-side toe height above the ground in the reference walk at prosthesis phase s, and
        its derivative w.r.t. s (the prosthesis toe at phase s is ``sound_toe(s + 0.5)``)."""
        r = self._geo_at(s)
        return float(r[7]), float(r[8])

    def progression(self, s0: float, s1: float) -> float:
        """Hip progression [m] of the reference walk from phase ``s0`` to phase ``s1 ≥ s0`` (may wrap
        past 1: whole strides add ``stride_length``)."""
        n0, n1 = math.floor(s0), math.floor(s1)
        return self.hip(s1 - n1)[0] - self.hip(s0 - n0)[0] + (n1 - n0) * self.stride_length

    def phase_at(self, s0: float, progression: float) -> float:
        """Phase reached after the hip progressed ``progression`` metres from phase ``s0`` (monotone)."""
        x = float(np.interp(s0, self._grid, self._hip_x)) + progression
        return float(np.interp(x, self._hip_x, self._grid))

    def _kinematic_walk(self, n: int = 1000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Walk the reference pose over one stride with the support foot pivoting on the ground.

        Support: prosthesis foot for s ∈ [0, 0.5), sound foot for s ∈ [0.5, 1) (switch at the
        contralateral heel strike). Within a support phase the pivot is whichever of the support
        foot's heel/toe spheres is lowest, held fixed on the ground (heel, ankle and forefoot rockers
        of a rigid foot). Returns the hip x (from 0), the hip height, and the phase grid.
        """
        from prosthenv.model.mujoco_model import build_model

        m = build_model(self.body_model)
        d = mujoco.MjData(m)
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in ("l_heel", "l_toe", "p_heel", "p_toe")]
        grid = np.linspace(0.0, 1.0, n + 1)
        hip_x = np.zeros(n + 1)
        hip_z = np.zeros(n + 1)
        heel = np.zeros((n + 1, 2))  # left heel sphere centre, world
        toe_z = np.zeros(n + 1)
        pivot, anchor = None, None
        for i, s in enumerate(grid):
            d.qpos[:] = 0.0
            d.qpos[2] = self.torso_lean
            d.qpos[3:] = self.leg(np.array([(s + 0.5) % 1.0, s % 1.0])).q.ravel()  # exact (table not built yet)
            mujoco.mj_kinematics(m, d)
            pts = d.geom_xpos[ids][:, [0, 2]]  # relative to the hip at the origin
            cand = (2, 3) if s < 0.5 else (0, 1)
            k = cand[int(np.argmin(pts[list(cand), 1]))]
            if pivot is None:  # start with the pivot sphere resting on the ground
                hip = np.array([0.0, CONTACT_RADIUS - pts[k, 1]])
                anchor = hip + pts[k]
            elif k != pivot:  # new pivot: fix it where it is now
                anchor = hip + pts[k]
            hip = anchor - pts[k]
            pivot = k
            hip_x[i], hip_z[i] = hip
            heel[i] = hip + pts[0]
            toe_z[i] = hip[1] + pts[1, 1]
        self._heel_rel_x = heel[:, 0] - hip_x
        self._heel_height = heel[:, 1] - CONTACT_RADIUS
        self._toe_height = toe_z - CONTACT_RADIUS
        return grid, hip_x - hip_x[0], hip_z

    def _late_swing_clearance(self) -> float:
        """Lowest sound-heel height of the kinematic walk while the sound leg is in 80–97 % of its cycle."""
        m = (self._grid > 0.30) & (self._grid < 0.47)
        return float(self._heel_height[m].min())

    def _stride_geometry(self) -> tuple[float, float]:
        """Stride length and mean hip height from the kinematic walk of the reference pose."""
        self._grid, self._hip_x, self._hip_z = self._kinematic_walk()
        dx = np.gradient(self._hip_x, self._grid)[:-1]
        w = len(dx) // 20  # circular moving average over ±0.05 of the cycle (pivot switches)
        kernel = np.ones(2 * w + 1) / (2 * w + 1)
        dx = np.convolve(np.concatenate([dx[-w:], dx, dx[:w]]), kernel, mode="valid")
        self._hip_dx = np.append(dx, dx[0])
        self._heel_rel_dx = np.gradient(self._heel_rel_x, self._grid)
        self._heel_dz = np.gradient(self._heel_height, self._grid)
        self._toe_dz = np.gradient(self._toe_height, self._grid)
        return float(self._hip_x[-1]), float(np.mean(self._hip_z))
