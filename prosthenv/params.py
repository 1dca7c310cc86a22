"""Subject and prosthesis parameters: the single source of truth for every physical number.

Everything the simulator (MuJoCo) and the controllers (Pinocchio) know about the body is derived
here, from a :class:`Subject` (height, mass, sex) and a :class:`Prosthesis` (AMPRO3-like device).
:func:`build_body` turns both into a :class:`BodyModel`, a plain description of the planar kinematic
tree (bodies, joints, inertias, contact points) that :mod:`prosthenv.model.mujoco_model` and
:mod:`prosthenv.model.pinocchio_model` both translate, so the two models cannot drift apart.

Conventions (used by the reference data, the model and every controller)
-----------------------------------------------------------------------
* Sagittal plane x (forward) – z (up); rotations about y. SI units; degrees only at the edges.
* Joint angles are clinical: hip flexion +, knee flexion +, ankle dorsiflexion +. Zero is the
  anatomical neutral pose (straight leg, sole perpendicular to the shank).
* Torso pitch (root hinge) is positive for a *forward* lean.
* Generalised coordinates ``q = (x, z, pitch, l_hip, l_knee, l_ankle, r_hip, p_knee, p_ankle)``;
  ``x, z`` are the world position of the hip-joint centre (the floating base sits at the hips).
  The right leg is the amputated one: a residual thigh (``r_hip``) rigidly attached to the
  prosthesis socket, then the prosthesis knee (``p_knee``) and ankle (``p_ankle``).

Anthropometry
-------------
Leg segments (thigh, shank, foot: mass fraction, length / height, centre-of-mass position and
sagittal radius of gyration) come from **de Leva (1996)**, *Adjustments to Zatsiorsky–Seluyanov's
segment inertia parameters*, J. Biomech. 29(9):1223–1230, Table 4 — separate female and male
columns, so sex changes the body. de Leva has no single head–arms–trunk (HAT) segment; the HAT takes
the remaining mass (1 − 2·leg), and its length (hip → shoulder, 0.288·H), COM position (0.626 of
that length from the hip) and radius of gyration (0.496 of that length) come from **Winter (2009)**,
*Biomechanics and Motor Control of Human Movement*, 4th ed., Table 4.1 / Fig. 4.1, as does the ankle
height (0.039·H). The thesis (Gehlhar 2023) used Plagenhoef + Erdmann instead; de Leva is used here
because it is sex-specific and openly tabulated with lengths and radii of gyration.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

GRAVITY = 9.81
"""Gravitational acceleration [m/s²] used by every model."""

Sex = Literal["female", "male"]

# de Leva (1996) Table 4: mass fraction of body mass; segment length as a fraction of stature
# (de Leva's mean segment length / mean stature: 1735 mm female, 1741 mm male); COM from the
# proximal end (foot: from the heel) as a fraction of segment length; sagittal radius of gyration
# about the COM as a fraction of segment length.
_DE_LEVA: dict[str, dict[str, tuple[float, float, float, float]]] = {
    #            mass     length           com      r_gyr (sagittal)
    "female": {
        "thigh": (0.1478, 368.5 / 1735.0, 0.3612, 0.369),
        "shank": (0.0481, 432.3 / 1735.0, 0.4416, 0.271),
        "foot": (0.0129, 228.3 / 1735.0, 0.4014, 0.299),
    },
    "male": {
        "thigh": (0.1416, 422.2 / 1741.0, 0.4095, 0.329),
        "shank": (0.0433, 434.0 / 1741.0, 0.4459, 0.255),
        "foot": (0.0137, 258.1 / 1741.0, 0.4415, 0.257),
    },
}
# Winter (2009) Table 4.1 / Fig. 4.1 (unisex).
_WINTER_HAT_LENGTH = 0.288  # greater trochanter -> glenohumeral joint, fraction of stature
_WINTER_HAT_COM = 0.626  # fraction of HAT length from the hip
_WINTER_HAT_RGYR = 0.496  # radius of gyration about the COM, fraction of HAT length
_WINTER_ANKLE_HEIGHT = 0.039  # lateral malleolus above the floor, fraction of stature

# Assumed foot geometry (not in either table): the ankle joint sits 22 % of the foot length in
# front of the heel, and the toe contact point (ball of the foot / toes) at 80 % of the foot length.
_ANKLE_FROM_HEEL = 0.22
_TOE_CONTACT = 0.80
CONTACT_RADIUS = 0.02
"""Radius of the heel/toe contact spheres [m]."""

# Human joint torque limits [N·m per kg body mass]. Peak moments in level walking are about
# 1.0 (hip), 0.8 (knee) and 1.6 (ankle) N·m/kg (Winter 2009, ch. 5); the limits allow a margin for
# balance recovery while staying well below maximal isometric strength (≈ 3 N·m/kg).
HUMAN_TORQUE_PER_KG = {"hip": 2.0, "knee": 1.8, "ankle": 2.2}


@dataclass(frozen=True)
class Subject:
    """A person, built from height, mass and sex with de Leva (1996) + Winter (2009) tables.

    :param name: label used in logs and results.
    :param height: stature [m], 1.4 – 2.1.
    :param mass: body mass of the intact body [kg], 35 – 150. The amputee model removes the right
        shank, foot and distal thigh and adds the prosthesis (see :func:`build_body`).
    :param sex: ``"female"`` or ``"male"`` (selects the de Leva column).
    """

    name: str = "custom"
    height: float = 1.75
    mass: float = 70.0
    sex: Sex = "male"

    def __post_init__(self) -> None:
        if not (isinstance(self.height, (int, float)) and 1.4 <= self.height <= 2.1):
            raise ValueError(f"subject height must be a number in [1.4, 2.1] m, got {self.height!r}")
        if not (isinstance(self.mass, (int, float)) and 35.0 <= self.mass <= 150.0):
            raise ValueError(f"subject mass must be a number in [35, 150] kg, got {self.mass!r}")
        if self.sex not in ("female", "male"):
            raise ValueError(f"subject sex must be 'female' or 'male', got {self.sex!r}")

    # -- anthropometry -----------------------------------------------------------------------
    def leg_segment(self, segment: str) -> tuple[float, float, float, float]:
        """(mass [kg], length [m], com fraction, radius of gyration [m]) of a de Leva leg segment."""
        mf, lf, cf, rf = _DE_LEVA[self.sex][segment]
        length = lf * self.height
        return mf * self.mass, length, cf, rf * length

    @property
    def ankle_height(self) -> float:
        """Ankle joint above the sole [m] (Winter 2009)."""
        return _WINTER_ANKLE_HEIGHT * self.height

    @property
    def leg_length(self) -> float:
        """Hip-joint centre above the floor with straight legs [m]."""
        return self.leg_segment("thigh")[1] + self.leg_segment("shank")[1] + self.ankle_height


SUBJECTS: dict[str, Subject] = {
    # The thesis's two subjects (Gehlhar 2023, Sec. 9.3).
    "S1": Subject(name="S1", height=1.70, mass=66.0, sex="female"),
    "S2": Subject(name="S2", height=1.80, mass=75.0, sex="male"),
}


RANDOM_SUBJECT_RANGES = {"height": (1.55, 1.90), "bmi": (19.0, 29.0), "sex": ("female", "male")}
"""``subject="random"``: sex uniform, height uniform in 1.55–1.90 m, mass from a BMI uniform in
19–29 kg/m² (mass = BMI · height²) — adult ranges of the WBDS cohort and of transfemoral amputee
studies (documented choice)."""


def random_subject(rng: np.random.Generator) -> Subject:
    """Draw a subject from :data:`RANDOM_SUBJECT_RANGES` (fixed draw order: sex, height, BMI)."""
    r = RANDOM_SUBJECT_RANGES
    sex = r["sex"][int(rng.integers(0, 2))]
    height = float(rng.uniform(*r["height"]))
    mass = float(rng.uniform(*r["bmi"])) * height**2
    return Subject(name=f"random-{sex[0]}-{height:.2f}m-{mass:.1f}kg", height=round(height, 3),
                   mass=round(mass, 2), sex=sex)


def make_subject(spec: str | dict | Subject) -> Subject:
    """Return a :class:`Subject` from a preset name (``"S1"``, ``"S2"``), a kwargs dict or a Subject."""
    if isinstance(spec, Subject):
        return spec
    if isinstance(spec, str):
        if spec not in SUBJECTS:
            raise ValueError(f"unknown subject preset {spec!r}; allowed: {sorted(SUBJECTS)} or a dict "
                             "with keys height, mass, sex[, name]")
        return SUBJECTS[spec]
    if isinstance(spec, dict):
        allowed = {f.name for f in dataclasses.fields(Subject)}
        unknown = set(spec) - allowed
        if unknown:
            raise ValueError(f"unknown subject keys {sorted(unknown)}; allowed: {sorted(allowed)}")
        return Subject(**spec)
    raise ValueError(f"subject must be a preset name, a dict or a Subject, got {type(spec).__name__}")


@dataclass(frozen=True)
class Prosthesis:
    """A powered transfemoral knee–ankle prosthesis modelled on AMPRO3 (Gehlhar 2023, Sec. 3.3, 8.3).

    Published: 5.95 kg device, 451 mm tall (Azimi et al. 2019, Sec. V-A), two MOOG BN23 BLDC motors
    with 1 N·m peak torque, 120:1 (knee) and 175:1 (ankle) reductions. Everything else is an
    assumption, stated beside each field.

    Geometry: the prosthetist aligns the device so the prosthetic knee and ankle axes are at the same
    height as the sound side, so the pylon length follows the subject (knee axis to sole 0.49 m for
    S1 and 0.52 m for S2, i.e. AMPRO3's 0.451 m with a 4–7 cm longer pylon).
    """

    #: Device mass [kg] (published), split below (assumed): knee unit incl. socket adapter and knee
    #: motor/harmonic drive; shank incl. pylon and the ankle motor mounted high on it; foot plate.
    mass: float = 5.95
    mass_split: tuple[float, float, float] = (2.40, 2.75, 0.80)
    #: Socket attachment → knee axis [m] (assumed: knee adapter + knee housing).
    adapter_length: float = 0.06
    #: COM of the shank part below the knee as a fraction of its length (assumed: motor mounted high).
    shank_com: float = 0.30
    #: Motor peak torque [N·m] and gear ratios (knee, ankle) (published).
    motor_peak_torque: float = 1.0
    gear_ratio: tuple[float, float] = (120.0, 175.0)
    #: Rotor inertia of one BN23-class motor incl. pulley and wave generator [kg·m²] (assumed, the
    #: order of magnitude of 58 mm-frame BLDC rotors; not from a datasheet). Reflected: J·N².
    rotor_inertia: float = 1.0e-5
    #: Viscous joint damping [N·m·s/rad] and Coulomb friction [N·m] at the output (assumed,
    #: harmonic-drive losses). Present in the simulator only; not "known" to the controllers.
    damping: tuple[float, float] = (0.5, 0.5)
    frictionloss: tuple[float, float] = (0.5, 0.5)
    #: Joint ranges [deg] (assumed): knee from 5° hyperextension stop to 115° flexion; ankle 30°
    #: plantarflexion to 25° dorsiflexion.
    knee_range_deg: tuple[float, float] = (-5.0, 115.0)
    ankle_range_deg: tuple[float, float] = (-30.0, 25.0)

    def __post_init__(self) -> None:
        if abs(sum(self.mass_split) - self.mass) > 1e-9:
            raise ValueError(f"prosthesis mass_split {self.mass_split} must add up to mass={self.mass}")

    @property
    def torque_limit(self) -> np.ndarray:
        """Peak output torque (knee, ankle) [N·m] = motor peak torque × reduction (≈ 120 / 175)."""
        return self.motor_peak_torque * np.asarray(self.gear_ratio)

    @property
    def armature(self) -> np.ndarray:
        """Reflected rotor inertia (knee, ankle) [kg·m²] = J_rotor · N²."""
        return self.rotor_inertia * np.asarray(self.gear_ratio) ** 2


#: Fraction of the intact thigh length kept by the residual limb (assumed; the socket's distal end
#: sits ``adapter_length`` above the knee axis), and the fraction of intact-thigh mass it keeps
#: (assumed: residual limb + socket).
RESIDUAL_MASS_FRACTION = 0.85


@dataclass(frozen=True)
class Joint:
    """A joint of the planar tree. ``axis_sign`` = +1 for rotation about +y, −1 about −y."""

    name: str
    kind: Literal["slide_x", "slide_z", "hinge"]
    axis_sign: float = 1.0
    range: tuple[float, float] | None = None  # rad (hinge) or m (slide)
    armature: float = 0.0
    damping: float = 0.0
    frictionloss: float = 0.0


@dataclass(frozen=True)
class Body:
    """A rigid body: placed at ``pos`` (x, z) in its parent frame, rotated only by its joints."""

    name: str
    parent: str
    pos: tuple[float, float]
    mass: float
    com: tuple[float, float]
    inertia_yy: float  # about the COM [kg·m²]
    joints: tuple[Joint, ...] = ()
    length: float = 0.0  # for visual capsules (segment runs from pos downward / upward)


@dataclass(frozen=True)
class BodyModel:
    """The planar human–prosthesis tree shared by the MuJoCo and Pinocchio builders."""

    subject: Subject
    prosthesis: "Prosthesis | TranstibialProsthesis"
    bodies: tuple[Body, ...]
    contact_points: dict[str, tuple[str, tuple[float, float]]]  # name -> (body, (x, z) of sphere centre)
    socket: tuple[str, tuple[float, float]]  # (body, position) of the load cell / socket attachment
    geometry: dict[str, float] = field(default_factory=dict)

    @property
    def total_mass(self) -> float:
        return float(sum(b.mass for b in self.bodies))

    @property
    def joint_names(self) -> list[str]:
        return [j.name for b in self.bodies for j in b.joints]

    def body(self, name: str) -> Body:
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)


JOINT_NAMES = ("root_x", "root_z", "root_pitch", "l_hip", "l_knee", "l_ankle", "r_hip", "p_knee", "p_ankle")
"""Generalised-coordinate order (qpos = qvel order, the model is planar)."""
HUMAN_JOINTS = ("l_hip", "l_knee", "l_ankle", "r_hip")
PROSTHESIS_JOINTS = ("p_knee", "p_ankle")


def human_torque_limits(subject: Subject) -> np.ndarray:
    """Torque limits [N·m] of the human joints (l_hip, l_knee, l_ankle, r_hip)."""
    t = HUMAN_TORQUE_PER_KG
    return subject.mass * np.array([t["hip"], t["knee"], t["ankle"], t["hip"]])


def build_body(subject: Subject, prosthesis: Prosthesis | None = None) -> BodyModel:
    """Derive the planar tree of the amputee + prosthesis from the parameter objects.

    Bodies: ``torso`` (HAT, floating base at the hip-joint centre), left ``l_thigh``/``l_shank``/
    ``l_foot``, residual ``r_thigh``, and the prosthesis ``p_thigh`` (knee unit, rigidly attached at
    the socket — no joint), ``p_shank``, ``p_foot``.
    """
    p = prosthesis or Prosthesis()
    H, M = subject.height, subject.mass
    deg = math.pi / 180.0

    m_th, l_th, c_th, r_th = subject.leg_segment("thigh")
    m_sh, l_sh, c_sh, r_sh = subject.leg_segment("shank")
    m_ft, l_ft, c_ft, r_ft = subject.leg_segment("foot")
    h_a = subject.ankle_height
    m_hat = M - 2.0 * (m_th + m_sh + m_ft)
    l_hat = _WINTER_HAT_LENGTH * H

    heel_x = -_ANKLE_FROM_HEEL * l_ft
    toe_x = heel_x + _TOE_CONTACT * l_ft
    sphere_z = -h_a + CONTACT_RADIUS
    foot_com = (heel_x + c_ft * l_ft, -0.5 * h_a)

    # Residual limb: hip -> socket attachment, adapter_length above the knee axis.
    l_res = l_th - p.adapter_length
    if l_res <= 0.1:
        raise ValueError("prosthesis adapter_length leaves a residual thigh shorter than 0.1 m")
    m_res = RESIDUAL_MASS_FRACTION * m_th
    c_res = min(c_th * l_th, 0.9 * l_res)
    m_pt, m_ps, m_pf = p.mass_split
    ka, aa = p.armature
    kd, ad = p.damping
    kf, af = p.frictionloss
    hip_rng = (-40 * deg, 110 * deg)

    def rod(m: float, length: float) -> float:
        return m * length**2 / 12.0

    bodies = (
        Body("torso", "world", (0.0, 0.0), m_hat, (0.0, _WINTER_HAT_COM * l_hat),
             m_hat * (_WINTER_HAT_RGYR * l_hat) ** 2,
             (Joint("root_x", "slide_x"), Joint("root_z", "slide_z"), Joint("root_pitch", "hinge", +1.0)),
             length=l_hat),
        Body("l_thigh", "torso", (0.0, 0.0), m_th, (0.0, -c_th * l_th), m_th * r_th**2,
             (Joint("l_hip", "hinge", -1.0, hip_rng),), length=l_th),
        Body("l_shank", "l_thigh", (0.0, -l_th), m_sh, (0.0, -c_sh * l_sh), m_sh * r_sh**2,
             (Joint("l_knee", "hinge", +1.0, (-5 * deg, 130 * deg)),), length=l_sh),
        Body("l_foot", "l_shank", (0.0, -l_sh), m_ft, foot_com, m_ft * r_ft**2,
             (Joint("l_ankle", "hinge", -1.0, (-40 * deg, 30 * deg)),), length=l_ft),
        Body("r_thigh", "torso", (0.0, 0.0), m_res, (0.0, -c_res), m_res * (r_th * l_res / l_th) ** 2,
             (Joint("r_hip", "hinge", -1.0, hip_rng),), length=l_res),
        # Prosthesis knee unit: rigidly attached at the socket (no joint). Uniform rod (assumed).
        Body("p_thigh", "r_thigh", (0.0, -l_res), m_pt, (0.0, -0.5 * p.adapter_length),
             rod(m_pt, 0.12), (), length=p.adapter_length),
        Body("p_shank", "p_thigh", (0.0, -p.adapter_length), m_ps, (0.0, -p.shank_com * l_sh),
             rod(m_ps, l_sh),
             (Joint("p_knee", "hinge", +1.0, tuple(x * deg for x in p.knee_range_deg), ka, kd, kf),),
             length=l_sh),
        Body("p_foot", "p_shank", (0.0, -l_sh), m_pf, foot_com, rod(m_pf, l_ft),
             (Joint("p_ankle", "hinge", -1.0, tuple(x * deg for x in p.ankle_range_deg), aa, ad, af),),
             length=l_ft),
    )
    contacts = {
        "l_heel": ("l_foot", (heel_x, sphere_z)),
        "l_toe": ("l_foot", (toe_x, sphere_z)),
        "p_heel": ("p_foot", (heel_x, sphere_z)),
        "p_toe": ("p_foot", (toe_x, sphere_z)),
    }
    geometry = {
        "thigh": l_th, "shank": l_sh, "foot": l_ft, "ankle_height": h_a, "hat": l_hat,
        "residual": l_res, "heel_x": heel_x, "toe_x": toe_x, "leg_length": subject.leg_length,
    }
    model = BodyModel(subject, p, bodies, contacts, ("p_thigh", (0.0, 0.0)), geometry)
    assert tuple(model.joint_names) == JOINT_NAMES
    return model


@dataclass(frozen=True)
class TranstibialProsthesis:
    """A powered transtibial (ankle) prosthesis after Heidarzadeh et al. 2019 ("H19").

    Published (H19 Table IV, from Winter): amputation place (AP, the socket) → ankle ``l1`` = 0.24 m,
    shank (pylon + socket) 1.74 kg with its COM 0.15 m below the AP and 0.007 kg·m² about it; foot
    1.09 kg, COM 0.02 m from the ankle, 0.008 kg·m². Series-elastic actuator (H19 Table V, eqs. 4–10):
    moment arm r = 0.055 m, extension / flexion springs K_E = 6e5 / K_F = 3e5 N/m, reduction N = 100,
    efficiency η = 0.95.

    Assumed (H19 gives none): the foot's contact geometry is the sound foot's (so both feet roll
    alike; H19's foot is 0.21 m long, 0.07 m high); the foot COM lies 0.02 m straight below the ankle;
    the residual shank (knee → AP) keeps the intact shank's mass per length; peak ankle torque 150 N·m
    (≈ 2 N·m/kg for 75 kg; H19 states no limit); the SEA's load-side reflected motor inertia
    0.1 kg·m² (1e-5 kg·m² rotor × N²) and motor-side viscous friction 0.5 N·m·s/rad (load side);
    ankle joint range −30° … +25°; no parallel spring (H19's ``K_p^r`` has no published form).
    """

    l1: float = 0.24
    shank_mass: float = 1.74
    shank_com_from_ap: float = 0.15
    shank_inertia: float = 0.007
    foot_mass: float = 1.09
    foot_com_from_ankle: float = 0.02
    foot_inertia: float = 0.008
    torque_peak: float = 150.0
    sea_r: float = 0.055
    sea_k_extension: float = 6.0e5
    sea_k_flexion: float = 3.0e5
    sea_ratio: float = 100.0
    sea_efficiency: float = 0.95
    sea_inertia: float = 0.1
    sea_damping: float = 0.5
    ankle_range_deg: tuple[float, float] = (-30.0, 25.0)

    @property
    def torque_limit(self) -> np.ndarray:
        """Peak ankle torque [N·m] (one entry: the ankle is the only powered joint)."""
        return np.array([self.torque_peak])

    def sea_stiffness(self, deflection: float) -> float:
        """Torsional stiffness K_s r² [N·m/rad] of the series springs at ``deflection`` = θ_L − φ
        (H19 eq. 7: the flexion spring K_F for θ_L ≥ φ, else the extension spring K_E)."""
        return (self.sea_k_flexion if deflection >= 0.0 else self.sea_k_extension) * self.sea_r**2

    @property
    def motor_torque_limit(self) -> float:
        """Peak SEA motor torque [N·m] that yields ``torque_peak`` at the ankle: τ / (η N)."""
        return self.torque_peak / (self.sea_efficiency * self.sea_ratio)


def build_transtibial_body(subject: Subject, prosthesis: TranstibialProsthesis | None = None,
                           sea: bool = False) -> BodyModel:
    """The planar tree of a transtibial amputee: the same joints as :func:`build_body`
    (:data:`JOINT_NAMES`), but ``r_hip`` drives an intact thigh (``r_thigh``), ``p_knee`` is the
    amputee's own knee (actuated by the virtual human) carrying the residual shank (``r_shank``, knee →
    AP), the prosthesis shank ``p_shank`` is rigidly attached at the AP (the socket, where the load
    cell sits) and ``p_ankle`` is the powered prosthetic ankle (H19's model, :class:`TranstibialProsthesis`).

    Without the SEA the motor drives the ankle through a rigid gearbox: its reflected inertia and
    friction sit on the ankle joint (armature ``sea_inertia``, damping ``sea_damping``). With ``sea=True``
    they sit on the motor side of the springs (:mod:`prosthenv.sea`) and the ankle joint is bare."""
    p = prosthesis or TranstibialProsthesis()
    base = build_body(subject, Prosthesis())
    g = base.geometry
    deg = math.pi / 180.0
    m_th, l_th, c_th, r_th = subject.leg_segment("thigh")
    m_sh, l_sh, c_sh, r_sh = subject.leg_segment("shank")
    l_res = l_sh - p.l1
    if l_res < 0.05:
        raise ValueError(f"subject {subject.name}: shank {l_sh:.3f} m leaves a residual shank under 5 cm "
                         f"for a prosthesis of l1 = {p.l1} m")
    m_res = m_sh * l_res / l_sh
    keep = {b.name: b for b in base.bodies if b.name in ("torso", "l_thigh", "l_shank", "l_foot")}
    hip = base.body("r_thigh").joints
    knee = Joint("p_knee", "hinge", +1.0, (-5 * deg, 130 * deg))
    arm, damp = (0.0, 0.0) if sea else (p.sea_inertia, p.sea_damping)
    ankle = Joint("p_ankle", "hinge", -1.0, tuple(x * deg for x in p.ankle_range_deg), arm, damp)
    bodies = (
        keep["torso"], keep["l_thigh"], keep["l_shank"], keep["l_foot"],
        Body("r_thigh", "torso", (0.0, 0.0), m_th, (0.0, -c_th * l_th), m_th * r_th**2, hip, length=l_th),
        Body("r_shank", "r_thigh", (0.0, -l_th), m_res, (0.0, -0.5 * l_res), m_res * l_res**2 / 12.0, (knee,),
             length=l_res),
        Body("p_shank", "r_shank", (0.0, -l_res), p.shank_mass, (0.0, -p.shank_com_from_ap), p.shank_inertia, (),
             length=p.l1),
        Body("p_foot", "p_shank", (0.0, -p.l1), p.foot_mass, (0.0, -p.foot_com_from_ankle), p.foot_inertia, (ankle,),
             length=g["foot"]),
    )
    model = BodyModel(subject, p, bodies, dict(base.contact_points), ("p_shank", (0.0, 0.0)),
                      {**g, "residual": l_res, "l1": p.l1})
    assert tuple(model.joint_names) == JOINT_NAMES
    return model
