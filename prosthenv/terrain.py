"""Terrain (walkway height profiles) and ground surfaces, seeded and versioned.

The walker is planar, so a terrain is a height profile ``h(x)`` along the walkway, sampled on a
uniform grid (``TerrainSpec.dx``, 2 cm) and simulated as a MuJoCo height field whose rows (across
the walkway) are identical — MuJoCo interpolates linearly between samples, exactly as
:meth:`Terrain.height` does, so the virtual human "sees" the ground the physics uses. Every terrain
starts with a flat patch (``start_m``, measured from the walker's start) so every episode starts in
a valid state.

``terrain`` env kwarg: a name or a dict ``{"type": name, **params}``; defaults per type in
:data:`TERRAIN_DEFAULTS` (unknown types or keys are errors):

* ``flat`` — the ground plane (no height field; bitwise the v0 behaviour);
* ``slope`` — ``angle_deg`` (+ up, − down; the slopes of Azimi et al. 2019 are ±3° and ±8°);
* ``stairs`` — ``rise_m`` (0.10–0.18), ``tread_m`` (≥ 0.25; default 0.60 m, about one level-walking
  step, so the walker places one foot per tread — see the closing notes: a stair gait with one
  tread per step at normal 0.28–0.30 m treads is not modelled yet), ``direction`` ("up"/"down"),
  ``steps`` per flight, ``landing_m`` between flights (flights repeat along the walkway);
* ``rough`` — ``amplitude_m`` (peak |h|), ``wavelength_m``, ``profile``: ``"random"`` (sum of
  ``components`` sinusoids with wavelengths λ·[1, ½, ⅓ …], random phases and weights from the env's
  RNG, normalised to the peak amplitude) or ``"sine"`` (``A sin(2π x / λ)``);
  ``{"type": "heidarzadeh"}`` is Heidarzadeh et al.'s ``y = 0.04 sin(2x)`` (A = 0.04 m, λ = π m);
* ``mixed`` — a random sequence of ``segments`` segments (level, slope ±3–8°, rough ±1–2 cm,
  stairs up/down 0.10–0.18 m risers), each ``segment_m`` long, joined by 1 m level transitions.

``surface`` env kwarg: a material name of :data:`SURFACES` or a dict of overrides
``{"material": name, "friction": μ, "timeconst": s, "dampratio": ζ}``. Stiffness and damping are
given as MuJoCo's (time constant, damping ratio) soft-contact pair: a shorter time constant is a
stiffer ground.

Modes (``info["mode"]``): ``level``, ``ramp_up``, ``ramp_down``, ``stairs_up``, ``stairs_down``
(rough ground is ``level``), read at ``x + MODE_LOOKAHEAD_M`` ahead of the hip — what a person looking
at the ground ahead knows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

MODES = ("level", "ramp_up", "ramp_down", "stairs_up", "stairs_down")
MODE_LOOKAHEAD_M = 0.3
TERRAIN_VERSION = 1

TERRAIN_DEFAULTS: dict[str, dict[str, Any]] = {
    "flat": {},
    "slope": {"angle_deg": 5.0},
    "stairs": {"rise_m": 0.15, "tread_m": 0.60, "direction": "up", "steps": 8, "landing_m": 3.0},
    "rough": {"amplitude_m": 0.02, "wavelength_m": 1.0, "profile": "random", "components": 4},
    "heidarzadeh": {"amplitude_m": 0.04, "wavelength_m": math.pi, "profile": "sine"},
    "mixed": {"segments": 12, "segment_m": 5.0},
}
COMMON_DEFAULTS = {"start_m": 3.0}

SURFACES: dict[str, dict[str, float]] = {
    # The four terrains of the thesis's Table 8.1. Friction: shoe-sole coefficients typical of each
    # surface (rubber/vinyl flooring and a synthetic track are grippy, grass is the most slippery);
    # compliance: the ground's deformation time constant (grass and a synthetic track are soft,
    # a concrete sidewalk is the stiffest; values chosen, the thesis gives none).
    "rubber_floor": {"friction": 0.9, "timeconst": 0.03, "dampratio": 1.0},
    "track": {"friction": 0.85, "timeconst": 0.04, "dampratio": 1.0},
    "grass": {"friction": 0.5, "timeconst": 0.06, "dampratio": 1.2},
    "sidewalk": {"friction": 0.8, "timeconst": 0.02, "dampratio": 1.0},
}
DEFAULT_SURFACE = "rubber_floor"  # = the v0 ground (friction 0.9, solref (0.03, 1))


def parse_surface(spec: str | dict | None) -> dict[str, Any]:
    """``surface`` kwarg → ``{"material", "friction", "timeconst", "dampratio"}`` (validated)."""
    if spec is None:
        spec = DEFAULT_SURFACE
    if isinstance(spec, str):
        spec = {"material": spec}
    if not isinstance(spec, dict):
        raise ValueError(f"surface must be a material name or a dict, got {spec!r}")
    allowed = {"material", "friction", "timeconst", "dampratio"}
    unknown = set(spec) - allowed
    if unknown:
        raise ValueError(f"unknown surface keys {sorted(unknown)}; allowed: {sorted(allowed)}")
    name = spec.get("material", DEFAULT_SURFACE)
    if name not in SURFACES:
        raise ValueError(f"unknown surface material {name!r}; allowed: {sorted(SURFACES)}")
    out = {"material": name, **SURFACES[name], **{k: float(v) for k, v in spec.items() if k != "material"}}
    if not (0.05 <= out["friction"] <= 3.0 and 0.002 <= out["timeconst"] <= 0.5 and 0.1 <= out["dampratio"] <= 10):
        raise ValueError(f"surface values out of range: {out} (friction 0.05–3, timeconst 0.002–0.5 s, "
                         "dampratio 0.1–10)")
    return out


def parse_terrain(spec: str | dict | None) -> dict[str, Any]:
    """``terrain`` kwarg → ``{"type": ..., **params}`` with defaults filled in (validated)."""
    if spec is None:
        spec = "flat"
    if isinstance(spec, str):
        spec = {"type": spec}
    if not isinstance(spec, dict) or "type" not in spec:
        raise ValueError(f"terrain must be a name or a dict with 'type', got {spec!r}; "
                         f"types: {sorted(TERRAIN_DEFAULTS)}")
    kind = spec["type"]
    if kind not in TERRAIN_DEFAULTS:
        raise ValueError(f"unknown terrain type {kind!r}; allowed: {sorted(TERRAIN_DEFAULTS)}")
    defaults = {**COMMON_DEFAULTS, **TERRAIN_DEFAULTS[kind]} if kind != "flat" else {}
    unknown = set(spec) - {"type"} - set(defaults)
    if unknown:
        raise ValueError(f"unknown keys {sorted(unknown)} for terrain {kind!r}; allowed: {sorted(defaults)}")
    p = {"type": kind, **defaults, **{k: v for k, v in spec.items() if k != "type"}}
    _check(p)
    return p


def _check(p: dict[str, Any]) -> None:
    kind = p["type"]
    bad = None
    if kind == "slope" and not -15.0 <= float(p["angle_deg"]) <= 15.0:
        bad = "angle_deg must be within ±15"
    elif kind == "stairs":
        if not 0.05 <= float(p["rise_m"]) <= 0.25:
            bad = "rise_m must be within 0.05–0.25 m"
        elif float(p["tread_m"]) < 0.2:
            bad = "tread_m must be >= 0.2 m"
        elif p["direction"] not in ("up", "down"):
            bad = "direction must be 'up' or 'down'"
        elif int(p["steps"]) < 1:
            bad = "steps must be >= 1"
    elif kind in ("rough", "heidarzadeh"):
        if not 0.0 <= float(p["amplitude_m"]) <= 0.1:
            bad = "amplitude_m must be within 0–0.1 m"
        elif float(p["wavelength_m"]) < 0.2:
            bad = "wavelength_m must be >= 0.2 m"
        elif p["profile"] not in ("random", "sine"):
            bad = "profile must be 'random' or 'sine'"
    elif kind == "mixed" and (int(p["segments"]) < 1 or float(p["segment_m"]) < 2.0):
        bad = "segments must be >= 1 and segment_m >= 2 m"
    if kind != "flat" and float(p["start_m"]) < 1.0:
        bad = "start_m must be >= 1 m"
    if bad:
        raise ValueError(f"terrain {kind!r}: {bad}; got {p}")


def _sparse_table(values: np.ndarray) -> list[list[float]]:
    """Level k: the maximum of ``values[i:i + 2**k]`` for every i (as Python floats)."""
    levels = [np.asarray(values, dtype=float)]
    w = 1
    while 2 * w <= len(values):
        prev = levels[-1]
        levels.append(np.maximum(prev[:-w], prev[w:]))
        w *= 2
    return [lv.tolist() for lv in levels]


def _range_max(table: list[list[float]], i: int, j: int) -> float:
    """Maximum of the tabled values with indices ``i..j`` (inclusive, i ≤ j)."""
    k = (j - i + 1).bit_length() - 1
    row = table[k]
    a, b = row[i], row[j - (1 << k) + 1]
    return a if a >= b else b


@dataclass
class Terrain:
    """A sampled height profile: ``heights[i]`` at ``x0 + i·dx``; ``modes[i]`` an index into MODES."""

    params: dict[str, Any]
    x0: float
    dx: float
    heights: np.ndarray
    modes: np.ndarray
    rises: np.ndarray  # stair riser height [m] where the mode is a stairs mode, else 0
    treads: np.ndarray  # stair tread depth [m] where the mode is a stairs mode, else 0

    def __post_init__(self) -> None:
        self._idx = np.arange(len(self.heights), dtype=float)  # sample indices (np.interp's grid)
        self._h = self.heights.tolist()  # for the scalar fast path
        # Per-sample mode names and stair pitch [rad] (+ up, − down), looked up per control step.
        self._modes = [MODES[m] for m in self.modes.tolist()]
        self._pitch = [(-1.0 if m == "stairs_down" else 1.0) * math.atan(r / tr) if tr > 0.0 else 0.0
                       for m, r, tr in zip(self._modes, self.rises.tolist(), self.treads.tolist())]
        self._flat = self.params["type"] == "flat"
        # Range-maximum tables (sparse tables: level k holds the max over 2**k consecutive entries) of
        # the heights and of the height steps between neighbouring samples: ground_max / max_step in O(1).
        self._max_h = _sparse_table(self.heights)
        self._max_step = _sparse_table(np.abs(np.diff(self.heights)))
        # Index of the first stairs sample at or after each sample (len(modes) if none): step_mode in O(1).
        n = len(self.modes)
        at = np.where(self.modes >= MODES.index("stairs_up"), np.arange(n), n)
        self._next_stairs = np.minimum.accumulate(at[::-1])[::-1].tolist()
        self._rises = self.rises.tolist()

    def _ahead(self, x: float) -> int:
        """Sample index ``MODE_LOOKAHEAD_M`` ahead of ``x`` (clamped)."""
        i = int(round((x + MODE_LOOKAHEAD_M - self.x0) / self.dx))
        return min(max(i, 0), len(self.modes) - 1)

    def _span(self, x_lo: float, x_hi: float) -> tuple[int, int]:
        """First and last sample index covering ``[x_lo, x_hi]`` (clamped to the profile)."""
        n = len(self._h) - 1
        return (min(max(math.floor((x_lo - self.x0) / self.dx), 0), n),
                min(max(math.ceil((x_hi - self.x0) / self.dx), 0), n))

    def height_at(self, x: float) -> float:
        """:meth:`height` of one point without numpy's per-call overhead (the same arithmetic as
        ``np.interp``: ``(h[j+1] − h[j]) · (i − j) + h[j]``, clamped at the ends)."""
        h = self._h
        i = (x - self.x0) / self.dx
        if not i > 0.0:  # also NaN
            return h[0] if i <= 0.0 else float("nan")
        j = int(i)
        if j >= len(h) - 1:
            return h[-1]
        return (h[j + 1] - h[j]) * (i - j) + h[j]

    @property
    def flat(self) -> bool:
        return self._flat

    @property
    def length(self) -> float:
        return self.dx * (len(self.heights) - 1)

    def height(self, x: float | np.ndarray) -> float | np.ndarray:
        """Ground height at x (linear interpolation, as MuJoCo's height field)."""
        if not np.ndim(x):
            return 0.0 if self.flat else self.height_at(float(x))
        if self.flat:
            return 0.0 * np.asarray(x)
        return np.interp((np.asarray(x) - self.x0) / self.dx, self._idx, self.heights)

    def slope(self, x: float, window: float = 0.3) -> float:
        """Mean ground slope (rise/run) over ``[x − window/2, x + window/2]``."""
        if self.flat:
            return 0.0
        return (self.height_at(x + window / 2) - self.height_at(x - window / 2)) / window

    def mode(self, x: float) -> str:
        """Terrain mode of the ground ``MODE_LOOKAHEAD_M`` ahead of ``x``."""
        if self.flat:
            return "level"
        return self._modes[self._ahead(x)]

    def pitch(self, x: float) -> float:
        """Stair pitch angle [rad] (+ up, − down; atan(rise/tread)) of the stairs ``MODE_LOOKAHEAD_M``
        ahead of ``x``; 0 off stairs — the incline of the line through the stair nosings."""
        if self.flat:
            return 0.0
        return self._pitch[self._ahead(x)]

    def step_mode(self, x_from: float, x_to: float) -> tuple[str, float]:
        """``(mode, rise)`` of a step from ``x_from`` to ``x_to``: the stairs mode and riser height of
        the first stairs sample in between (a step across a riser), else the mode at ``x_to``."""
        if self.flat:
            return "level", 0.0
        i0, i1 = self._span(min(x_from, x_to), max(x_from, x_to))
        k = self._next_stairs[i0]
        if k <= i1:
            return self._modes[k], self._rises[k]
        return self._modes[i1], 0.0

    def max_step(self, x_lo: float, x_hi: float) -> float:
        """Largest height step [m] between neighbouring samples in ``[x_lo, x_hi]`` (0 without edges)."""
        if self.flat:
            return 0.0
        i0, i1 = self._span(x_lo, x_hi)
        return _range_max(self._max_step, i0, i1 - 1) if i1 > i0 else 0.0

    def ground_max(self, x_lo: float, x_hi: float) -> float:
        """Highest ground between ``x_lo`` and ``x_hi`` (what a swing foot must clear)."""
        if self.flat:
            return 0.0
        i0, i1 = self._span(x_lo, x_hi)
        return _range_max(self._max_h, i0, max(i1, i0))

    def info(self) -> dict[str, Any]:
        return {"version": TERRAIN_VERSION, **self.params}


class _Profile:
    """Builds a profile segment by segment from a start height (continuous heights)."""

    def __init__(self, dx: float) -> None:
        self.dx = dx
        self.h: list[np.ndarray] = []
        self.m: list[np.ndarray] = []
        self.r: list[np.ndarray] = []
        self.t: list[np.ndarray] = []
        self.z = 0.0

    def add(self, length: float, f, mode: str, rise: float = 0.0, tread: float = 0.0) -> None:
        """Append ``length`` metres with height ``z + f(u)``, u ∈ (0, length] (f(0) = 0 expected)."""
        n = max(int(round(length / self.dx)), 1)
        u = np.arange(1, n + 1) * self.dx
        h = self.z + np.asarray(f(u), dtype=float)
        self.h.append(h)
        self.m.append(np.full(n, MODES.index(mode)))
        self.r.append(np.full(n, rise))
        self.t.append(np.full(n, tread))
        self.z = float(h[-1])

    def level(self, length: float) -> None:
        self.add(length, lambda u: 0.0 * u, "level")

    def slope(self, length: float, angle_deg: float) -> None:
        t = math.tan(math.radians(angle_deg))
        mode = "level" if abs(angle_deg) < 1.0 else ("ramp_up" if angle_deg > 0 else "ramp_down")
        self.add(length, lambda u: t * u, mode)

    def stairs(self, rise: float, tread: float, steps: int, direction: str) -> None:
        sign = 1.0 if direction == "up" else -1.0
        mode = "stairs_up" if direction == "up" else "stairs_down"
        # The edge of step k sits at k·tread; heights jump by one sample (a 2 cm-wide riser).
        self.add(steps * tread, lambda u: sign * rise * np.minimum(np.floor(u / tread + 1e-9) + 1, steps), mode, rise,
                 tread)

    def rough(self, length: float, amp: float, wavelength: float, profile: str, components: int,
              rng: np.random.Generator) -> None:
        if profile == "sine":
            f = lambda u: amp * np.sin(2 * np.pi * u / wavelength)  # noqa: E731
        else:
            k = np.arange(1, components + 1)
            phases = rng.uniform(0, 2 * np.pi, components)
            weights = rng.uniform(0.5, 1.0, components) / k
            grid = np.arange(0, length + self.dx, self.dx)
            raw = (weights[:, None] * np.sin(2 * np.pi * k[:, None] * grid[None] / wavelength + phases[:, None])).sum(0)
            raw -= raw[0]
            scale = amp / max(np.max(np.abs(raw)), 1e-9)
            f = lambda u: np.interp(u, grid, raw * scale)  # noqa: E731
        # Fade in/out over a quarter wavelength so the joins stay continuous and gentle.
        ramp = lambda u: np.clip(np.minimum(u, length - u) / (0.25 * wavelength), 0, 1)  # noqa: E731
        self.add(length, lambda u: f(u) * ramp(u), "level")

    def arrays(self) -> tuple[np.ndarray, ...]:
        return np.concatenate(self.h), np.concatenate(self.m), np.concatenate(self.r), np.concatenate(self.t)


def height_bound(params: dict[str, Any], length: float) -> float:
    """An upper bound on |height| [m] of the profile of ``params`` over a walkway of ``length`` m (sizes
    the height field: long episodes on stairs or steep ramps climb tens of metres)."""
    kind = params["type"]
    if kind == "slope":
        return length * math.tan(math.radians(abs(float(params["angle_deg"]))))
    if kind == "stairs":
        return length * float(params["rise_m"]) / float(params["tread_m"])
    if kind == "mixed":  # every segment at most as steep as 0.18 m risers on 0.60 m treads or 8°
        return float(params["segments"]) * float(params["segment_m"]) * 0.3 + 1.0
    if kind in ("rough", "heidarzadeh"):
        return float(params["amplitude_m"]) * max(int(params.get("components", 1)), 1)
    return 0.0


def make_terrain(params: dict[str, Any], length: float, rng: np.random.Generator, x0: float = -2.0,
                 dx: float = 0.02) -> Terrain:
    """Sample the profile of ``params`` (from :func:`parse_terrain`) over ``[x0, x0 + length]``.

    All random draws come from ``rng`` in a fixed order (rough phases/weights, mixed segment types
    and parameters), so the same env seed gives the same terrain."""
    kind = params["type"]
    if kind == "flat":
        return Terrain(params, x0, dx, np.zeros(2), np.zeros(2, dtype=int), np.zeros(2), np.zeros(2))
    P = _Profile(dx)
    P.h.append(np.zeros(1))
    P.m.append(np.zeros(1, dtype=int))
    P.r.append(np.zeros(1))
    P.t.append(np.zeros(1))
    P.level(params["start_m"] - x0)
    remaining = lambda: length - (P.dx * sum(len(h) for h in P.h))  # noqa: E731
    if kind == "slope":
        P.slope(max(remaining(), dx), float(params["angle_deg"]))
    elif kind == "stairs":
        while remaining() > 0:
            P.stairs(float(params["rise_m"]), float(params["tread_m"]), int(params["steps"]), params["direction"])
            P.level(float(params["landing_m"]))
    elif kind in ("rough", "heidarzadeh"):
        P.rough(max(remaining(), dx), float(params["amplitude_m"]), float(params["wavelength_m"]),
                params["profile"], int(params.get("components", 1)), rng)
    elif kind == "mixed":
        seg = float(params["segment_m"])
        for _ in range(int(params["segments"])):
            choice = int(rng.integers(0, 5))
            if choice == 0:
                P.level(seg)
            elif choice in (1, 2):
                P.slope(seg, float(rng.uniform(3.0, 8.0)) * (1 if choice == 1 else -1))
            elif choice == 3:
                P.rough(seg, float(rng.uniform(0.01, 0.02)), float(rng.uniform(0.8, 1.5)), "random", 4, rng)
            else:
                rise = float(rng.uniform(0.10, 0.18))
                P.stairs(rise, 0.60, int(rng.integers(3, 6)), "up" if rng.random() < 0.5 else "down")
            P.level(1.0)
        if remaining() > 0:
            P.level(remaining())
    h, m, r, t = P.arrays()
    n = int(round(length / dx)) + 1
    if len(h) < n:
        pad = n - len(h)
        h, m, r, t = (np.concatenate([a, np.full(pad, a[-1])]) for a in (h, m, r, t))
    return Terrain(params, x0, dx, h[:n], m[:n], r[:n], t[:n])
