"""Desired prosthesis joint trajectory at the device's phase estimate — shared by the model-based
tracking controllers (ID-CLF-QP outputs, the adaptive family of Azimi et al. 2019, RMRAIC's swing model).

``q_d = q^d(s)`` from the device's own copy of the reference, ``q̇_d`` as in the observation (the device
computes it), ``q̈_d = q^d''(s) ṡ²`` with the phase rate ``ṡ`` from the phase estimate's own
increments (low-passed). A step that is not a rate counts as the nominal ``1/T`` instead: the phase
wrapping at heel strike or running back, a step faster than :data:`MAX_PHASE_RATE`, and a stance/swing
switch (at toe-off the estimate jumps to the reference's toe-off phase, a Δs of about 0.05 in one control
period: counted as a rate it tripled ṡ and spiked q̈_d at swing start — at 1 kHz control it multiplied ṡ
by 10; results/STATUS.md "Stop 31" item 1 and "Stop 32").

``legacy_switch_rate=True`` keeps the estimate of stops ≤ 31 exactly: a step counts as a rate when
``0 ≤ Δs < 0.05`` per control period, switches included. The Azimi family was tuned with that swing-start
pulse and falls more without it (9 of 30 full-suite episodes instead of 4, STATUS "Stop 31"), so it keeps
it until it is re-tuned.
"""

from __future__ import annotations

import numpy as np

from prosthenv.envs.observation import index
from prosthenv.reference import GaitReference

#: Fastest phase rate counted as one [1/s]: 10 strides per second, ≈ 11 × the nominal 1/T (0.05 per
#: control period at 200 Hz, the per-step limit of the legacy estimate).
MAX_PHASE_RATE = 10.0
LEGACY_MAX_STEP = 0.05  # the legacy estimate's limit per control period (any control rate)


class DesiredJoints:
    """``(q_d, q̇_d, q̈_d)`` of (knee, ankle); call once per control step, :meth:`reset` per episode."""

    def __init__(self, reference: GaitReference, dt: float, mode: str = "prosthesis", smoothing: float = 0.2,
                 legacy_switch_rate: bool = False) -> None:
        self.reference, self.dt, self.smoothing = reference, dt, smoothing
        self.legacy_switch_rate = legacy_switch_rate
        self._i = [index(n, mode) for n in ("phase", "knee_desired_velocity", "ankle_desired_velocity", "domain")]
        self._max_step = LEGACY_MAX_STEP if legacy_switch_rate else MAX_PHASE_RATE * dt
        self.reset()

    def reset(self) -> None:
        self._s_prev: float | None = None
        self._domain_prev: float | None = None
        self.s_dot = 1.0 / self.reference.stride_time

    def __call__(self, o: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s, domain = float(o[self._i[0]]), float(o[self._i[3]])
        r = self.reference.leg_at(s)
        same = self._s_prev is not None and (self.legacy_switch_rate or domain == self._domain_prev)
        ds = s - self._s_prev if same else -1.0
        rate = ds / self.dt if 0.0 <= ds < self._max_step else 1.0 / self.reference.stride_time
        self.s_dot += self.smoothing * (rate - self.s_dot)
        self._s_prev, self._domain_prev = s, domain
        qd = r[1:3].copy()
        vd = np.array([o[self._i[1]], o[self._i[2]]])
        return qd, vd, r[7:9] * self.s_dot**2
