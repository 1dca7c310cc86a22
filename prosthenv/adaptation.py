"""Terrain-appropriate gait references: documented adaptation rules applied to the level WBDS gait.

``offsets(mode, alpha, rise, s)`` returns the (hip, knee, ankle) angle offsets [rad] (flexion /
dorsiflexion positive, as everywhere in this package) that turn the level reference of a leg at
its gait phase ``s`` (0 = its heel strike) into the reference for the terrain mode. Both the
virtual human (its own legs) and the prosthesis reference (knee, ankle; the RMSE target and what
``pd-mode`` tracks) use this one function.

Rules (chosen; the sources give trends, not trajectories):

* **ramps** (``alpha`` = ground angle, + uphill): uphill the *shank-vertical* rule — thigh flexed
  by α, knee flexed by α, ankle dorsiflexed by α, so the shank keeps its level-walking orientation
  and the foot lies flat on the slope: at +8° this gives +8° hip and knee flexion at initial contact
  and +8° ankle dorsiflexion, the size of the changes McIntosh et al. (2006, J. Biomech. 39) and
  Lay et al. (2006) report for 8.5–10° inclines (hip +6…+10°, knee +6…+12°, ankle +5…+9°).
  Downhill the *rigid-leg* rule — the whole leg rotates by α (hip α, knee and ankle unchanged),
  foot flat on the slope; it misses the larger stance knee flexion the same studies report for
  descent (their +5…+12°), a known limitation.
* **stairs** (scaled by ``rise / 0.15 m``), from the mean 15 cm-stair kinematics of Riener et al.
  (2002, Gait Posture 15) and Protopapadaki et al. (2007): ascent — knee ≈ 55° more flexed at
  initial contact, extending through stance (offset decays to 0 by 40 % of the cycle), hip ≈ 45°
  more flexed at contact, and ≈ 35° more knee flexion mid-swing to clear the next step; descent —
  ≈ 45° more knee flexion in late stance (controlled lowering, 30–70 %), ≈ 30° more in swing, and
  ≈ 15° ankle plantarflexion at contact (toe-first landing).
* ``level`` (and rough ground): no offsets — a person on ±2 cm unevenness keeps the level gait and
  only adapts foot clearance (the human's swing-foot targets are relative to the ground ahead).
"""

from __future__ import annotations

import math

import numpy as np

TOE_OFF = 0.6  # nominal fraction of the cycle in stance, for the stair offsets' timing


def _bump(s: float, a: float, b: float) -> float:
    """Smooth bump on [a, b] (sin² window), 0 outside."""
    if not a < s < b:
        return 0.0
    return math.sin(math.pi * (s - a) / (b - a)) ** 2


def offsets(mode: str, alpha: float = 0.0, rise: float = 0.0, s: float = 0.0) -> np.ndarray:
    """(hip, knee, ankle) offsets [rad] at leg phase ``s`` ∈ [0, 1) for terrain ``mode``."""
    s = s % 1.0
    if mode in ("ramp_up", "ramp_down"):
        if alpha >= 0.0:
            return np.array([alpha, alpha, alpha])
        return np.array([alpha, 0.0, 0.0])
    r = rise / 0.15
    if mode == "stairs_up":
        early = max(1.0 - s / 0.4, 0.0) ** 2 if s < 0.4 else 0.0
        late = _bump(s, 0.8, 1.2) if s > 0.8 else 0.0  # pre-contact (wraps to the next cycle's start)
        swing = _bump(s, TOE_OFF, 0.95)
        return r * np.array([0.8 * max(early, late), 0.95 * max(early, late) + 0.6 * swing, 0.1 * early])
    if mode == "stairs_down":
        return r * np.array([0.3 * _bump(s, TOE_OFF, 1.0), 0.8 * _bump(s, 0.3, 0.72) + 0.5 * _bump(s, TOE_OFF, 1.0),
                             -0.25 * (_bump(s, 0.85, 1.15) if s > 0.85 else _bump(s, -0.15, 0.15))])
    return np.zeros(3)


def trunk_lean(mode: str, alpha: float = 0.0) -> float:
    """Extra forward trunk lean [rad] on a ramp: uphill the trunk leans forward by the ground angle,
    downhill back by half of it (Leroux et al. 2002, Gait Posture 15: trunk flexion grows with the
    incline and decreases on declines). Hip references change by the same amount (the thighs keep
    their world orientation)."""
    if mode in ("ramp_up", "ramp_down") or alpha != 0.0:
        return alpha if alpha >= 0.0 else 0.5 * alpha
    return 0.0


def velocity_offsets(mode: str, alpha: float, rise: float, s: float, s_dot: float, ds: float = 1e-3) -> np.ndarray:
    """Time derivative of :func:`offsets` at constant terrain (central difference in s, × ṡ)."""
    return (offsets(mode, alpha, rise, s + ds) - offsets(mode, alpha, rise, s - ds)) / (2 * ds) * s_dot
