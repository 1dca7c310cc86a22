"""Series-elastic ankle actuator of Heidarzadeh et al. 2019 (H19 Sec. 2.2, eqs. 4–10, Table V).

Drive chain: motor → gearbox (N) → bevel gears → slider → two series springs (extension K_E, flexion
K_F) acting on the foot with moment arm r. With ``θ_L = θ_m / N`` the load-side motor angle (eq. 5)
and φ the ankle angle, the spring moment on the ankle is (the series-spring term of eqs. 6–8)

    τ_s = K_s r² tan(θ_L − φ),   K_s = K_F if θ_L ≥ φ else K_E                    (eq. 7)

H19 neglects motor dynamics and uses the SEA only to compute motor torques after the fact; here it is
in the loop (the benchmark's option ``sea=True``): the action is the motor torque T_m and the
load-side motor inertia J (assumed, :class:`prosthenv.params.TranstibialProsthesis`) obeys

    J θ̈_L = η N T_m − τ_s − b θ̇_L                                               (eq. 4 with inertia)

integrated semi-implicitly at the physics rate. At rest this is H19's eq. 6 with τ_ankle = τ_s:
``T_m = τ_s / (η N)``.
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

    @staticmethod
    def motor_torque_h19(p: TranstibialProsthesis, tau_ankle: float, theta_l: float, phi: float) -> float:
        """H19 eq. 6 as printed: ``T_m = (τ_ankle + K_s r² tan(θ_L − φ)) / (η N)`` (their reported quantity)."""
        d = theta_l - phi
        return (tau_ankle + p.sea_stiffness(d) * math.tan(d)) / (p.sea_efficiency * p.sea_ratio)
