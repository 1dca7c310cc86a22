"""The prosthesis-subsystem ID-CLF-QP family (thesis eqs. 3.30, 6.33–6.34, 7.1–7.5, 8.1, 9.1).

One implementation, configured by what the controller knows about the forces on the prosthesis
(:class:`IDCLFQPConfig.variant`):

The variants differ in *stance* (as in the thesis's chapters 7–8, where the QP runs in stance and a
fixed-base feedback linearisation in swing). In swing every variant uses the same QP with the
socket held (x, z, pitch; its reaction is λ): with the measured socket wrench treated as known the
swing knee tracked badly (RMSE 0.23 rad, measured) because that wrench is not exogenous — the thigh
reacts instantly to the knee torque.

* ``nosensor`` — ground forces from holonomic constraints (the foot is held, wrench
  ``λ = (F_x, F_z, M_y)`` at the ankle), socket force taken as 0 (thesis "No Sensor").
* ``forceest`` — the residual-dynamics force estimate of eqs. 7.1–7.3,
  ``F̂_{k−1} = D_s (q̈_est − q̈_exp)`` with ``q̈_exp = D_s⁻¹(−H_s + B_s u_{k−1} + J_csᵀ λ̄_{k−1})``, averaged
  over a window of ``N`` steps, fed to the QP as a known force. Two ground models
  (:attr:`IDCLFQPConfig.estimate_ground`):

  - ``True`` (shipped): ``λ̄ = 0`` in eq. 7.1, so ``F̂`` is the whole external force on the prosthesis —
    socket *and* ground — and the stance QP solves only the horizontal ground force, as ``sensor`` does.
    It measures no force (the insole's load serves only as the stance switch, as for every variant).
    Our deviation from the thesis, because MuJoCo's foot
    rolls on its heel and toe: the thesis's flat-foot holonomic constraint mis-models the ground
    moment, and that, not the estimate, limits the literal form (measured: fed the *exact* load-cell
    wrench, the holonomic form tracks the knee no better than 0.048 rad at ε 0.03 and falls at
    ε 0.01; results/STATUS.md, "Stop 21").
  - ``False`` (the thesis's literal form): as ``nosensor`` plus ``F̂``, λ̄ the holonomic-constraint
    force that holds the foot still under ``u_{k−1}``; the QP compensates the fraction ``β``
    (``estimate_gain``) of the estimate.
* ``sensor`` — measured socket wrench (load cell) ``J_fsᵀ F_f`` plus insole vertical force and pitch
  moment; only the horizontal ground force ``λ_x`` is solved for (eq. 8.1 / 9.1).
* ``ess`` — ``sensor`` plus the estimate-to-state-stability term of chapter 6 in the CLF bound:
  ``L_F V + L_G V μ ≤ −(γ/ε) V − (1/ε̄) ‖L_G V J_y κ(q)‖² + ζ`` (κ evaluated at the current state
  instead of an offline bound κ̄).

QP (osqp, warm-started), decision variables ``Y = (q̈_s ∈ R⁵, u ∈ R², λ ∈ R³, ζ)``:

    min  ‖q̈_j − ν_pd‖² + w_c ‖J_c q̈_s + J̇_c q̇_s‖² + σ_u ‖u‖² + σ_λ ‖λ‖² + ρ ζ + σ_ζ ζ²
    s.t. D_s q̈_s + H_s = B_s u + J_cᵀ λ + F_known                    (subsystem dynamics, eq. 4.10)
         L_F V + L_G V (q̈_j − ÿ_d) ≤ −(λ_min(Q)/(ε λ_max(P))) V + ζ     (RES-CLF, eq. 3.30)
         |u| ≤ u_max,  ζ ≥ 0

Outputs ``y = q_j − q_j^d(s)`` (knee, ankle; relative degree 2), ``η = (y, ẏ)``; ``P`` solves the CARE
``FᵀP + PF − PGGᵀP + Q = 0`` of the double integrator, ``P_ε = I_ε P I_ε`` with
``I_ε = diag(I/ε, I)`` (eq. 5.8), ``V = ηᵀ P_ε η``; ``ν_pd = ÿ_d − K_p y − K_d ẏ`` (eq. 7.4, stable signs).

State estimate (what the device measures): socket pitch and pitch rate from the IMU, joint angles
and velocities from the encoders. The socket's linear position/velocity are not needed — the
dynamics are Galilean-invariant — and are set to zero; linear acceleration (force estimator only)
comes from the IMU's accelerometer. Desired outputs come from the device's own copy of the
reference gait at the estimated phase; desired velocities as in the observation, and the phase rate
for the feed-forward acceleration from the phase estimate's increments.
The controller's model is the prosthesis subsystem of :func:`prosthenv.model.pinocchio_model.prosthesis_model`
built from the env's body model. The thesis gives no numbers for ε, Q, gains or weights; ours are
in :class:`IDCLFQPConfig`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import pinocchio as pin
from scipy.linalg import solve_continuous_are

from prosthenv.baselines.desired import DesiredJoints
from prosthenv.envs.observation import index
from prosthenv.model.pinocchio_model import dynamics_terms, prosthesis_model
from prosthenv.params import GRAVITY
from prosthenv.qp import DenseQP
from prosthenv.reference import GaitReference

VARIANTS = ("nosensor", "forceest", "sensor", "ess")
#: ε per variant (one config object per controller; the thesis gives no ε). Swept with
#: ``scripts/idclfqp_sweep.py`` (S1 seeds 0–2 × 20 strides, knee / ankle RMSE): ``sensor`` 0.03 → 0.046 /
#: 0.084, 0.02 → 0.031 / 0.060, 0.015 → 0.023 / 0.054, 0.01 → 0.0135 / 0.041, and 0.007 / 0.005 fell within
#: 1–8 strides (K_d·dt = 2·dt/ε > 1 at the 200 Hz control rate): 0.01 is the smallest stable value, and
#: the full-order oracle (which uses the ``sensor`` config) also walks better with it. The other variants
#: were then swept for falls over seeds 0–4 × 100 strides on S1 and S2 (results/STATUS.md):
#: ``ess`` 0.01 fell on 1/5 S1 seeds, 0.012 on none (S1 and S2; 0.015: 4/5, 0.02: 5/5 on S1 — the walker
#: is chaotic there); ``nosensor`` 0.03 fell on 4/5 S2 seeds, 0.02 on none (S1 and S2; 0.01: 5/5 on S1,
#: 0.04 / 0.05: 5/5 on S2). ``forceest-holonomic`` (the thesis's literal ground model,
#: ``estimate_ground=False``) fell on S1 at every ε tried (0.02–0.05) with the whole estimate fed back and
#: keeps 0.03, where its ``estimate_gain`` 0.4 (below) makes it fall-free. The shipped ``forceest`` (the
#: whole external force estimated) runs at the ``sensor`` variant's ε: it knows as much
#: (results/STATUS.md, "Stop 21").
DEFAULT_EPS = {"nosensor": 0.02, "forceest": 0.01, "forceest-holonomic": 0.03, "sensor": 0.01, "ess": 0.012}
#: The control period [s] the :data:`DEFAULT_EPS` values were tuned at (200 Hz). On a slower loop a defaulted ε
#: grows with the env's period, ε ∝ Δt, which keeps K_d·Δt = 2Δt/ε — the discrete loop's margin — where it was
#: tuned. At the thesis's 166 Hz hardware rate (``TransfemoralWalkRealistic-v0``) the unscaled ``sensor``
#: ε = 0.01 (K_d·Δt = 1.2) fell on 2 of 3 S1 seeds within 0–1 strides, as did ``forceest``; scaled (0.012) both
#: walked 5 of 5 × 15 strides, with the preset's sensor noise and delays too (results/STATUS.md, "Stop 24").
#: On a faster loop ε stays at its tuned value (the continuous-time design, which a faster loop follows more
#: closely): scaled down as well, at 1 kHz the gains 1/ε², 2/ε were 25× / 5× the tuned ones and ``sensor`` fell
#: on S1 seed 0 in its first stride (results/STATUS.md, "Stop 33").
EPS_TUNED_DT = 1.0 / 200.0
NQ, NU, NL = 5, 2, 3
NY = NQ + NU + NL + 1  # + ζ


@dataclass(frozen=True)
class IDCLFQPConfig:
    """Everything the thesis leaves unspecified (one place)."""

    variant: str = "sensor"
    #: RES-CLF ε (rate ~ 1/ε); None → the variant's default in :data:`DEFAULT_EPS`.
    eps: float | None = None
    #: Scale ε up on a slower loop (:meth:`eps_at`); None → True for a defaulted ε, False for a given one.
    scale_eps: bool | None = None
    q_weights: tuple[float, float] = (1.0, 1.0)  # CARE Q = diag(q_y I, q_v I)
    kp: float | None = None  # ν_pd gains [1/s², 1/s]; default 1/ε², 2/ε (critically damped)
    kd: float | None = None
    w_contact: float = 30.0  # soft holonomic constraint weight (10: swing knee RMSE 0.11; 300: falls)
    sigma_u: float = 1e-5
    sigma_lambda: float = 1e-7
    rho: float = 100.0  # linear penalty on the CLF relaxation ζ
    sigma_zeta: float = 1e-2
    window: int = 1  # force-estimator averaging window N (thesis: 1 in simulation, 10/30 on hardware)
    #: ``forceest``'s ground model: True — the estimate is the whole external force (socket and ground,
    #: ``λ̄ = 0`` in eq. 7.1) and the stance QP solves only the horizontal ground force, as ``sensor``;
    #: False — the thesis's literal form, the foot held by holonomic constraints (module docstring).
    estimate_ground: bool = True
    #: Fraction β of the force estimate the QP compensates; None → 1 (the thesis: all of it) with
    #: ``estimate_ground``, else 0.4. In the holonomic form at β = 1 the estimate and the controller form
    #: a loop through the compliant foot contact that oscillates at ≈ 10 Hz in stance (knee-row residual
    #: ±50 N·m; observed without feeding it back it is a smooth ±20 N·m) and S1 falls on every seed.
    #: Averaging (N > 1, or a low-pass) adds delay and falls sooner; a gain below 1 damps the loop. S1 / S2
    #: falls of 5 × 100 strides (ε 0.03): β 0.6 → 2 / 0, 0.5 → 1 / –, 0.4 → 0 / 0 (results/STATUS.md).
    estimate_gain: float | None = None
    eps_bar: float = 50.0  # ESS ε̄
    stance_load: float = 0.05  # × BW of insole force that makes the foot a contact

    @property
    def measured_ground(self) -> bool:
        """The variant reads the load cell and the insole (eq. 8.1 / 9.1)."""
        return self.variant in ("sensor", "ess")

    @property
    def holonomic_ground(self) -> bool:
        """In stance the foot is held by holonomic constraints and the QP solves the whole ground wrench
        (``nosensor``, and ``forceest`` in the thesis's literal form); otherwise the vertical force and the
        moment are known (measured, or inside the force estimate) and only the horizontal force is solved."""
        return not (self.measured_ground or (self.variant == "forceest" and self.estimate_ground))

    def eps_at(self, dt: float) -> float:
        """ε at the control period ``dt`` [s]: ``eps · max(dt / EPS_TUNED_DT, 1)`` if :attr:`scale_eps`, else
        ``eps`` (see :data:`EPS_TUNED_DT`: scaled up on a loop slower than 200 Hz, never down)."""
        if dt <= 0.0:
            raise ValueError(f"control period must be > 0, got {dt}")
        return self.eps * max(dt / EPS_TUNED_DT, 1.0) if self.scale_eps else self.eps

    def __post_init__(self) -> None:
        if self.variant not in VARIANTS:
            raise ValueError(f"unknown ID-CLF-QP variant {self.variant!r}; allowed: {VARIANTS}")
        holonomic_estimate = self.variant == "forceest" and self.holonomic_ground
        if self.scale_eps is None:
            object.__setattr__(self, "scale_eps", self.eps is None)
        if self.eps is None:
            object.__setattr__(self, "eps", DEFAULT_EPS["forceest-holonomic" if holonomic_estimate else self.variant])
        if self.estimate_gain is None:
            object.__setattr__(self, "estimate_gain", 0.4 if holonomic_estimate else 1.0)
        if not 0.0 < self.eps < 1.0:
            raise ValueError(f"eps must be in (0, 1), got {self.eps}")
        if self.window < 1:
            raise ValueError(f"window must be >= 1, got {self.window}")
        if not 0.0 <= self.estimate_gain <= 1.0:
            raise ValueError(f"estimate_gain must be in [0, 1], got {self.estimate_gain}")


def res_clf(eps: float, q_weights: tuple[float, float]) -> tuple[np.ndarray, float]:
    """``(P_ε, γ)`` of the RES-CLF for two relative-degree-2 outputs (CARE, eq. 5.8)."""
    F = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 2)), np.zeros((2, 2))]])
    G = np.vstack([np.zeros((2, 2)), np.eye(2)])
    Q = np.diag([q_weights[0]] * 2 + [q_weights[1]] * 2)
    P = solve_continuous_are(F, G, Q, np.eye(2))
    I_eps = np.diag([1.0 / eps] * 2 + [1.0] * 2)
    gamma = float(np.min(np.linalg.eigvalsh(Q)) / np.max(np.linalg.eigvalsh(P)))
    return I_eps @ P @ I_eps, gamma


class OutputCLF:
    """Prosthesis outputs ``y = q_j − q_j^d(s)`` (knee, ankle), their RES-CLF terms and ``ν_pd`` — the
    part shared by the subsystem ID-CLF-QP and the full-order oracle.

    Desired joint trajectory from :class:`prosthenv.baselines.desired.DesiredJoints`."""

    F = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 2)), np.zeros((2, 2))]])

    def __init__(self, reference: GaitReference, dt: float, config: "IDCLFQPConfig", mode: str = "prosthesis") -> None:
        self.reference, self.dt = reference, dt
        self.eps = eps = config.eps_at(dt)  # the ε in effect at this control period (for diagnostics)
        self.P_eps, gamma = res_clf(eps, config.q_weights)
        self.rate = gamma / eps  # λ_min(Q) / (ε λ_max(P))
        self.kp = config.kp if config.kp is not None else 1.0 / eps**2
        self.kd = config.kd if config.kd is not None else 2.0 / eps
        self.desired = DesiredJoints(reference, dt, mode)

    def reset(self) -> None:
        self.desired.reset()

    def __call__(self, o: np.ndarray, qj: np.ndarray, vj: np.ndarray) -> tuple[float, float, np.ndarray, np.ndarray, np.ndarray]:
        """``(V, L_F V, L_G V, ν_pd, ÿ_d)`` at the current observation and joint state."""
        qd, vd, ydd_d = self.desired(o)
        y = qj - qd
        yd = vj - vd
        eta = np.concatenate([y, yd])
        Pe = self.P_eps
        V = float(eta @ Pe @ eta)
        LfV = float(eta @ (self.F.T @ Pe + Pe @ self.F) @ eta)
        LgV = 2.0 * (eta @ Pe)[2:]  # ∂V/∂ẏ · (G = [0; I])
        nu = ydd_d - self.kp * y - self.kd * yd
        return V, LfV, LgV, nu, ydd_d

    def diagnostics(self, V: float, zeta: float, qp: DenseQP) -> dict[str, float]:
        """What a CLF-QP policy reports after each step (``last_diagnostics``, see
        :mod:`prosthenv.metrics`): CLF value and rate, relaxation ζ, QP solve time."""
        return {"clf_value": V, "clf_rate": self.rate, "clf_relaxation": float(zeta),
                "solve_time_us": qp.solve_time_us}


class IDCLFQPPolicy:
    """Stateful policy (force-estimator history, warm start): :meth:`reset` every episode."""

    _SOCKET_HOLD = np.hstack([np.eye(3), np.zeros((3, 2))])  # swing: rows of J_c on the socket (x, z, pitch)

    def __init__(self, env: gym.Env, config: IDCLFQPConfig | None = None) -> None:
        self.config = c = config or IDCLFQPConfig()
        u = env.unwrapped
        self.model = prosthesis_model(u.controller_body_model)
        self.data = self.model.createData()
        self.foot = self.model.getFrameId("p_foot")
        self.reference = GaitReference(u.controller_body_model)  # the device's own copy of the reference
        self.dt = float(u.dt)
        mode = getattr(u, "obs_mode", "prosthesis")
        names = ("knee_angle", "ankle_angle", "knee_velocity", "ankle_velocity", "imu_pitch", "imu_pitch_rate",
                 "imu_acc_x", "imu_acc_z", "socket_fx", "socket_fz", "socket_my", "insole_fz", "insole_my",
                 "phase", "domain")
        self._i = {n: index(n, mode) for n in names}
        self.bw = float(u.controller_subject.mass) * GRAVITY
        self.u_max = np.asarray(env.action_space.high, dtype=float)
        self.outputs = OutputCLF(self.reference, self.dt, c, mode)
        self.B = np.zeros((NQ, NU))
        self.B[3, 0] = self.B[4, 1] = 1.0
        # Constraint rows: 5 dynamics, 1 CLF, NY bounds. Constant parts are set once here; predict()
        # fills D, −J_cᵀ, the CLF row and the state-dependent bounds.
        self._m = NQ + 1 + NY
        self._A = np.zeros((self._m, NY))
        self._A[:NQ, NQ:NQ + NU] = -self.B
        self._A[NQ, -1] = -1.0
        self._A[NQ + 1:, :] = np.eye(NY)
        self._l, self._u = np.zeros(self._m), np.zeros(self._m)
        self._l[NQ] = -1e30
        lb, ub = self._l[NQ + 1:], self._u[NQ + 1:]
        lb[:NQ], ub[:NQ] = -1e4, 1e4
        lb[NQ:NQ + NU], ub[NQ:NQ + NU] = -self.u_max, self.u_max
        lb[-1], ub[-1] = 0.0, 1e30
        # Constant cost: output tracking, regularisation, relaxation penalty.
        self._P0 = np.zeros((NY, NY))
        self._P0[3:5, 3:5] = 2.0 * np.eye(2)
        self._P0[NQ:NQ + NU, NQ:NQ + NU] = 2.0 * c.sigma_u * np.eye(NU)
        self._P0[NQ + NU:NQ + NU + NL, NQ + NU:NQ + NU + NL] = 2.0 * c.sigma_lambda * np.eye(NL)
        self._P0[-1, -1] = 2.0 * c.sigma_zeta
        self._P0[:NQ, :NQ] += 1e-8 * np.eye(NQ)
        self.reset()

    # -- episode state -------------------------------------------------------------------------
    def reset(self) -> None:
        self.qp = DenseQP(np.eye(NY), np.ones((self._m, NY)), self._l, self._u)
        self._prev: dict[str, np.ndarray] | None = None
        self._f_hist: deque[np.ndarray] = deque(maxlen=self.config.window)
        self.outputs.reset()
        self.qp_failures = 0

    # -- helpers -------------------------------------------------------------------------------
    def _state(self, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        i = self._i
        q = np.array([0.0, 0.0, o[i["imu_pitch"]], o[i["knee_angle"]], o[i["ankle_angle"]]])
        v = np.array([0.0, 0.0, o[i["imu_pitch_rate"]], o[i["knee_velocity"]], o[i["ankle_velocity"]]])
        return q, v

    @staticmethod
    def _rot(theta: float, x: float, z: float) -> tuple[float, float]:
        """Socket frame (x, z) → world, rotation by pitch θ about +y."""
        c, s = np.cos(theta), np.sin(theta)
        return c * x + s * z, -s * x + c * z

    def _socket_force(self, o: np.ndarray, theta: float) -> np.ndarray:
        """Generalised force of the load-cell wrench on the subsystem base (x, z, pitch)."""
        i = self._i
        fx, fz = self._rot(theta, o[i["socket_fx"]], o[i["socket_fz"]])
        f = np.zeros(NQ)
        f[:3] = (fx, fz, o[i["socket_my"]])
        return f

    def _foot_jacobian(self) -> tuple[np.ndarray, np.ndarray]:
        """(3×5 Jacobian of the foot frame at the ankle: x, z, pitch; its drift J̇q̇)."""
        m, d = self.model, self.data
        J = pin.getFrameJacobian(m, d, self.foot, pin.LOCAL_WORLD_ALIGNED)[[0, 2, 4]]
        a = pin.getFrameClassicalAcceleration(m, d, self.foot, pin.LOCAL_WORLD_ALIGNED)
        return J, np.array([a.linear[0], a.linear[2], a.angular[1]])

    # -- policy protocol -----------------------------------------------------------------------
    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        c, i, m, d = self.config, self._i, self.model, self.data
        o = np.asarray(observation, dtype=np.float64)
        q, v = self._state(o)
        D, H = dynamics_terms(m, d, q, v)
        stance = o[i["domain"]] > 0.5 and o[i["insole_fz"]] > c.stance_load * self.bw

        # Known generalised forces, contact Jacobian (rows of J_c used by λ), λ bounds.
        F_known = np.zeros(NQ)
        lam_lo, lam_hi = np.zeros(NL), np.zeros(NL)
        big = 20.0 * self.bw
        f_est = self._force_estimate(o, q, v) if c.variant == "forceest" else None  # history every step
        J_foot, Jd_foot = self._foot_jacobian() if stance else (None, None)
        if not stance:  # swing, every variant: the socket is held (x, z, pitch), its reaction is λ
            Jc, Jd = self._SOCKET_HOLD, np.zeros(NL)
            lam_lo[:], lam_hi[:] = -big, big
        else:  # stance: the foot's rows; what is known about the forces depends on the variant
            Jc, Jd = J_foot, Jd_foot
            if c.measured_ground:
                F_known += self._socket_force(o, q[2])
                # Insole: vertical force and ankle moment (dorsiflexing +) → world M_y = −My.
                F_known += Jc[1] * o[i["insole_fz"]] - Jc[2] * o[i["insole_my"]]
            if f_est is not None:  # socket force, and with estimate_ground the ground force, of the last step
                F_known += c.estimate_gain * f_est
            if c.holonomic_ground:
                lam_lo[:], lam_hi[:] = -big, big
            else:  # only the horizontal ground force (its change, for the estimate) is solved for
                lam_lo[0], lam_hi[0] = -big, big

        # Outputs and RES-CLF.
        V, LfV, LgV, nu, ydd_d = self.outputs(o, q[3:], v[3:])

        # Cost: the constant part plus output tracking and the soft holonomic constraint.
        P = self._P0.copy()
        qv = np.zeros(NY)
        qv[3:5] = -2.0 * nu
        qv[-1] = c.rho
        P[:NQ, :NQ] += 2.0 * c.w_contact * Jc.T @ Jc
        qv[:NQ] += 2.0 * c.w_contact * Jc.T @ Jd

        # Constraints: dynamics, CLF, bounds (constant parts set in __init__).
        A, l, u = self._A, self._l, self._u
        A[:NQ, :NQ] = D
        A[:NQ, NQ + NU:NQ + NU + NL] = -Jc.T
        l[:NQ] = u[:NQ] = F_known - H
        A[NQ, 3:5] = LgV
        bound = -LfV + float(LgV @ ydd_d) - self.outputs.rate * V
        if c.variant == "ess":
            bound -= self._ess_term(LgV, D, J_foot)
        u[NQ] = bound
        l[NQ + 1 + NQ + NU:NQ + 1 + NQ + NU + NL] = lam_lo
        u[NQ + 1 + NQ + NU:NQ + 1 + NQ + NU + NL] = lam_hi
        x, ok = self.qp.solve(P, qv, l, u, A=A)
        if not ok or not np.all(np.isfinite(x)):
            self.qp_failures += 1
            x = np.zeros(NY) if self._prev is None else self._prev["Y"]
        self.last_diagnostics = self.outputs.diagnostics(V, x[-1], self.qp)
        tau = np.clip(x[NQ:NQ + NU], -self.u_max, self.u_max)
        self._prev = {"Y": x.copy(), "v": v, "u": tau, "D": D, "H": H, "J_foot": J_foot, "Jd_foot": Jd_foot}
        return tau.astype(np.float32), state

    def _force_estimate(self, o: np.ndarray, q: np.ndarray, v_now: np.ndarray) -> np.ndarray:
        """Eqs. 7.1–7.3: residual of the previous step's expected acceleration, window-averaged.

        ``q̈_exp = D⁻¹(−H + B u_{k−1} + J_cᵀ λ̄)`` with ``λ̄`` the holonomic-constraint force that keeps the
        foot still under ``u_{k−1}`` (stance, holonomic ground model; none in swing, and ``λ̄ = 0`` with
        :attr:`IDCLFQPConfig.estimate_ground`: the residual is then socket plus ground force), all at the
        previous step's state; ``q̈_est``
        from finite differences of the encoder/gyro velocities and, for the socket's linear
        acceleration, the IMU accelerometer."""
        p = self._prev
        if p is not None:
            i = self._i
            qdd_est = (v_now - p["v"]) / self.dt
            ax, az = self._rot(q[2], o[i["imu_acc_x"]], o[i["imu_acc_z"]])
            qdd_est[0], qdd_est[1] = ax, az - GRAVITY  # specific force + gravity, world frame
            D, H, J, Jd = p["D"], p["H"], p["J_foot"], p["Jd_foot"]
            rhs = -H + self.B @ p["u"]
            if J is not None and self.config.holonomic_ground:
                Dinv_JT = np.linalg.solve(D, J.T)
                lam_bar = np.linalg.solve(J @ Dinv_JT, -Jd - J @ np.linalg.solve(D, rhs))
                rhs = rhs + J.T @ lam_bar
            self._f_hist.append(D @ qdd_est - rhs)
        if not self._f_hist:
            return np.zeros(NQ)
        return np.mean(self._f_hist, axis=0)

    def _ess_term(self, LgV: np.ndarray, D: np.ndarray, Jc: np.ndarray | None) -> float:
        """``(1/ε̄) ‖L_G V J_y κ(q)‖²`` with ``κ = D⁻¹(I − J_cᵀ(J_c D⁻¹ J_cᵀ)⁻¹ J_c D⁻¹)`` (eq. 6.34)."""
        Dinv = np.linalg.inv(D)
        kappa = Dinv
        if Jc is not None and np.any(Jc):
            S = Jc @ Dinv @ Jc.T
            kappa = Dinv @ (np.eye(NQ) - Jc.T @ np.linalg.solve(S, Jc @ Dinv))
        g = LgV @ kappa[3:5]
        return float(g @ g) / self.config.eps_bar
