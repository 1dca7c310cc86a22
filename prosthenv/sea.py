"""Series-elastic ankle actuator of Heidarzadeh et al. 2019 (H19 Sec. 2.2, eqs. 4–10, Table V).

Drive chain: motor → gearbox (N) → bevel gears → slider → two series springs (extension K_E, flexion
K_F) acting on the foot with moment arm r. With ``θ_L = θ_m / N`` the load-side motor angle (eq. 5)
and φ the ankle angle, the spring moment on the ankle is (the series-spring term of eqs. 6–8)

    τ_s = K_s r² tan(θ_L − φ),   K_s = K_F if θ_L ≥ φ else K_E                    (eq. 7)

H19 neglects motor dynamics and uses the SEA only to compute motor torques after the fact; here it is
in the loop (the benchmark's option ``sea=True``): the action is the motor torque T_m and the
load-side motor inertia J (assumed, :class:`prosthenv.params.TranstibialProsthesis`) obeys

    J θ̈_L = η N T_m − τ_s − b θ̇_L                                               (eq. 4 with inertia)

integrated semi-implicitly at the physics rate. At rest the motor carries the spring moment,
``T_m = τ_s / (η N)``: a series spring cannot lower the static motor torque.

H19 itself did not put the SEA in the loop. It computed the motor torque after the fact (eqs. 8–10) with
θ_L estimated by "the spring moment about the ankle equals the ground–prosthesis moment during stance"
(Sec. 4.2), which :func:`h19_motor_torques` reproduces. Under that estimate the stance motor torque is
``(τ_ankle + τ_ext) / (η N)``, i.e. only what the foot's own dynamics leave of the ankle torque: the
"cut" of their Fig. 12 comes from the estimate, not from the springs (results/STATUS.md "Stop 33").

:class:`SpringTorqueLoop` is the device's own spring-torque loop (ours; H19 has none): with the env kwarg
``sea_command="torque"`` the action is the ankle (spring) torque τ* and this loop, run at the control rate
like an SEA prosthesis's firmware, turns it into the motor torque (results/STATUS.md "Stop 34", "Stop 35").
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from prosthenv.params import TranstibialProsthesis


class SeriesElasticActuator:
    """Motor state (θ_L, θ̇_L) and the spring law; :meth:`reset` to the ankle angle at episode start."""

    def __init__(self, p: TranstibialProsthesis) -> None:
        self.p = p
        self.theta, self.omega = 0.0, 0.0

    def reset(self, phi: float, omega: float = 0.0) -> None:
        self.theta, self.omega = float(phi), float(omega)

    def spring_torque(self, phi: float) -> float:
        """τ_s on the ankle [N·m] (eq. 7; + dorsiflexing)."""
        d = self.theta - phi
        return self.p.sea_stiffness(d) * math.tan(max(min(d, 1.2), -1.2))

    def step(self, motor_torque: float, phi: float, dt: float) -> float:
        """Advance the motor by ``dt`` under ``motor_torque`` [N·m]; return the spring torque applied
        over the step (computed at the start of the step)."""
        p = self.p
        tau_s = self.spring_torque(phi)
        acc = (p.sea_efficiency * p.sea_ratio * motor_torque - tau_s - p.sea_damping * self.omega) / p.sea_inertia
        self.omega += acc * dt
        self.theta += self.omega * dt
        return tau_s


def spring_deflection(p: TranstibialProsthesis, tau: float) -> float:
    """The deflection θ_L − φ [rad] at which the springs carry ``tau`` [N·m] (eq. 7 inverted; the deflection
    has τ's sign, so τ's sign picks the spring)."""
    return math.atan(tau / p.sea_stiffness(tau))


def damped_drive_command(p: TranstibialProsthesis, tau: float, phi_dot: float, omega: float, kd: float) -> float:
    """Motor torque [N·m] that drives the ankle with ``tau`` as a stiff drive would and damps the spring's
    deflection rate: ``T_m = (τ + k_d (φ̇ − θ̇_L)) / (η N)`` (eq. 6 at rest, plus the damping; ours)."""
    return (tau + kd * (phi_dot - omega)) / (p.sea_efficiency * p.sea_ratio)


class SpringTorqueLoop:
    """Spring-torque command τ* → motor torque T_m, designed on the sampled spring–motor model (ours).

    State: the deflection ``d = θ_L − φ`` and its rate ``r = θ̇_L − φ̇``. With the ankle angle φ a measured input
    (the foot on the ground), the load-side motor equation (``J θ̈_L = η N T_m − K_s d − b θ̇_L``, the module doc)
    is ``ḋ = r``, ``J ṙ = u − K_s d − b r − b φ̇ − J φ̈`` with ``u = η N T_m``. It is discretised exactly for the
    zero-order hold of one control period ``dt``, one model per spring (K_F r², K_E r²), and a discrete LQR with
    weights ``q K_s²`` on d (the torque error squared, q per (N·m)²), ``q_r`` on r and 1 on u gives the gain k.
    The reference is ``d* = atan(τ̄ / K_s)``, ``r* = ρ / K_s``, with K_s the spring of τ*'s sign (the one whose
    gain k is used), ρ the rate of τ* (a backward difference clipped to ±``rate_max``, low-passed with
    ``rate_smoothing`` per step) and τ̄ = τ* + ρ dt/2 (the middle of the hold):

        u = τ̄ + b (r* + φ̇) − k · (d − d*, r − r*),   T_m = u / (η N)

    φ̈ is left to the feedback. At rest T_m = τ*/(η N): a series spring does not lower the static motor torque.
    The weights (q = 0.3, q_r = 100) were chosen with ``scripts/sea_rendering_probe.py --direct-stance`` on
    training seeds: ``pushoff``'s springs rendered to 0.017 rad RMS in stance (results/STATUS.md "Stop 34").
    (Taking K_s of τ̄'s sign instead, which differs only near τ* = 0, made that probe fall 3 / 8 instead of 0 / 8.)

    That model needs the foot on the ground. A free foot (0.008 kg·m² against the motor's 0.1) makes the springs
    a 54–77 Hz mode, ``ω² = K_s (1/J + 1/I_foot)``, that a 200 Hz loop cannot shape. So while the foot is
    unloaded (``foot_load``, the insole's vertical force, under ``load_threshold``) the motor drives the foot as
    a stiff drive would — swing torques barely deflect the springs — with the deflection rate damped:

        T_m = (τ* + k_d,free (φ̇ − θ̇_L)) / (η N),   k_d,free = ``free_kd``

    Training seeds 100–109 × 20 strides, S1 flat (results/STATUS.md "Stop 35"): ``pushoff`` fell 4 / 10 with the
    LQR loop in swing too, 1 / 10 with this; ``pd`` 9 / 10 and 7 / 10.
    """

    def __init__(self, p: TranstibialProsthesis, dt: float, q: float = 0.3, qr: float = 100.0,
                 rate_max: float = 2000.0, rate_smoothing: float = 0.3, free_kd: float = 20.0,
                 load_threshold: float = 20.0) -> None:
        if not dt > 0.0:
            raise ValueError(f"SpringTorqueLoop needs a control period dt > 0, got {dt}")
        if not (q > 0.0 and qr >= 0.0 and rate_max >= 0.0 and 0.0 <= rate_smoothing <= 1.0):
            raise ValueError(f"SpringTorqueLoop needs q > 0, q_r >= 0, rate_max >= 0 and rate_smoothing in [0, 1]; "
                             f"got q {q}, q_r {qr}, rate_max {rate_max}, rate_smoothing {rate_smoothing}")
        self.p, self.dt = p, dt
        self.rate_max, self.rate_smoothing = rate_max, rate_smoothing
        self.free_kd, self.load_threshold = free_kd, load_threshold
        j, b = p.sea_inertia, p.sea_damping
        self.gains: dict[float, np.ndarray] = {}
        for sign in (1.0, -1.0):
            ks = p.sea_stiffness(sign)
            m = np.zeros((3, 3))
            m[:2, :2] = [[0.0, 1.0], [-ks / j, -b / j]]
            m[1, 2] = 1.0 / j
            e = expm(m * dt)
            a, bd = e[:2, :2], e[:2, 2:]
            pm = solve_discrete_are(a, bd, np.diag([q * ks**2, qr]), np.eye(1))
            self.gains[sign] = np.linalg.solve(np.eye(1) + bd.T @ pm @ bd, bd.T @ pm @ a).ravel()
        self.reset()

    def reset(self) -> None:
        self._tau: float | None = None
        self._rate = 0.0

    def __call__(self, tau: float, phi: float, phi_dot: float, theta: float, omega: float,
                 foot_load: float = math.inf) -> float:
        """Motor torque [N·m] for the spring-torque command ``tau`` at ankle state (φ, φ̇), load-side motor
        state (θ_L, θ̇_L) and the insole's vertical force ``foot_load`` [N] (default: loaded); not clipped."""
        p = self.p
        if foot_load < self.load_threshold:  # a free foot: stiff-drive command, spring mode damped
            self.reset()
            return damped_drive_command(p, tau, phi_dot, omega, self.free_kd)
        if self._tau is None:
            self._tau = tau
        rate = min(max((tau - self._tau) / self.dt, -self.rate_max), self.rate_max)
        self._rate += self.rate_smoothing * (rate - self._rate)
        self._tau = tau
        tau_mid = tau + 0.5 * self.dt * self._rate
        ks = p.sea_stiffness(tau)
        d_star, r_star = math.atan(tau_mid / ks), self._rate / ks
        k = self.gains[1.0 if tau >= 0.0 else -1.0]
        u = tau_mid + p.sea_damping * (r_star + phi_dot) - k[0] * (theta - phi - d_star) - k[1] * (omega - phi_dot - r_star)
        return u / (p.sea_efficiency * p.sea_ratio)


def h19_motor_torques(p: TranstibialProsthesis, tau_ankle: float, ground_moment: float,
                      loaded: bool) -> tuple[float, float]:
    """H19's after-the-fact motor torques ``(T_m^NSE, T_m)`` [N·m] of an ankle torque ``tau_ankle`` (eqs. 8–10).

    ``T_m^NSE = τ_ankle / (η N)`` (eq. 9, no series elasticity); ``T_m = T_m^NSE + T_SSE`` (eq. 10) with
    ``T_SSE = K_s r² tan(θ_L − φ) / (η N)`` (eq. 8) evaluated with H19's estimate of θ_L (Sec. 4.2): while the
    foot is ``loaded`` the spring moment equals the ground–prosthesis moment ``ground_moment`` (τ_ext, about
    the ankle, + dorsiflexing), so K_s (eq. 7) drops out; in swing the springs carry nothing.
    """
    en = p.sea_efficiency * p.sea_ratio
    t_nse = tau_ankle / en
    return t_nse, t_nse + (ground_moment / en if loaded else 0.0)
