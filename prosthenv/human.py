"""The virtual human: a whole-body inverse-dynamics QP that drives the four human joints.

At ``human_hz`` (env kwarg, the control rate by default; torques held in between) the human solves one QP
(osqp, warm-started, fixed sparsity) for its joint torques τ_h (l_hip, l_knee, l_ankle, r_hip) and
the x–z ground forces f at the four heel/toe points:

    min  Σ_i w_i ‖A_i q̈ − b_i‖² + regularisation
    s.t. M q̈ + h = S_hᵀ τ_h + S_pᵀ τ_p + J_cᵀ f                (floating-base dynamics, thesis eq. 3.22)
         |f_x| ≤ μ f_z,  0 ≤ f_z  for supporting points;  f = 0 for the others
         |τ_h| ≤ τ_max                                       (human-plausible limits, params.py)

The dynamics are satisfied exactly by eliminating q̈ = M⁻¹(S_hᵀτ_h + J_cᵀf + S_pᵀτ_p − h) (MuJoCo's
factorised mass matrix), so the QP has 12 variables (scaled to τ_max and body weight) and a
constant constraint matrix.

Tasks (``A_i q̈ ≈ b_i``), all with PD feedback on the reference gait:
  * trunk pitch held at the reference lean (the torso is *unactuated*: only hip torques reach it);
  * supporting contact points do not accelerate (soft holonomic constraint, as in the thesis's
    ID-CLF-QP, eq. 3.30). A foot touching the ground in mid-swing (a scuff) is *not* support: it
    keeps being swung, its contact acts as a disturbance;
  * every human joint tracks the WBDS reference at the human's phase; the prosthesis-side swing hip
    tracks a *world-frame* thigh angle (SIMBICON, Yin et al. 2007) shifted by foot-placement
    feedback ``Δ = k_v (v_com − v_target)``; the sound swing foot follows the reference walk's heel
    path relative to the hip (shifted by ``k_x (v_com − v_target)``, Raibert-style) and its heel and
    toe heights relative to the *ground* plus a clearance margin; the prosthetic toe gets a
    clearance task that only the residual hip and the stance leg can serve;
  * footholds (:mod:`prosthenv.footholds`): each swing's natural landing — predicted from the reference
    walk's hip progression, the landing pose's forward kinematics and a learned bias — is moved off
    any stair edge or kerb; the sound heel is steered to the chosen foothold in late swing, and on
    stairs the residual hip steers the prosthetic heel to its foothold and lifts heel and toe over
    every nosing up to the landing;
  * every leg's reference is adapted to the step it is making (:class:`prosthenv.adaptation.TerrainContext`,
    set by the env: the ground from the foot's take-off to its planned landing) and to the ramp angle;
  * hip height along the reference walk while a foot supports (above the ground under the supporting
    feet, continued along the ramp angle / stair pitch);
  * forward COM speed at the target plus an integral correction of the stride-averaged speed error
    (a person keeps their mean speed): pushed by the sound leg, and more weakly by the residual hip
    while only the prosthesis supports. A second integral, of the stride-averaged speed *excess*,
    lengthens both legs' foot placement (``HumanConfig.fp_ki``): that is how a walker too fast
    for its target brakes (Raibert-style placement with integral action).

Phase: the human keeps its own gait phase (:meth:`VirtualHuman.advance_phase`): by default
driven by hip progression through the reference's kinematic map (state-based, like the thesis's
eq. 3.27), bounded to 0.6–1.5 × the target cadence, and entrained to the prosthesis heel strikes and
toe-offs it feels through the socket.

What the human knows: its own body and the device's inertia (the full model), the ground contacts
it feels, the prosthesis heel-strike/toe-off events, and the prosthesis torque it *feels* through
the socket — the torque the device applied during the previous control period (documented
"feeling the device" input, one control period of latency). It never reads the prosthesis policy.
No external forces, welds or kinematic playback.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import mujoco
import numpy as np

from prosthenv.adaptation import TerrainContext
from prosthenv.footholds import foothold_shift
from prosthenv.params import CONTACT_RADIUS, TranstibialProsthesis, human_torque_limits
from prosthenv.qp import OSQP_INFTY, DenseQP
from prosthenv.reference import GaitReference
from prosthenv.sim import WalkerSim

NQ = 9
NF = 8
HUMAN_DOF = np.array([3, 4, 5, 6])  # l_hip, l_knee, l_ankle, r_hip (transfemoral)
PROS_DOF = np.array([7, 8])
TT_HUMAN_DOF = np.array([3, 4, 5, 6, 7])  # transtibial: the amputee's own knee (p_knee) too
TT_PROS_DOF = np.array([8])
#: osqp settings of the human's QP (on top of :data:`prosthenv.qp.DEFAULT_SETTINGS`).
QP_SETTINGS: dict = {}
# Human joints (l_hip, l_knee, l_ankle, r_hip[, r_knee]) in the concatenated [left leg_at, right leg_at] rows.
_I_Q, _I_DQ, _I_D2Q = np.array([0, 1, 2, 9, 10]), np.array([3, 4, 5, 12, 13]), np.array([6, 7, 8, 15, 16])


@dataclass(frozen=True)
class HumanConfig:
    """Gains and weights of the virtual human (one source of truth; all dimensionless or SI).

    ``speed_gain``, ``w_height``, ``w_speed_pros``, ``stance_kp``, ``w_torso``, ``w_swing`` and ``contact_kd``
    were chosen by a random search on training seeds (``scripts/tune_human.py``, stop 19; before: 6.0,
    5.0, 2.0, 100, 50, 5.0, 20) and checked on held-out seeds (``results/STATUS.md``, "Stop 19")."""

    torso_kp: float = 200.0  # 1/s²
    torso_kd: float = 30.0  # 1/s
    swing_kp: float = 300.0
    swing_kd: float = 35.0
    stance_kp: float = 115.0
    stance_kd: float = 20.0
    w_torso: float = 54.0
    w_swing: float = 5.8
    w_stance: float = 0.2
    # Transtibial: weight of the amputee's own prosthesis-side knee task in stance. A soft task lets the
    # balance tasks win (S1, pd, seeds 0–4 × 20 strides: 0.02 → 0/5 falls, 1.03 m/s; 0.05 → 0/5, 0.93 m/s;
    # 0.2 (the sound leg's weight) → 3/5 falls; 1.0 → 4/5; 3.0 → 5/5).
    w_stance_tt_knee: float = 0.02
    w_contact: float = 500.0
    w_speed: float = 20.0
    w_speed_pros: float = 3.0  # the same task while only the prosthesis supports (residual hip drive)
    w_height: float = 3.4
    height_kp: float = 100.0
    height_kd: float = 20.0
    speed_gain: float = 3.0  # 1/s, COM forward-velocity task
    speed_ki: float = 0.5  # 1/s, integral gain on the stride-averaged speed error
    #: m/s, bounds of the integral correction (wider bounds made the speed loop oscillate: measured).
    speed_bias_range: tuple[float, float] = (-0.1, 0.1)
    #: 1/s, integral gain of the foot-placement speed bias: the stride-averaged speed excess is
    #: integrated into the velocity error that foot placement acts on (``fp_kv``, ``fp_kx``), so a
    #: walker that is too fast takes longer steps until its mean speed is back (stop 20). Why foot
    #: placement: in single stance the COM task cannot brake a body ahead of its foot (the centre
    #: of pressure stays on the foot), and the speed-task integral above, even at ±0.5 m/s, left
    #: `pd` S2 at +10 % and `idclfqp-sensor` at +40 % (measured).
    fp_ki: float = 0.25
    #: m/s, bounds of the foot-placement speed bias. It only brakes: a walker slower than the
    #: target is not hurried into shorter steps (symmetric bounds, ±0.6 at ``fp_ki`` 0.5, made `pd-mode`
    #: on +3° fall 4/4 on training seeds; 0.5 with (0, 0.6) fell 14 times on the held-out battery
    #: against 8; results/STATUS.md, "Stop 20").
    fp_bias_range: tuple[float, float] = (0.0, 0.3)
    #: Fraction of the target speed the stride-averaged speed may exceed before the placement bias
    #: grows (it settles there; a walker within the band is left alone). Added after the first full
    #: suite without it: marginal walkers a few per cent over the target (`rsac`, `adc` on S1) fell
    #: more (rsac 0.2 → 1.0). With it, held-out seeds: 4 falls against 8 without the integral.
    fp_speed_tolerance: float = 0.05
    contact_kd: float = 18.5  # 1/s, damping of residual contact-point velocity
    fp_kv: float = 0.25  # rad per (m/s) of COM velocity error (prosthesis-side thigh angle)
    fp_kx: float = 0.25  # m per (m/s) of COM velocity error (sound-side landing point)
    w_foot: float = 20.0  # sound-side swing heel task
    foot_kp: float = 300.0
    foot_kd: float = 35.0
    w_pros_toe: float = 10.0
    heel_clearance: float = 0.03  # m, extra heel height mid-swing above the reference
    fp_max: float = 0.35  # rad, bound on the foot-placement shift
    #: m, bound on the foothold shift of a landing (prosthenv.footholds: no foot across an edge).
    foothold_max: float = 0.2
    #: m per rad: heel landing shift per rad of prosthesis-side thigh offset ramped in over the swing
    #: (measured: S1, `pd`, flat, ±0.1 rad → +0.072 / −0.079 m).
    thigh_reach: float = 0.75
    #: Fraction of each landing's prediction error (actual − predicted heel x) the human learns.
    land_learn: float = 0.3
    #: m, how far ahead of a swing point the human looks for ground to clear (not past the landing).
    clearance_lookahead: float = 0.45
    mu: float = 0.8  # friction coefficient the human assumes
    w_reg_tau: float = 1e-5
    w_reg_f: float = 1e-6
    w_reg_qdd: float = 1e-4
    # Swing clearance margin the human adds to its *own* swing leg (not to the prosthesis
    # reference): peak extra flexion [rad] of hip / knee / ankle (dorsiflexion) mid-swing.
    clearance: tuple[float, float, float] = (0.08, 0.15, 0.08)
    # Leg phases (after toe-off + first, before second) in which ground contact is a scuff, not support.
    swing_guard: tuple[float, float] = (0.03, 0.85)
    # Phase entrainment: fraction of the phase error at a prosthesis heel strike removed per second.
    entrain_rate: float = 4.0
    entrain_toe_off: bool = True  # also entrain to the prosthesis toe-off (felt as the foot unloads)
    #: "time": internal clock at the target cadence; "progression": ṡ = ẋ_hip / X'(s) (state-based),
    #: bounded to [min_rate, max_rate] × the target cadence.
    clock: str = "progression"
    min_rate: float = 0.6
    max_rate: float = 1.5


def parse_human_config(value: "HumanConfig | dict | None") -> "HumanConfig | None":
    """The env's ``human_config`` kwarg: None (defaults), a :class:`HumanConfig`, or a dict of
    overrides of the defaults (JSON-friendly, e.g. ``{"fp_kv": 0.4}`` from ``--env-kwargs``; lists
    become tuples). Unknown keys are an error that lists the allowed ones."""
    if value is None or isinstance(value, HumanConfig):
        return value
    if not isinstance(value, dict):
        raise TypeError(f"human_config must be a HumanConfig, a dict of overrides or None, got {type(value).__name__}")
    allowed = {f.name for f in fields(HumanConfig)}
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise ValueError(f"unknown human_config keys {unknown}; allowed: {sorted(allowed)}")
    return replace(HumanConfig(), **{k: tuple(v) if isinstance(v, list) else v for k, v in value.items()})


class VirtualHuman:
    """Per-episode state (warm start, felt torque) + fixed configuration. Reset with :meth:`reset`."""

    def __init__(self, sim: WalkerSim, reference: GaitReference, config: HumanConfig | None = None) -> None:
        self.sim = sim
        self.ref = reference
        self.cfg = config or HumanConfig()
        #: Transtibial amputee: the human also drives the prosthesis-side knee (its own knee).
        self.transtibial = isinstance(sim.body_model.prosthesis, TranstibialProsthesis)
        self.human_dof = TT_HUMAN_DOF if self.transtibial else HUMAN_DOF
        self.pros_dof = TT_PROS_DOF if self.transtibial else PROS_DOF
        self.nu = len(self.human_dof)
        self.nx = self.nu + NF  # QP variables: human torques and contact forces (q̈ is eliminated)
        lim = human_torque_limits(sim.body_model.subject)
        self.tau_max = np.append(lim, lim[1]) if self.transtibial else lim
        self.speed = reference.speed
        g = sim.body_model.geometry
        self.foot_length = float(g["toe_x"] - g["heel_x"])  # heel to toe contact point [m]
        self._kin = mujoco.MjData(sim.model)  # scratch data for the landing-pose kinematics
        self._reach_cache: dict = {}
        #: The ground the human sees (a :class:`prosthenv.terrain.Terrain`; None = flat) and the
        #: terrain context (:class:`prosthenv.adaptation.TerrainContext`), set by the env every step.
        self.terrain = None
        self.context = TerrainContext()
        self.reset()

    def reset(self, s: float = 0.0) -> None:
        """Start a new episode at gait phase s (re-creates the QP so episodes are reproducible)."""
        self._build_qp()
        self.phase = s
        self._phase_error = 0.0
        self.mean_speed = self.speed  # low-passed forward speed (time constant: one stride)
        self.speed_bias = 0.0  # integral correction of the speed the human commands itself
        self.placement_bias = 0.0  # integral correction of the velocity error foot placement acts on
        self.felt_prosthesis_torque = np.zeros(len(self.pros_dof))
        self.last_tau = np.zeros(self.nu)
        self.qp_failures = 0
        #: Planned landing heel x [m, world] of the current swing, sound / prosthesis side (None in stance).
        self.foothold: list[float | None] = [None, None]
        #: Learned error of the landing prediction [m], sound / prosthesis side (the human knows its gait).
        self._land_bias = [0.0, 0.0]

    # -- QP structure ------------------------------------------------------------------------
    def _build_qp(self) -> None:
        """Reduced QP over ``x = (τ_h, f)``: q̈ is eliminated through the dynamics,
        ``q̈(x) = M⁻¹ (B x + c)`` with ``B = [S_hᵀ  J_cᵀ]`` and ``c = S_pᵀ τ_p − h`` (thesis eq. 3.22
        holds exactly). Constraints (constant matrix): 8 friction-cone rows, then bounds on x."""
        mu = self.cfg.mu
        NU, NX = self.nu, self.nx
        self._m = 8 + NX
        A = np.zeros((self._m, NX))
        for k in range(4):
            A[2 * k, NU + 2 * k:NU + 2 * k + 2] = (1.0, -mu)
            A[2 * k + 1, NU + 2 * k:NU + 2 * k + 2] = (-1.0, -mu)
        A[8:, :] = np.eye(NX)
        self._l, self._u = np.zeros(self._m), np.zeros(self._m)
        self._l[:8], self._u[:8] = -OSQP_INFTY, 0.0
        # Variables are solved in scaled units x = D x̃ (torques in τ_max, forces in body weights):
        # osqp's Ruiz scaling is fixed at setup, so without this the changing P is badly conditioned.
        self._D = np.concatenate([self.tau_max, np.full(NF, self.sim.weight)])
        self._l[8:8 + NU], self._u[8:8 + NU] = -1.0, 1.0
        self._qp = DenseQP(np.triu(np.ones((NX, NX))) + np.eye(NX), A, self._l.copy(), self._u.copy(),
                           A_mask=A != 0.0, **QP_SETTINGS)
        c = self.cfg
        self._reg = 2.0 * np.concatenate([np.full(NU, c.w_reg_tau), np.full(NF, c.w_reg_f)])
        self._diag = np.diag_indices(NX)
        self._tasks = _TaskStack(NQ)
        self._Jc = np.zeros((8, NQ))
        self._fmax = 4.0  # body weights (scaled units)
        self._DD = np.outer(self._D, self._D)
        self._rhs = np.zeros((NX + 1, NQ))  # rows: columns of B, then c (for mj_solveM)
        self._rhs[np.arange(NU), self.human_dof] = 1.0
        self._sol = np.zeros((NX + 1, NQ))

    # -- phase -------------------------------------------------------------------------------
    def advance_phase(self, dt: float, prosthesis_heel_strike: bool, prosthesis_toe_off: bool = False) -> float:
        """The human's own gait phase, entrained to the prosthesis events it feels through the socket
        — heel strike (phase 0) and toe-off (phase ``toe_off``, the foot unloading): a fraction
        ``entrain_rate`` of the phase error is removed per second; it never runs backwards. Its rate
        is set by ``HumanConfig.clock``: hip progression through the reference's map ``X(s)``
        (default) or the target cadence ``1/T``."""
        if prosthesis_heel_strike:
            f = self.phase % 1.0
            self._phase_error = (1.0 - f) if f > 0.5 else -f
        elif prosthesis_toe_off and self.cfg.entrain_toe_off:
            self._phase_error = self.ref.toe_off - self.phase % 1.0
        corr = self.cfg.entrain_rate * self._phase_error * dt
        self._phase_error -= corr
        nominal = 1.0 / self.ref.stride_time
        if self.cfg.clock == "progression":
            rate = max(self.sim.qvel[0], 0.0) / self.ref.hip(self.phase)[2]
            rate = min(max(rate, self.cfg.min_rate * nominal), self.cfg.max_rate * nominal)
        else:
            rate = nominal
        self.phase += max(rate * dt + corr, 0.2 * nominal * dt)
        # Average-speed regulation (integral action): a person keeps their *mean* speed, so the
        # commanded stance speed is biased by the integrated error of the stride-averaged speed.
        a = min(dt / self.ref.stride_time, 1.0)
        self.mean_speed += a * (self.sim.qvel[0] - self.mean_speed)
        lo, hi = self.cfg.speed_bias_range
        self.speed_bias = min(max(self.speed_bias + self.cfg.speed_ki * (self.speed - self.mean_speed) * dt, lo), hi)
        lo, hi = self.cfg.fp_bias_range
        excess = self.mean_speed - (1.0 + self.cfg.fp_speed_tolerance) * self.speed
        self.placement_bias = min(max(self.placement_bias + self.cfg.fp_ki * excess * dt, lo), hi)
        return self.phase % 1.0

    def _placement_error(self, v_com: float) -> float:
        """Velocity error both legs' foot placement acts on [m/s]: COM speed over the target, plus the
        braking bias (:attr:`HumanConfig.fp_ki`; SIMBICON-style placement, results/STATUS.md "Stop 20")."""
        return v_com - self.speed + self.placement_bias

    def _swing_heel_task(self, T: "_TaskStack", jac, pts: np.ndarray, s: float, s_dot: float, v_com: float) -> None:
        """Sound-side swing: the heel follows the reference walk's heel path relative to the hip in x
        (plus the foot-placement shift, ramped in over the swing) and relative to the *ground* in z
        (plus a clearance bump), so an early touchdown from a low hip cannot happen."""
        cfg, sim, to = self.cfg, self.sim, self.ref.toe_off
        u = self._swing_progress(s + 0.5)
        x_rel, h, dx_rel, dh = self.ref.sound_heel(s)
        fp = min(max(cfg.fp_kx * self._placement_error(v_com), -0.15), 0.15)
        # Foothold: the natural landing (reference-walk progression to the sound heel strike at
        # s = 0.5, plus the foot-placement shift) moved off any edge (prosthenv.footholds).
        # The chosen foothold is kept in world coordinates (self.foothold[0]) and, in late swing, the
        # heel is steered to it (not only shifted relative to the hip: the landing phase drifts).
        land, plan = self._plan_foothold(0, s, 0.5 if s < 0.8 else 1.5, fp)
        shift = (fp + plan) * u
        b = _smoothstep((u - 0.4) / 0.4) if plan != 0.0 else 0.0  # weight of the world-fixed foothold
        bump = cfg.heel_clearance * math.sin(math.pi * u)
        dbump = cfg.heel_clearance * math.pi * math.cos(math.pi * u) * s_dot / (1.0 - to)
        q, v = sim.qpos, sim.qvel
        J, jdqd = jac[0]
        pv = J @ v
        x_t = (1.0 - b) * (q[0] + x_rel + shift) + b * land
        ax = cfg.foot_kp * (x_t - pts[0, 0]) + cfg.foot_kd * ((1.0 - b) * (v[0] + dx_rel * s_dot) - pv[0]) - jdqd[0]
        g = self._ground_ahead(pts[0, 0], land)
        az = cfg.foot_kp * (CONTACT_RADIUS + h + bump + g - pts[0, 1]) + cfg.foot_kd * (dh * s_dot + dbump - pv[1]) - jdqd[1]
        T.add(J[0], ax, cfg.w_foot)
        T.add(J[1], az, cfg.w_foot)
        self._height_task(T, jac, pts, 1, *self.ref.sound_toe(s), u, s_dot, cfg.w_foot, land + self.foot_length)

    def _prosthesis_swing_tasks(self, T: "_TaskStack", jac, pts: np.ndarray, s: float, s_dot: float,
                                alpha_ref: float, dalpha_ref: float, ddalpha_ref: float, fp: float) -> None:
        """Prosthesis-side swing — only the residual hip (and the stance leg) can serve these: the swing
        thigh's world angle ``alpha = hip − pitch`` (SIMBICON; ``alpha_ref`` includes the foot-placement
        shift ``fp``), the prosthetic toe's clearance, and the foothold of the prosthetic foot — its
        natural landing at its heel strike (s = 1) moved off any edge by turning the thigh
        (``thigh_reach`` m per rad) and, on stairs, steered to in late swing."""
        cfg, ref, q, v = self.cfg, self.ref, self.sim.qpos, self.sim.qvel
        u_p = self._swing_progress(s)
        land, plan = self._plan_foothold(1, s if s > 0.3 else s + 1.0, 1.0, cfg.thigh_reach * fp)
        # On a stairs step the prosthetic foot — lifted by the hip alone — clears all ground up to its
        # landing from the start of the swing, heel as well as toe.
        stairs = self.context.steps[1][0].startswith("stairs")
        ahead = math.inf if stairs else None
        self._height_task(T, jac, pts, 3, *ref.sound_toe(s + 0.5), u_p, s_dot, cfg.w_pros_toe, land + self.foot_length,
                          self._ground_ahead(pts[3, 0], land + self.foot_length, ahead))
        g_heel = self._ground_ahead(pts[2, 0], land, ahead)
        if stairs and g_heel > self._ground_under([pts[2, 0]]) + 0.02:
            _, hh, _, dhh = ref.sound_heel(s + 0.5)
            self._height_task(T, jac, pts, 2, hh, dhh, u_p, s_dot, cfg.w_pros_toe, land, g_heel)
        alpha_ref = alpha_ref + plan / cfg.thigh_reach * u_p
        b = ddalpha_ref + cfg.swing_kp * (alpha_ref - (q[6] - q[2])) + cfg.swing_kd * (dalpha_ref - (v[6] - v[2]))
        T.add_dof(6, b, cfg.w_swing, minus=2)
        if plan != 0.0 or stairs:
            # Late swing onto a chosen foothold: the hip steers the prosthetic heel to it, arriving at
            # rest (swing-leg retraction), so it neither lands short nor slides on.
            wb = cfg.w_foot * _smoothstep((u_p - 0.5) / 0.3)
            if wb > 0.0:
                J, jdqd = jac[2]
                ax = cfg.foot_kp * (land - pts[2, 0]) - cfg.foot_kd * (J[0] @ v) - jdqd[0]
                T.add(J[0], ax, wb)

    def _plan_foothold(self, leg: int, s_from: float, s_land: float, placement: float) -> tuple[float, float]:
        """Foothold of ``leg`` (0 sound, 1 prosthesis), kept in world coordinates in ``self.foothold``:
        the natural landing — the hip now, plus the reference walk's hip progression from phase
        ``s_from`` to the leg's heel strike at ``s_land``, the landing pose's reach, the foot-placement
        shift ``placement`` [m] and the learned bias — moved off any edge (:mod:`prosthenv.footholds`;
        the plan of this swing so far is preferred). Returns (heel landing x, shift from the natural)."""
        land = float(self.sim.qpos[0] + self.ref.progression(s_from, s_land) + self._reach(leg) + placement
                     + self._land_bias[leg])  # a Python float: it is used in many scalar lookups
        prev = None if self.foothold[leg] is None else self.foothold[leg] - land
        plan = foothold_shift(self.terrain, land, self.foot_length, self.cfg.foothold_max, prev)
        self.foothold[leg] = land + plan
        return land + plan, plan

    def _height_task(self, T: "_TaskStack", jac, pts: np.ndarray, k: int, h: float, dh: float, u: float,
                     s_dot: float, w: float, land: float, g: float | None = None) -> None:
        """Contact point ``k`` at height ``h`` (d/ds ``dh``) above the ground ahead (or ``g``) + clearance."""
        cfg = self.cfg
        bump = cfg.heel_clearance * math.sin(math.pi * u)
        J, jdqd = jac[k]
        zv = J[1] @ self.sim.qvel
        g = self._ground_ahead(pts[k, 0], land) if g is None else g
        acc = cfg.foot_kp * (CONTACT_RADIUS + h + bump + g - pts[k, 1]) + cfg.foot_kd * (dh * s_dot - zv) - jdqd[1]
        T.add(J[1], acc, w)

    def _ground_ahead(self, x: float, land: float, lookahead: float | None = None) -> float:
        """Ground height a swing point at ``x`` must clear: the highest ground from just behind it to
        ``lookahead`` ahead (default ``clearance_lookahead``), but not past its landing point ``land``
        — the human sees the ground."""
        if self.terrain is None or self.terrain.flat:
            return 0.0
        ahead = self.cfg.clearance_lookahead if lookahead is None else lookahead
        x = float(x)
        return self.terrain.ground_max(x - 0.03, max(min(x + ahead, land), x) + 0.03)

    def _ground_under(self, xs) -> float:
        """Mean ground height under the points ``xs`` (supporting feet)."""
        if self.terrain is None or self.terrain.flat:
            return 0.0
        return sum(self.terrain.height_at(float(x)) for x in xs) / len(xs)

    def _reach(self, leg: int) -> float:
        """Heel x relative to the hip at the heel strike of ``leg`` (0 sound, 1 prosthesis) in the
        reference pose adapted to the current terrain context (forward kinematics; cached)."""
        c = self.context
        key = (leg, c.steps, round(c.alpha, 2), round(c.pitch, 2))
        r = self._reach_cache.get(key)
        if r is None:
            # Computed for the key's rounded angles, so a cached value does not depend on which
            # context first filled it (episodes stay independent of the ones before them).
            c = TerrainContext(c.steps, key[2], key[3])
            s = 0.5 if leg == 0 else 0.0  # prosthesis phase at that leg's heel strike
            d, ref = self._kin, self.ref
            d.qpos[:] = 0.0
            beta = c.lean()
            d.qpos[2] = ref.torso_lean + beta
            d.qpos[3:9] = np.concatenate([ref.leg_at(s + 0.5)[0:3] + c.offsets(0, s + 0.5),
                                          ref.leg_at(s)[0:3] + c.offsets(1, s)])
            d.qpos[[3, 6]] += beta
            mujoco.mj_kinematics(self.sim.model, d)
            r = self._reach_cache[key] = float(d.geom_xpos[self.sim.contact_geoms[2 * leg], 0])
        return r

    def _landed(self, leg: int, heel_x: float) -> None:
        """A swing of ``leg`` (0 sound, 1 prosthesis) ended with the heel at ``heel_x``: learn the error
        of the planned landing and clear the plan."""
        err = heel_x - self.foothold[leg] if self.foothold[leg] is not None else math.inf
        if abs(err) < 0.3:  # a landing of this plan (not a scuff, a stumble or the episode start)
            self._land_bias[leg] = min(max(self._land_bias[leg] + self.cfg.land_learn * err, -0.2), 0.2)
        self.foothold[leg] = None

    def _mid_swing(self, s_leg: float) -> bool:
        """Is a leg at gait phase ``s_leg`` between its push-off and its expected touchdown window?"""
        return self.ref.toe_off + self.cfg.swing_guard[0] < s_leg < self.cfg.swing_guard[1]

    def _swing_progress(self, s_leg: float) -> float:
        """Fraction of its swing a leg at gait phase ``s_leg`` has done: 0 until toe-off, 1 at the end."""
        to = self.ref.toe_off
        return min(max((s_leg % 1.0 - to) / (1.0 - to), 0.0), 1.0)

    def _clearance(self, s_leg: float) -> np.ndarray:
        u = self._swing_progress(s_leg)
        if u <= 0.0:
            return np.zeros(3)
        return np.asarray(self.cfg.clearance) * np.sin(np.pi * u ** 0.6) ** 2

    # -- control -----------------------------------------------------------------------------
    def torques(self, contacts) -> np.ndarray:
        """Human joint torques for the current state (call after ``sim.begin_step`` and
        :meth:`advance_phase`)."""
        sim, cfg, ref = self.sim, self.cfg, self.ref
        q, v = sim.qpos, sim.qvel
        s = self.phase % 1.0
        s_dot = 1.0 / ref.stride_time
        both = np.concatenate([ref.leg_at(s + 0.5), ref.leg_at(s)])  # left leg, right leg: [q, q', q''] each
        nr = 2 if self.transtibial else 1  # right-leg joints the human drives (hip[, knee])
        NU, NX = self.nu, self.nx
        boost = np.concatenate([self._clearance(s + 0.5), self._clearance(s)[:nr]])
        h = sim.data.qfrc_bias

        # Reference joint targets at the phase (angles, velocities, accelerations), adapted to the
        # terrain ahead (prosthenv.adaptation; zero on level ground).
        ctx = self.context
        q_ref = both[_I_Q[:NU]] + boost
        lean = ref.torso_lean
        if not ctx.level:
            beta = ctx.lean()
            lean = lean + beta
            q_ref = q_ref + np.concatenate([ctx.offsets(0, s + 0.5), ctx.offsets(1, s)[:nr]])
            q_ref[[0, 3]] += beta
        qd_ref = both[_I_DQ[:NU]] * s_dot
        qdd_ref = both[_I_D2Q[:NU]] * (s_dot * s_dot)
        T = self._tasks
        T.clear()

        # Trunk pitch (the torso is unactuated: only the hips and the feet reach it).
        T.add_dof(2, cfg.torso_kp * (lean - q[2]) - cfg.torso_kd * v[2], cfg.w_torso)

        # Support = touching *and* not in mid-swing: a swing foot that scuffs the ground is still
        # swung (its contact is treated as a disturbance, f = 0 in the QP), not adopted as stance.
        active = contacts.active.copy()
        if self._mid_swing((s + 0.5) % 1.0):
            active[:2] = False
        if self._mid_swing(s):
            active[2:] = False
        left_contact = bool(active[0] or active[1])
        pros_contact = bool(active[2] or active[3])
        Jcom = sim.com_jacobian()
        com_v = Jcom @ v
        jac = sim.point_jacobians()  # (J, J̇q̇) of every contact point, once
        pts = sim.contact_point_pos()

        # Foot placement: shift of the swing thigh's world angle (SIMBICON / Raibert).
        fp = min(max(cfg.fp_kv * self._placement_error(com_v[0]), -cfg.fp_max), cfg.fp_max)

        # Sound leg (dofs 3, 4, 5; reference index dof - 3).
        if left_contact:
            self._landed(0, pts[0, 0])
            for dof in (3, 4, 5):
                i = dof - 3
                T.add_dof(dof, qdd_ref[i] + cfg.stance_kp * (q_ref[i] - q[dof]) + cfg.stance_kd * (qd_ref[i] - v[dof]),
                          cfg.w_stance)
        else:  # swing: hip via the Cartesian heel task, knee and ankle by joint tracking
            self._swing_heel_task(T, jac, pts, s, s_dot, com_v[0])
            for dof in (4, 5):
                i = dof - 3
                T.add_dof(dof, qdd_ref[i] + cfg.swing_kp * (q_ref[i] - q[dof]) + cfg.swing_kd * (qd_ref[i] - v[dof]),
                          cfg.w_swing)
        # Residual hip (dof 6).
        if pros_contact:
            self._landed(1, pts[2, 0])
            T.add_dof(6, qdd_ref[3] + cfg.stance_kp * (q_ref[3] - q[6]) + cfg.stance_kd * (qd_ref[3] - v[6]),
                      cfg.w_stance)
        else:
            self._prosthesis_swing_tasks(T, jac, pts, s, s_dot, q_ref[3] - lean + fp, qd_ref[3], qdd_ref[3], fp)
        if self.transtibial:  # the amputee's own knee on the prosthesis side (dof 7, reference index 4),
            # with the sound leg's gains per domain (swing gains in stance too: 4/5 pd episodes fell, measured)
            kp, kd, w = ((cfg.stance_kp, cfg.stance_kd, cfg.w_stance_tt_knee) if pros_contact
                         else (cfg.swing_kp, cfg.swing_kd, cfg.w_swing))
            T.add_dof(7, qdd_ref[4] + kp * (q_ref[4] - q[7]) + kd * (qd_ref[4] - v[7]), w)

        # Contact points: no acceleration (soft holonomic constraint), residual velocity damped.
        Jc_all = self._Jc
        for k in range(4):
            J, jdqd = jac[k]
            Jc_all[2 * k:2 * k + 2] = J
            if active[k]:
                pv = J @ v
                T.add(J[0], -jdqd[0] - cfg.contact_kd * pv[0], cfg.w_contact)
                T.add(J[1], -jdqd[1] - cfg.contact_kd * pv[1], cfg.w_contact)

        # Hip height along the reference's kinematic hip trajectory while any foot supports.
        if left_contact or pros_contact:
            # Relative to the ground under the supporting feet, continued along the perceived ground
            # angle to below the hip (on a ramp the hip rises/falls with x through the stance).
            sup = [pts[k, 0] for k in range(4) if active[k]] or [q[0]]
            z_ref = ref.hip(s)[1] + self._ground_under(sup) + math.tan(ctx.alpha + ctx.pitch) * (q[0] - float(np.mean(sup)))
            T.add_dof(1, cfg.height_kp * (z_ref - q[1]) - cfg.height_kd * v[1], cfg.w_height)

        # Forward COM speed (integrally corrected command): sound-leg push, or residual-hip drive.
        w_speed = cfg.w_speed if left_contact else (cfg.w_speed_pros if pros_contact else 0.0)
        if w_speed > 0.0:
            T.add(Jcom[0], cfg.speed_gain * (self.speed + self.speed_bias - com_v[0]), w_speed)

        # Eliminate q̈: G = M⁻¹B, g0 = M⁻¹c via MuJoCo's factorised mass matrix (current after
        # mj_step1), then the tasks on q̈ become tasks on x = (τ_h, f).
        rhs = self._rhs
        rhs[NU:NX] = Jc_all
        rhs[NX] = -h
        rhs[NX, self.pros_dof] += self.felt_prosthesis_torque
        mujoco.mj_solveM(sim.model, sim.data, self._sol, rhs)
        G = self._sol[:NX].T  # (9, 12)
        g0 = self._sol[NX]
        Rq, bq, wq = T.rows()
        R = Rq @ G
        RW = R * wq[:, None]
        P = 2.0 * (R.T @ RW) + (2.0 * cfg.w_reg_qdd) * (G.T @ G)
        qv = -2.0 * (RW.T @ (bq - Rq @ g0)) + (2.0 * cfg.w_reg_qdd) * (G.T @ g0)
        P[self._diag] += self._reg
        P *= self._DD  # scaled variables
        qv *= self._D

        l, u = self._l, self._u
        for k in range(4):
            j = 8 + NU + 2 * k
            if active[k]:
                l[j], u[j] = -self._fmax, self._fmax
                l[j + 1], u[j + 1] = 0.0, self._fmax
            else:
                l[j:j + 2] = 0.0
                u[j:j + 2] = 0.0
        x, ok = self._qp.solve(P, qv, l, u)
        x = x * self._D
        # ok: solved, solved inaccurate or max-iterations (the last ADMM iterate is a usable,
        # slightly inexact answer); anything else (infeasible, non-finite) keeps the previous torques.
        if not ok or not np.all(np.isfinite(x[:NU])):
            self.qp_failures += 1
            tau = self.last_tau
        else:
            tau = np.clip(x[:NU], -self.tau_max, self.tau_max)
        self.last_tau = tau
        return tau


def _smoothstep(x: float) -> float:
    """3x² − 2x³ on [0, 1], clamped."""
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


class _TaskStack:
    """Weighted least-squares task rows ``w ‖a·q̈ − b‖²`` on the generalised accelerations, preallocated."""

    def __init__(self, n: int, max_rows: int = 32) -> None:
        self.R = np.zeros((max_rows, n))
        self.b = np.zeros(max_rows)
        self.w = np.zeros(max_rows)
        self.n = 0

    def clear(self) -> None:
        self.R[:self.n] = 0.0
        self.n = 0

    def add(self, row_q: np.ndarray, b: float, w: float) -> None:
        """A task on the generalised accelerations: ``row_q · q̈ ≈ b``."""
        i = self.n
        self.R[i, :len(row_q)] = row_q
        self.b[i], self.w[i] = b, w
        self.n = i + 1

    def add_dof(self, dof: int, b: float, w: float, minus: int | None = None) -> None:
        """``q̈[dof] (− q̈[minus]) ≈ b``."""
        i = self.n
        self.R[i, dof] = 1.0
        if minus is not None:
            self.R[i, minus] = -1.0
        self.b[i], self.w[i] = b, w
        self.n = i + 1

    def rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R, b, w) of the stacked tasks (views)."""
        n = self.n
        return self.R[:n], self.b[:n], self.w[:n]
