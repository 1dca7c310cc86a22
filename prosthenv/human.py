"""The virtual human: a whole-body inverse-dynamics QP that drives the four human joints.

Every control step the human solves one QP (osqp, warm-started, fixed sparsity) over
``x = (q̈ ∈ R⁹, τ_h ∈ R⁴, f ∈ R⁸)`` — generalised accelerations, the human's joint torques (l_hip,
l_knee, l_ankle, r_hip) and the x–z ground forces at the four heel/toe points:

    min  Σ_i w_i ‖A_i x − b_i‖² + regularisation
    s.t. M q̈ + h = S_hᵀ τ_h + S_pᵀ τ_p + J_cᵀ f                (floating-base dynamics, thesis eq. 3.22)
         |f_x| ≤ μ f_z,  0 ≤ f_z  for touching points;  f = 0 for the others
         |τ_h| ≤ τ_max                                       (human-plausible limits, params.py)

Tasks (``A_i x ≈ b_i``), all with PD feedback on the reference gait:
  * trunk pitch held at the reference lean (the torso is *unactuated*: only hip torques reach it);
  * contact points that touch the ground do not accelerate (soft holonomic constraint, as in the
    thesis's ID-CLF-QP, eq. 3.30);
  * every human joint tracks the WBDS reference at the current phase; the swing leg's hip tracks a
    *world-frame* thigh angle (SIMBICON, Yin et al. 2007) shifted by foot-placement feedback
    ``Δ = k_v (v_com − v_target) + k_d (x_com − x_com,ref)`` (Raibert / SIMBICON style), so a push or
    a speed error is caught by the next step;
  * while the sound foot is on the ground, a forward-velocity task on the COM (the human pushes with
    the sound ankle and leg to walk at the target speed).

Phase: the human keeps its own gait phase (:meth:`VirtualHuman.advance_phase`): by default
driven by hip progression through the reference's kinematic map (state-based, like the thesis's
eq. 3.27), bounded to 0.6–1.5 × the target cadence, and entrained to the prosthesis heel strikes.
The sound-side swing foot is controlled in Cartesian space relative to the *ground* (heel and toe
heights of the reference walk plus a clearance margin), so hip-height errors do not cause early
touchdowns; the prosthetic toe gets a soft clearance task that only the residual hip can serve.

What the human knows: its own body and the device's inertia (the full model), the ground contacts
it feels, and the prosthesis torque it *feels* through the socket — the torque the device applied
during the previous control period (documented "feeling the device" input, one control period of
latency). It never reads the prosthesis policy. No external forces, welds or kinematic playback.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

from prosthenv.params import CONTACT_RADIUS, human_torque_limits
from prosthenv.reference import GaitReference
from prosthenv.sim import WalkerSim

NQ = 9
NU = 4
NF = 8
NX = NQ + NU + NF
HUMAN_DOF = np.array([3, 4, 5, 6])  # l_hip, l_knee, l_ankle, r_hip
PROS_DOF = np.array([7, 8])


@dataclass(frozen=True)
class HumanConfig:
    """Gains and weights of the virtual human (one source of truth; all dimensionless or SI)."""

    torso_kp: float = 200.0  # 1/s²
    torso_kd: float = 30.0  # 1/s
    swing_kp: float = 300.0
    swing_kd: float = 35.0
    stance_kp: float = 100.0
    stance_kd: float = 20.0
    w_torso: float = 50.0
    w_swing: float = 5.0
    w_stance: float = 0.2
    w_contact: float = 500.0
    w_speed: float = 20.0
    w_speed_pros: float = 2.0  # the same task while only the prosthesis supports (residual hip drive)
    w_height: float = 5.0
    height_kp: float = 100.0
    height_kd: float = 20.0
    speed_gain: float = 6.0  # 1/s, COM forward-velocity task
    speed_ki: float = 0.5  # 1/s, integral gain on the stride-averaged speed error
    speed_bias_max: float = 0.1  # m/s, bound on the integral correction
    fp_integral: bool = False  # foot placement also uses the integrally corrected speed
    contact_kd: float = 20.0  # 1/s, damping of residual contact-point velocity
    fp_kv: float = 0.25  # rad per (m/s) of COM velocity error (prosthesis-side thigh angle)
    fp_kx: float = 0.25  # m per (m/s) of COM velocity error (sound-side landing point)
    w_foot: float = 20.0  # sound-side swing heel task
    foot_kp: float = 300.0
    foot_kd: float = 35.0
    w_pros_toe: float = 10.0
    heel_clearance: float = 0.03  # m, extra heel height mid-swing above the reference
    fp_max: float = 0.35  # rad, bound on the foot-placement shift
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
    entrain_sound: bool = False  # also entrain to the sound foot's own heel strikes
    entrain_toe_off: bool = True  # also entrain to the prosthesis toe-off (felt as the foot unloads)
    #: "time": internal clock at the target cadence; "progression": ṡ = ẋ_hip / X'(s) (state-based),
    #: bounded to [min_rate, max_rate] × the target cadence.
    clock: str = "progression"
    min_rate: float = 0.6
    max_rate: float = 1.5


class VirtualHuman:
    """Per-episode state (warm start, felt torque) + fixed configuration. Reset with :meth:`reset`."""

    def __init__(self, sim: WalkerSim, reference: GaitReference, config: HumanConfig | None = None) -> None:
        self.sim = sim
        self.ref = reference
        self.cfg = config or HumanConfig()
        self.tau_max = human_torque_limits(sim.body_model.subject)
        self.speed = reference.speed
        self.reset()

    def reset(self, s: float = 0.0) -> None:
        """Start a new episode at gait phase s (re-creates the QP so episodes are reproducible)."""
        self._build_qp()
        self.phase = s
        self._phase_error = 0.0
        self._left_down = True
        self.mean_speed = self.speed  # low-passed forward speed (time constant: one stride)
        self.speed_bias = 0.0  # integral correction of the speed the human commands itself
        self.felt_prosthesis_torque = np.zeros(2)
        self.last_tau = np.zeros(NU)
        self.fp_shift = 0.0
        self.qp_failures = 0

    # -- QP structure ------------------------------------------------------------------------
    def _build_qp(self) -> None:
        # Constraint rows: 9 dynamics, 8 friction (2 per point), NX bounds.
        self._m = NQ + 8 + NX
        A = np.zeros((self._m, NX))
        A[:NQ, :NQ] = 1.0  # M
        A[:NQ, NQ:NQ + NU][HUMAN_DOF, np.arange(NU)] = 1.0  # -S_h^T
        A[:NQ, NQ + NU:] = 1.0  # -J_c^T
        for k in range(4):
            A[NQ + 2 * k, NQ + NU + 2 * k:NQ + NU + 2 * k + 2] = 1.0
            A[NQ + 2 * k + 1, NQ + NU + 2 * k:NQ + NU + 2 * k + 2] = 1.0
        A[NQ + 8:, :] = np.eye(NX)
        self._A_pattern = sp.csc_matrix(A)
        self._A_rows, self._A_cols = self._pattern_indices(self._A_pattern)
        P = np.triu(np.ones((NX, NX)))
        self._P_pattern = sp.csc_matrix(P)
        self._P_rows, self._P_cols = self._pattern_indices(self._P_pattern)
        self._A = np.zeros((self._m, NX))
        self._A[NQ + 8:, :] = np.eye(NX)
        mu = self.cfg.mu
        for k in range(4):
            self._A[NQ + 2 * k, NQ + NU + 2 * k:NQ + NU + 2 * k + 2] = (1.0, -mu)
            self._A[NQ + 2 * k + 1, NQ + NU + 2 * k:NQ + NU + 2 * k + 2] = (-1.0, -mu)
        self._A[HUMAN_DOF, NQ + np.arange(NU)] = -1.0
        self.solver = osqp.OSQP()
        l, u = -np.ones(self._m), np.ones(self._m)
        self.solver.setup(P=sp.csc_matrix(P * 1.0 + np.eye(NX)), q=np.zeros(NX),
                          A=sp.csc_matrix(A), l=l, u=u, verbose=False, warm_starting=True,
                          polishing=False, eps_abs=1e-5, eps_rel=1e-5, max_iter=400,
                          adaptive_rho=True, adaptive_rho_interval=25, check_termination=10)
        # adaptive_rho_interval must be fixed: its default (0) is derived from measured setup *time*,
        # which would make trajectories depend on machine load.
        self._big = 1e6
        c = self.cfg
        self._reg = 2.0 * np.concatenate([np.full(NQ, c.w_reg_qdd), np.full(NU, c.w_reg_tau), np.full(NF, c.w_reg_f)])

    @staticmethod
    def _pattern_indices(M: sp.csc_matrix) -> tuple[np.ndarray, np.ndarray]:
        rows = M.indices.copy()
        cols = np.repeat(np.arange(M.shape[1]), np.diff(M.indptr))
        return rows, cols

    # -- phase -------------------------------------------------------------------------------
    def advance_phase(self, dt: float, prosthesis_heel_strike: bool, contacts=None,
                      prosthesis_toe_off: bool = False) -> float:
        """The human's own gait phase, entrained to the heel strikes it feels — the prosthesis's
        (phase 0) and its own sound foot's (phase 0.5, detected from ``contacts``): a fraction
        ``entrain_rate`` of the phase error is removed per second; it never runs backwards. Its rate
        is set by ``HumanConfig.clock``: hip progression through the reference's map ``X(s)``
        (default) or the target cadence ``1/T``."""
        left_down = bool(contacts is not None and (contacts.active[0] or contacts.active[1]))
        f_left = (self.phase + 0.5) % 1.0
        sound_heel_strike = (left_down and not self._left_down
                             and (f_left >= self.cfg.swing_guard[1] or f_left < 0.15))
        self._left_down = left_down
        if prosthesis_heel_strike:
            f = self.phase % 1.0
            self._phase_error = (1.0 - f) if f > 0.5 else -f
        elif prosthesis_toe_off and self.cfg.entrain_toe_off:
            self._phase_error = self.ref.toe_off - self.phase % 1.0
        elif sound_heel_strike and self.cfg.entrain_sound:
            self._phase_error = (1.0 - f_left) if f_left > 0.5 else -f_left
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
        lim = self.cfg.speed_bias_max
        self.speed_bias = min(max(self.speed_bias + self.cfg.speed_ki * (self.speed - self.mean_speed) * dt, -lim), lim)
        return self.phase % 1.0

    def _swing_heel_task(self, task, jac, s: float, s_dot: float, v_com: float) -> None:
        """Sound-side swing: the heel follows the reference walk's heel path relative to the hip in x
        (plus the foot-placement shift, ramped in over the swing) and relative to the *ground* in z
        (plus a clearance bump), so an early touchdown from a low hip cannot happen."""
        cfg, sim = self.cfg, self.sim
        u = ((s + 0.5) % 1.0 - self.ref.toe_off) / (1.0 - self.ref.toe_off)
        u = min(max(u, 0.0), 1.0)
        x_rel, h, dx_rel, dh = self.ref.sound_heel(s)
        shift = float(np.clip(cfg.fp_kx * (v_com - self._fp_speed()), -0.15, 0.15)) * u
        bump = cfg.heel_clearance * np.sin(np.pi * u)
        q, v = sim.qpos, sim.qvel
        J, jdqd = jac[0]
        p = sim.contact_point_pos()[0]
        pv = J @ v
        target = np.array([q[0] + x_rel + shift, CONTACT_RADIUS + h + bump])
        target_v = np.array([v[0] + dx_rel * s_dot, dh * s_dot + cfg.heel_clearance * np.pi * np.cos(np.pi * u) * s_dot / (1.0 - self.ref.toe_off)])
        acc = cfg.foot_kp * (target - p) + cfg.foot_kd * (target_v - pv) - jdqd
        for a in range(2):
            row = np.zeros(NX)
            row[:NQ] = J[a]
            task(row, acc[a], cfg.w_foot)
        self._toe_task(task, jac, 1, s, u, s_dot, cfg.w_foot)

    def _toe_task(self, task, jac, k: int, s_leg_ref: float, u: float, s_dot: float, w: float) -> None:
        """Toe of contact point ``k`` follows the reference toe height above the ground + clearance."""
        cfg, sim = self.cfg, self.sim
        h, dh = self.ref.sound_toe(s_leg_ref)
        bump = cfg.heel_clearance * np.sin(np.pi * u)
        J, jdqd = jac[k]
        z = sim.contact_point_pos()[k][1]
        zv = J[1] @ sim.qvel
        acc = cfg.foot_kp * (CONTACT_RADIUS + h + bump - z) + cfg.foot_kd * (dh * s_dot - zv) - jdqd[1]
        row = np.zeros(NX)
        row[:NQ] = J[1]
        task(row, acc, w)

    def _fp_speed(self) -> float:
        """Reference speed of the foot-placement law: the target, or the integrally corrected
        command when ``HumanConfig.fp_integral`` (a too-fast walker then steps further ahead)."""
        return self.speed + self.speed_bias if self.cfg.fp_integral else self.speed

    def _mid_swing(self, s_leg: float) -> bool:
        """Is a leg at gait phase ``s_leg`` between its push-off and its expected touchdown window?"""
        return self.ref.toe_off + self.cfg.swing_guard[0] < s_leg < self.cfg.swing_guard[1]

    def _clearance(self, s_leg: float) -> np.ndarray:
        u = (s_leg % 1.0 - self.ref.toe_off) / (1.0 - self.ref.toe_off)
        if u <= 0.0:
            return np.zeros(3)
        return np.asarray(self.cfg.clearance) * np.sin(np.pi * u ** 0.6) ** 2

    # -- control -----------------------------------------------------------------------------
    def torques(self, contacts) -> np.ndarray:
        """Human joint torques for the current state (call after ``sim.begin_step`` and
        :meth:`advance_phase`)."""
        sim, cfg = self.sim, self.cfg
        q, v = sim.qpos, sim.qvel
        s = self.phase % 1.0
        s_dot = 1.0 / self.ref.stride_time
        ref = self.ref.evaluate(s)
        boost = np.concatenate([self._clearance(s + 0.5), self._clearance(s)[:1]])
        M = sim.mass_matrix()
        h = sim.data.qfrc_bias
        active = contacts.active

        # Reference joint targets at the phase (angles, velocities, accelerations).
        q_ref = ref.q[:NU] + boost
        qd_ref = ref.dq_ds * s_dot
        qdd_ref = ref.d2q_ds2 * s_dot * s_dot

        rows: list[np.ndarray] = []
        targets: list[float] = []
        weights: list[float] = []

        def task(row: np.ndarray, b: float, w: float) -> None:
            rows.append(row)
            targets.append(b)
            weights.append(w)

        # Trunk pitch.
        e = np.zeros(NX)
        e[2] = 1.0
        task(e, cfg.torso_kp * (self.ref.torso_lean - q[2]) - cfg.torso_kd * v[2], cfg.w_torso)

        # Support = touching *and* not in mid-swing: a swing foot that scuffs the ground is still
        # swung (its contact is treated as a disturbance, f = 0 in the QP), not adopted as stance.
        swing_left = self._mid_swing((s + 0.5) % 1.0)
        swing_pros = self._mid_swing(s)
        support = active.copy()
        support[:2] &= not swing_left
        support[2:] &= not swing_pros
        active = support
        left_contact = bool(active[0] or active[1])
        pros_contact = bool(active[2] or active[3])
        Jcom = sim.com_jacobian()
        com_v = Jcom @ v
        jac = [sim.point_jacobian(k) for k in range(4)]  # (J, J̇q̇) of every contact point, once

        # Foot placement: shift of the swing thigh's world angle.
        fp = cfg.fp_kv * (com_v[0] - self._fp_speed())
        fp = float(np.clip(fp, -cfg.fp_max, cfg.fp_max))
        self.fp_shift = fp

        # Human joints per leg (dof indices in q; the reference index is dof - 3).
        legs = ((3, 4, 5), (6,))
        if not left_contact:
            self._swing_heel_task(task, jac, s, s_dot, com_v[0])
        if not pros_contact:  # clearance of the prosthetic toe: only the residual hip can help
            u = min(max((s - self.ref.toe_off) / (1.0 - self.ref.toe_off), 0.0), 1.0)
            self._toe_task(task, jac, 3, s + 0.5, u, s_dot, cfg.w_pros_toe)
        for dofs, in_contact in zip(legs, (left_contact, pros_contact)):
            for k, dof in enumerate(dofs):
                i = dof - 3
                if not in_contact and dof == 3:
                    continue  # sound swing hip: covered by the heel task
                if not in_contact and k == 0:
                    # Swing hip in world frame: thigh angle alpha = hip - pitch.
                    row = np.zeros(NX)
                    row[dof] = 1.0
                    row[2] = -1.0
                    alpha = q[dof] - q[2]
                    alpha_ref = q_ref[i] - self.ref.torso_lean + fp
                    b = qdd_ref[i] + cfg.swing_kp * (alpha_ref - alpha) + cfg.swing_kd * (qd_ref[i] - (v[dof] - v[2]))
                    task(row, b, cfg.w_swing)
                    continue
                kp, kd, w = ((cfg.swing_kp, cfg.swing_kd, cfg.w_swing) if not in_contact
                             else (cfg.stance_kp, cfg.stance_kd, cfg.w_stance))
                row = np.zeros(NX)
                row[dof] = 1.0
                task(row, qdd_ref[i] + kp * (q_ref[i] - q[dof]) + kd * (qd_ref[i] - v[dof]), w)

        # Contact points: no acceleration (soft), with damping of residual velocity.
        Jc_all = np.zeros((8, NQ))
        for k in range(4):
            J, jdqd = jac[k]
            Jc_all[2 * k:2 * k + 2] = J
            if active[k]:
                for a in range(2):
                    row = np.zeros(NX)
                    row[:NQ] = J[a]
                    task(row, -jdqd[a] - cfg.contact_kd * (J[a] @ v), cfg.w_contact)

        # Hip height along the reference's kinematic hip trajectory while any foot supports.
        if left_contact or pros_contact:
            _, z_ref, _ = self.ref.hip(s)
            row = np.zeros(NX)
            row[1] = 1.0
            task(row, cfg.height_kp * (z_ref - q[1]) - cfg.height_kd * v[1], cfg.w_height)

        # Forward speed of the COM while the sound leg can push.
        w_speed = cfg.w_speed if left_contact else (cfg.w_speed_pros if pros_contact else 0.0)
        if w_speed > 0.0:
            row = np.zeros(NX)
            row[:NQ] = Jcom[0]
            task(row, cfg.speed_gain * (self.speed + self.speed_bias - com_v[0]), w_speed)

        R = np.array(rows)
        W = np.array(weights)
        B = np.array(targets)
        RW = R * W[:, None]
        P = 2.0 * (R.T @ RW)
        qv = -2.0 * (RW.T @ B)
        P[np.diag_indices(NX)] += self._reg

        # Constraints.
        A = self._A
        A[:NQ, :NQ] = M
        A[:NQ, NQ + NU:] = -Jc_all.T
        l = np.empty(self._m)
        u = np.empty(self._m)
        rhs = -h.copy()
        rhs[PROS_DOF] += self.felt_prosthesis_torque
        l[:NQ] = rhs
        u[:NQ] = rhs
        l[NQ:NQ + 8] = -np.inf
        u[NQ:NQ + 8] = 0.0
        lb = np.full(NX, -self._big)
        ub = np.full(NX, self._big)
        lb[NQ:NQ + NU] = -self.tau_max
        ub[NQ:NQ + NU] = self.tau_max
        fmax = 4.0 * sim.weight
        for k in range(4):
            j = NQ + NU + 2 * k
            if active[k]:
                lb[j + 1], ub[j + 1] = 0.0, fmax
            else:
                lb[j:j + 2] = 0.0
                ub[j:j + 2] = 0.0
        l[NQ + 8:] = lb
        u[NQ + 8:] = ub

        self.solver.update(Px=P[self._P_rows, self._P_cols], Ax=A[self._A_rows, self._A_cols], q=qv, l=l, u=u)
        res = self.solver.solve(raise_error=False)
        # solved (1), solved inaccurate (2) or max-iterations (7): the last ADMM iterate is a usable,
        # slightly inexact answer; anything else (infeasible, non-finite) keeps the previous torques.
        if res.info.status_val not in (1, 2, 7) or not np.all(np.isfinite(res.x[NQ:NQ + NU])):
            self.qp_failures += 1
            tau = self.last_tau
        else:
            tau = np.clip(res.x[NQ:NQ + NU], -self.tau_max, self.tau_max)
        self.last_tau = tau
        return tau
