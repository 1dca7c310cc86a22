"""Foothold selection: where a person places a swing foot on the ground it sees.

A person approaching a kerb or a flight of stairs adjusts the length of the last steps so that the
foot lands flat on one tread and not across an edge (e.g. Patla & Vickers 1997, Exp. Brain Res. 116;
"foot placement in adaptive locomotion"). :func:`foothold_shift` is that rule for the planar walker:
given where the swing foot would land with the level gait (its *natural* landing, predicted from the
reference walk's geometry), it returns the smallest change of the landing point that puts the whole
foot (heel to toe contact point, plus margins) on ground without an edge — no height step of more
than ``tol`` (3 cm) between neighbouring ground samples under the foot. Ramps and smooth rough ground
have no edges, so only risers and kerbs move the foot.

The natural landing is kept whenever it is a good foothold (a zero shift: the level gait is
untouched). Otherwise, hysteresis: a shift chosen earlier in the same swing (``prev``) is preferred
while it is still good, so the plan does not chatter between a shorter and a longer step.
"""

from __future__ import annotations

import numpy as np

#: Candidate landing shifts [m] are tried on this grid.
SHIFT_STEP = 0.01
#: m: a landing this far from any bad landing is robust (the swing foot's landing error, measured
#: on the first stair: 0.1–0.13 m).
CLEARANCE = 0.1
#: Extra cost [m-equivalent] of changing a plan that is still good, relative to ``|shift|``.
REPLAN_COST = 0.05


def foothold_error(terrain, heel_x: np.ndarray, foot: float, margin: float, margin_back: float) -> np.ndarray:
    """Largest height step [m] between neighbouring ground samples (the terrain's own grid) under
    ``[heel − margin_back, heel + foot + margin]``, for each candidate heel position in ``heel_x``:
    an edge (riser, kerb) under the foot, not the smooth unevenness of rough ground."""
    k = int(np.ceil((foot + margin + margin_back) / terrain.dx)) + 1
    x = heel_x[:, None] - margin_back + terrain.dx * np.arange(k)[None, :]
    h = np.asarray(terrain.height(x.ravel())).reshape(x.shape)
    return np.max(np.abs(np.diff(h, axis=1)), axis=1)


def foothold_shift(terrain, natural_heel_x: float, foot: float, max_shift: float, prev: float | None = None,
                   tol: float = 0.03, margin: float = 0.06, margin_back: float = 0.10,
                   clearance: float = CLEARANCE) -> float:
    """Shift [m] (+ = longer step) to add to a natural landing at heel position ``natural_heel_x`` so
    the foot of length ``foot`` (heel to toe contact point) lands on flat ground — ``margin`` clear
    of an edge ahead of the toe and ``margin_back`` behind the heel (the heel must pass over a
    nosing) —, within ``±max_shift``; 0 on flat terrain and wherever the natural landing is good.

    A landing is *robust* when it stays good if it lands up to ``clearance`` early or late (the swing
    is not exact); the most robust candidates (clearance capped) win, then the smallest shift. If no
    candidate is flat, the least-bad one is returned."""
    if terrain is None or terrain.flat:
        return 0.0
    reach = max_shift + clearance
    if terrain.max_step(natural_heel_x - reach - margin_back, natural_heel_x + reach + foot + margin) < tol:
        return 0.0  # no edge anywhere within reach (ramps, rough ground): the level gait's landing
    n = int(round(max_shift / SHIFT_STEP))
    c = int(round(clearance / SHIFT_STEP))
    grid = np.arange(-n - c, n + c + 1) * SHIFT_STEP
    good_all = foothold_error(terrain, natural_heel_x + grid, foot, margin, margin_back) < tol
    # Robustness of each candidate: distance to the nearest bad landing, capped at ``clearance``.
    bad = np.flatnonzero(~good_all)
    idx = np.arange(len(grid))
    if len(bad):
        dist = np.abs(idx[:, None] - bad[None, :]).min(axis=1) * SHIFT_STEP
    else:
        dist = np.full(len(grid), np.inf)
    robust = np.minimum(dist, clearance)[c:len(grid) - c]
    shifts = grid[c:len(grid) - c]  # exactly 0 at index n
    if robust[n] >= clearance:
        return 0.0
    if robust.max() <= 0.0:  # nothing flat within reach: the least-bad landing
        err = foothold_error(terrain, natural_heel_x + shifts, foot, margin, margin_back)
        return float(shifts[int(np.argmin(err))])
    cost = np.abs(shifts) + 10.0 * (robust.max() - robust)
    if prev is not None:
        cost = cost + REPLAN_COST * (np.abs(shifts - prev) > SHIFT_STEP)
    return float(shifts[int(np.argmin(cost))])
