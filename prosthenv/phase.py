"""State-based gait phase: forward progression of the hip within each prosthesis domain.

Thesis eq. (3.27): ``τ_v(q) = (p_v(q) − p_{0,v}) / (p_{f,v} − p_{0,v})`` with ``p`` the forward hip
position. Per domain v ∈ {stance, swing} of the prosthesis, ``p_0`` is the hip position at the event
that opened the domain (prosthesis heel strike / toe-off). Instead of a linear map we use the
reference's own hip progression ``X(s)`` (:meth:`prosthenv.reference.GaitReference.phase_at`, the
kinematic walk of the reference pose), so that ``s`` advances at the rate the reference joint
trajectories imply: ``s = X⁻¹(X(s_0) + p − p_0)``, clipped to the domain and never decreasing.
Stance covers ``s ∈ [0, toe_off)``, swing ``[s_toe, 1]`` with ``s_toe ≤ toe_off`` the phase the stance had reached
at the toe-off event: the swing's progression map (from the reference's toe-off) is rescaled onto ``[s_toe, 1]``,

    s = s_toe + (1 − s_toe) (X⁻¹(X(toe_off) + p − p_0) − toe_off) / (1 − toe_off),

so a foot that leaves the ground early does not make the phase — and every reference indexed by it — jump to the
reference's toe-off posture (a snap to ``toe_off`` stepped the knee reference by up to 0.1 rad; results/STATUS.md
"Stop 36"). With ``s_toe = toe_off`` this is eq. (3.27)'s swing phase unchanged.

Events come from the prosthesis insole (vertical ground force) with hysteresis, so a controller that
only has the prosthesis's sensors sees the same domains: heel strike when the force rises above
``on_frac`` body weights once the swing has reached ``min_swing`` and lasted ``min_swing_time``
(a toe scuff early in the swing is not a heel strike) with the centre of pressure behind
``heel_strike_cop_max`` (a toe catching the ground is not a heel strike), toe-off when it falls below ``off_frac`` once
the stance has passed ``min_stance`` of the gait cycle.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

STANCE, SWING = 1, 0


@dataclass
class PhaseEstimator:
    """Tracks domain, gait phase s and heel-strike count. Parameters are fixed at construction."""

    phase_at: Callable[[float, float], float]
    toe_off: float
    weight: float
    on_frac: float = 0.05
    off_frac: float = 0.02
    min_stance: float = 0.45
    min_swing: float = 0.8
    dt: float = 0.005  # s, update period (the control period)
    min_swing_time: float = 0.25  # s since toe-off before a heel strike is accepted (scuff rejection)
    #: m, most anterior centre of pressure (from the insole's ankle moment, ``My / Fz``) accepted as
    #: a heel strike: a toe that catches the ground in late swing is a scuff, not a foot landing.
    heel_strike_cop_max: float = float("inf")

    def reset(self, s: float, hip_x: float, progression_since_start: float = 0.0) -> None:
        """Start at gait phase ``s`` with the hip at ``hip_x``."""
        self.domain = STANCE if s < self.toe_off else SWING
        self.s_start = 0.0 if self.domain == STANCE else self.toe_off
        self.s = s
        self.x0 = hip_x - progression_since_start
        self.heel_strikes = 0
        self.event = ""
        self._t_domain = float("inf")  # time in the current domain (unknown at the start: no lockout)
        self._s_toe = self.toe_off  # phase at the last toe-off (where the swing phase starts)

    def update(self, hip_x: float, foot_fz: float, foot_my: float = 0.0) -> str:
        """Advance with the current hip position and the prosthesis insole (vertical force, ankle
        moment — positive dorsiflexing, i.e. centre of pressure in front of the ankle).

        :return: the event of this update: ``"heel_strike"``, ``"toe_off"`` or ``""``.
        """
        self.event = ""
        self._t_domain += self.dt
        if (self.domain == SWING and self.s >= self.min_swing and self._t_domain >= self.min_swing_time
                and foot_fz > self.on_frac * self.weight and foot_my < self.heel_strike_cop_max * foot_fz):
            self.domain, self.x0, self.s_start, self.s = STANCE, hip_x, 0.0, 0.0
            self.heel_strikes += 1
            self.event = "heel_strike"
            self._t_domain = 0.0
        elif self.domain == STANCE and self.s >= self.min_stance and foot_fz < self.off_frac * self.weight:
            self._s_toe = min(self.s, self.toe_off)
            self.domain, self.x0, self.s_start, self.s = SWING, hip_x, self.toe_off, self._s_toe
            self.event = "toe_off"
            self._t_domain = 0.0
        s_new = self.phase_at(self.s_start, hip_x - self.x0)
        if self.domain == SWING:  # the reference's swing progression, rescaled onto [s_toe, 1] (module doc)
            a = self._s_toe
            s_new = a + (1.0 - a) * (s_new - self.toe_off) / (1.0 - self.toe_off)
        hi = self.toe_off if self.domain == STANCE else 1.0
        self.s = min(hi, max(self.s, s_new))
        return self.event
