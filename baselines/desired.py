"""Desired prosthesis joint trajectory at the device's phase estimate — shared by the model-based
tracking controllers (ID-CLF-QP outputs, the adaptive family of Azimi et al. 2019).

``q_d = q^d(s)`` from the device's own copy of the reference, ``q̇_d`` as in the observation (the device
computes it), ``q̈_d = q^d''(s) ṡ²`` with the phase rate ``ṡ`` from the phase estimate's own
increments (low-passed; nominal ``1/T`` after a jump, e.g. at heel strike).
"""

from __future__ import annotations

import numpy as np

from prosthenv.envs.observation import index
from prosthenv.reference import GaitReference


class DesiredJoints:
    """``(q_d, q̇_d, q̈_d)`` of (knee, ankle); call once per control step, :meth:`reset` per episode."""

    def __init__(self, reference: GaitReference, dt: float, mode: str = "prosthesis", smoothing: float = 0.2) -> None:
        self.reference, self.dt, self.smoothing = reference, dt, smoothing
        self._i = [index(n, mode) for n in ("phase", "knee_desired_velocity", "ankle_desired_velocity")]
        self.reset()

    def reset(self) -> None:
        self._s_prev: float | None = None
        self.s_dot = 1.0 / self.reference.stride_time

    def __call__(self, o: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = float(o[self._i[0]])
        r = self.reference.leg_at(s)
        ds = s - self._s_prev if self._s_prev is not None else -1.0
        rate = ds / self.dt if 0.0 <= ds < 0.05 else 1.0 / self.reference.stride_time
        self.s_dot += self.smoothing * (rate - self.s_dot)
        self._s_prev = s
        qd = r[1:3].copy()
        vd = np.array([o[self._i[1]], o[self._i[2]]])
        return qd, vd, r[7:9] * self.s_dot**2
