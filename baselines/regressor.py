"""The Slotine–Li regressor ``Y(q, q̇, v, v̇)`` of a prosthesis subsystem, linear in its inertial parameters.

Shared by the Azimi et al. 2019 laws (:mod:`prosthenv.baselines.adaptive`, A19 Remark 2) and by
Heidarzadeh et al.'s RMRAIC (:mod:`prosthenv.baselines.rmraic`, H19 eq. 18): one module, so that a change to
one law's gains does not touch the other family's code.

    Y(q, q̇, v, v̇) p = M(q) v̇ + C(q, q̇) v + g(q)                   (A19 Remark 2; Slotine & Li 1987)

Pinocchio's joint-torque regressor ``Y_R(q, q̇, q̈)`` (``τ = Y_R π`` for the 10 inertial parameters per body)
is linear in q̈ and quadratic in q̇. With Christoffel-symbol Coriolis terms ``C(q, q̇)v = [b(q̇ + v) − b(q̇ − v)] / 4``
for ``b(w) = C(q, w) w`` (symmetry of the Christoffel symbols),
``Y(q, q̇, v, v̇) = Y_R(q, 0, v̇) + [Y_R(q, q̇+v, 0) − Y_R(q, q̇−v, 0)] / 4`` (gravity sits in the first term
only). The parameters are those of the bodies the powered joints carry plus those joints' reflected motor
inertias (armature).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def true_parameters(model: pin.Model, joints: tuple[int, ...] = (4, 5)) -> np.ndarray:
    """Inertial parameters (Pinocchio order, 10 per body) of the bodies the powered ``joints`` carry,
    then those joints' reflected motor inertias (armature)."""
    first = min(joints)
    return np.concatenate([model.inertias[j].toDynamicParameters() for j in range(first, model.njoints)]
                          + [model.armature[[model.joints[j].idx_v for j in joints]]])


class SlotineLiRegressor:
    """``Y(q, q̇, v, v̇)`` rows of the powered ``joints`` (Pinocchio joint ids; default: knee and ankle of
    the transfemoral subsystem, 2 × 22) — columns as :func:`true_parameters`."""

    def __init__(self, model: pin.Model, joints: tuple[int, ...] = (4, 5)) -> None:
        self.model, self.data = model, model.createData()
        self._z = np.zeros(model.nv)
        self._rows = [model.joints[j].idx_v for j in joints]
        self._cols = slice(10 * (min(joints) - 1), 10 * (model.njoints - 1))

    def _reg(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        return pin.computeJointTorqueRegressor(self.model, self.data, q, v, a)[self._rows, self._cols]

    def __call__(self, q: np.ndarray, qd: np.ndarray, v: np.ndarray, vd: np.ndarray) -> np.ndarray:
        Y = self._reg(q, self._z, vd).copy()
        Y += 0.25 * (self._reg(q, qd + v, self._z) - self._reg(q, qd - v, self._z))
        return np.hstack([Y, np.diag(vd[self._rows])])
