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
"""

from __future__ import annotations

import math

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
