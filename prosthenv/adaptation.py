"""Terrain-appropriate gait references: documented adaptation rules applied to the level WBDS gait.

``leg_offsets(own, other, alpha, s)`` (or :meth:`TerrainContext.offsets`) returns the (hip, knee,
ankle) angle offsets [rad] (flexion / dorsiflexion positive, as everywhere in this package) that turn
the level reference of a leg at its gait phase ``s`` (0 = its heel strike) into the reference for
the terrain. Both the virtual human (its own legs) and the prosthesis reference (knee, ankle; the
RMSE target and what ``pd-mode`` tracks) use this one function.

Rules (chosen; the sources give trends, not trajectories):

* **ramps** (``alpha`` = ground angle, + uphill): uphill the *shank-vertical* rule — thigh flexed
  by α, knee flexed by α, ankle dorsiflexed by α, so the shank keeps its level-walking orientation
  and the foot lies flat on the slope: at +8° this gives +8° hip and knee flexion at initial contact
  and +8° ankle dorsiflexion, the size of the changes McIntosh et al. (2006, J. Biomech. 39) and
  Lay et al. (2006) report for 8.5–10° inclines (hip +6…+10°, knee +6…+12°, ankle +5…+9°).
  The ankle's α is taken at heel strike (the swing foot keeps its level posture and meets the rising
  ground) and fades out linearly by 30 % of the cycle (ours, measured), so that late stance and
  push-off keep the level plantarflexion. Held through stance, it kept the trailing sound foot heel
  down, toe off the ground at the opposite heel strike — no push-off in double support — and the
  walker stalled over the prosthesis (S1, +3°, 40 seeds × 30 strides, fall rate held → faded: `pd`
  0.50 → 0.30, `idclfqp-sensor` 0.275 → 0.15, `pd-mode` 0.95 → 0.475; ramped in smoothly over late
  swing instead: 0.425 / 0.30 / 0.375, or over the first 6 % of stance: 0.475 / 0.45 / 0.575).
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

**Whose terrain.** A leg's stair offsets follow the *step* it is making: the terrain between where
its foot took off and where it will land (:class:`TerrainContext`, set by the env at every toe-off;
a step that crosses a riser is a stairs step, else the mode of the ground at the landing). The
ascent offsets and the descent swing/contact offsets belong to the leg's own step; the descent
late-stance knee flexion (lowering the body) belongs to the *other* leg's step — the trailing leg
lowers the body while the leading foot steps down. Ramp offsets follow the low-passed ground angle
under the walker (continuous in time).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TOE_OFF = 0.6  # nominal fraction of the cycle in stance, for the stair offsets' timing


def _bump(s: float, a: float, b: float) -> float:
    """Smooth bump on [a, b] (sin² window), 0 outside."""
    if not a < s < b:
        return 0.0
    return math.sin(math.pi * (s - a) / (b - a)) ** 2


def step_offsets(mode: str, rise: float, s: float) -> np.ndarray:
    """Stair (hip, knee, ankle) offsets [rad] a leg at phase ``s`` takes for its *own* step ``mode``."""
    s = s % 1.0
    r = rise / 0.15
    if mode == "stairs_up":
        early = max(1.0 - s / 0.4, 0.0) ** 2 if s < 0.4 else 0.0
        late = _bump(s, 0.8, 1.2) if s > 0.8 else 0.0  # pre-contact (wraps to the next cycle's start)
        swing = _bump(s, TOE_OFF, 0.95)
        return r * np.array([0.8 * max(early, late), 0.95 * max(early, late) + 0.6 * swing, 0.1 * early])
    if mode == "stairs_down":
        return r * np.array([0.3 * _bump(s, TOE_OFF, 1.0), 0.5 * _bump(s, TOE_OFF, 1.0),
                             -0.25 * (_bump(s, 0.85, 1.15) if s > 0.85 else _bump(s, -0.15, 0.15))])
    return np.zeros(3)


def support_offsets(mode: str, rise: float, s: float) -> np.ndarray:
    """Offsets of a stance leg at phase ``s`` while the *other* leg makes a step of ``mode``: knee
    flexion lowering the body in late stance (30–72 % of the cycle) when it steps down."""
    if mode == "stairs_down":
        return np.array([0.0, 0.8 * rise / 0.15 * _bump(s % 1.0, 0.3, 0.72), 0.0])
    return np.zeros(3)


#: Fraction of the cycle after heel strike by which the uphill ankle dorsiflexion has faded out.
RAMP_ANKLE_FADE = 0.3


def ramp_offsets(alpha: float, s: float) -> np.ndarray:
    """Ramp rule (module docstring) at phase ``s``: shank-vertical uphill (the ankle's part fading out
    over early stance), rigid-leg downhill."""
    if alpha >= 0.0:
        return np.array([alpha, alpha, alpha * max(1.0 - (s % 1.0) / RAMP_ANKLE_FADE, 0.0)])
    return np.array([alpha, 0.0, 0.0])


def trunk_lean(alpha: float = 0.0, pitch: float = 0.0) -> float:
    """Extra forward trunk lean [rad]: on a ramp of ground angle ``alpha`` the trunk leans forward by
    the angle uphill and back by half of it downhill (Leroux et al. 2002, Gait Posture 15: trunk flexion
    grows with the incline and decreases on declines); on stairs of pitch ``pitch`` (+ up) it leans
    forward by half the pitch ascending and stays upright descending (the trunk flexes more in stair
    ascent than in level walking — Riener et al. 2002 — and little in descent). Hip references change by
    the same amount (the thighs keep their world orientation)."""
    lean = alpha if alpha >= 0.0 else 0.5 * alpha
    return lean + (0.5 * pitch if pitch > 0.0 else 0.0)


@dataclass(frozen=True)
class TerrainContext:
    """What the walker knows about the terrain: each leg's current step ``(mode, rise)`` — sound leg
    first, then the prosthesis —, the ramp ground angle ``alpha`` [rad, + up; low-passed] and the stair
    pitch ``pitch`` [rad, + up; low-passed] under the walker."""

    steps: tuple[tuple[str, float], tuple[str, float]] = (("level", 0.0), ("level", 0.0))
    alpha: float = 0.0
    pitch: float = 0.0

    @property
    def level(self) -> bool:
        return self.alpha == 0.0 and self.pitch == 0.0 and all(m == "level" for m, _ in self.steps)

    def offsets(self, leg: int, s: float) -> np.ndarray:
        """(hip, knee, ankle) offsets [rad] of ``leg`` (0 sound, 1 prosthesis) at its phase ``s``."""
        return leg_offsets(self.steps[leg], self.steps[1 - leg], self.alpha, s)

    def lean(self) -> float:
        return trunk_lean(self.alpha, self.pitch)

    @classmethod
    def from_intent(cls, values) -> "TerrainContext":
        """The context a device reads from the ``obs_mode="intent"`` fields
        (:data:`prosthenv.envs.observation.INTENT_FIELDS`, in order; no stair pitch)."""
        from prosthenv.terrain import MODES

        n = len(MODES)
        v = [float(x) for x in values]
        pros = (MODES[int(np.argmax(v[:n]))], v[n + 1])
        sound = (MODES[int(np.argmax(v[n + 2:2 * n + 2]))], v[2 * n + 2])
        return cls((sound, pros), v[n], 0.0)


def leg_offsets(own: tuple[str, float], other: tuple[str, float], alpha: float, s: float) -> np.ndarray:
    """(hip, knee, ankle) offsets [rad] of a leg at phase ``s`` ∈ [0, 1) (0 = its heel strike): the
    ramp rule for the ground angle ``alpha`` unless the leg is on stairs, its own step's stair offsets
    and the support offsets for the other leg's step — ``own`` / ``other`` are ``(mode, rise)``."""
    out = step_offsets(own[0], own[1], s) + support_offsets(other[0], other[1], s)
    if alpha != 0.0 and not own[0].startswith("stairs"):
        out = out + ramp_offsets(alpha, s)
    return out


def leg_velocity_offsets(own: tuple[str, float], other: tuple[str, float], alpha: float, s: float, s_dot: float,
                         ds: float = 1e-3) -> np.ndarray:
    """Time derivative of :func:`leg_offsets` at constant terrain (central difference in s, × ṡ), taken
    within the current cycle: the offsets may step at heel strike (s = 0), whose rate is not a velocity."""
    s = s % 1.0
    lo, hi = max(s - ds, 0.0), min(s + ds, 1.0 - 1e-9)
    return (leg_offsets(own, other, alpha, hi) - leg_offsets(own, other, alpha, lo)) / (hi - lo) * s_dot
