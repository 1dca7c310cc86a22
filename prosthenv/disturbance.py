"""Disturbance protocol of Azimi et al. 2019 (A19 Sec. IV, Table III): pushes and obstacles.

Env kwarg ``disturbance`` (``None``: none), a dict with any of:

* ``push_x_n`` / ``push_z_n`` [N]: a horizontal (+ forward) / vertical (+ up) force on the torso COM
  for ``push_duration_s`` (0.01 s, A19) at the start of **every** prosthesis swing (true toe-off: the
  last prosthetic contact point leaves the ground), from stride ``start_stride`` on.
* ``obstacle_m`` [m]: at every prosthesis heel strike (from ``start_stride`` on) a box of this height and
  ``obstacle_length_m`` (0.05 m) appears on the walkway ``obstacle_gap_m`` (0.05 m) ahead of the
  prosthetic toe — the sound foot swings over it during the prosthesis stance (A19: "an obstacle
  appears during each prosthesis stance") and the prosthetic foot during the next swing; it goes
  when the next one appears. The virtual human does not see it (its gait is not adapted): a trip is
  a fall when a segment touches it, otherwise the feet may step on it.
* ``random_push_n`` [N], ``random_push_rate_hz``, ``random_push_duration_s``: horizontal torso pushes at
  random times (a Poisson process of this rate, from stride ``start_stride`` on), each of a force drawn
  uniformly from ``[-random_push_n, random_push_n]`` and held for ``random_push_duration_s`` (0.1 s) —
  not A19's protocol but domain randomisation for training robust agents (and a robustness test).
  Drawn from the env's ``np_random`` at every control step while enabled, so an episode stays
  reproducible from its seed.

:func:`max_tolerated` searches the maximum disturbance tolerated (MDT) without a fall, A19's metric.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

DISTURBANCE_DEFAULTS: dict[str, float] = {
    "push_x_n": 0.0, "push_z_n": 0.0, "push_duration_s": 0.01,
    "obstacle_m": 0.0, "obstacle_length_m": 0.05, "obstacle_gap_m": 0.05,
    "start_stride": 2,
    "random_push_n": 0.0, "random_push_rate_hz": 0.0, "random_push_duration_s": 0.1,
}
KINDS = {"push_x": "push_x_n", "push_z": "push_z_n", "obstacle": "obstacle_m"}
"""MDT search kinds → the disturbance key they scale."""
OBSTACLE_MAX_M = 0.10  # tallest obstacle the model holds (its box is this tall, lowered into the floor)


def parse_disturbance(spec: dict | None) -> dict[str, float] | None:
    """Validate ``spec`` against :data:`DISTURBANCE_DEFAULTS`; ``None`` or all-zero → ``None``."""
    if spec is None:
        return None
    if not isinstance(spec, dict):
        raise ValueError(f"disturbance must be a dict of {sorted(DISTURBANCE_DEFAULTS)} or None, got {spec!r}")
    unknown = set(spec) - set(DISTURBANCE_DEFAULTS)
    if unknown:
        raise ValueError(f"unknown disturbance keys {sorted(unknown)}; allowed: {sorted(DISTURBANCE_DEFAULTS)}")
    d = dict(DISTURBANCE_DEFAULTS)
    for k, v in spec.items():
        if not isinstance(v, (int, float)) or v != v:
            raise ValueError(f"disturbance {k!r} must be a number, got {v!r}")
        d[k] = float(v)
    if d["push_duration_s"] <= 0 or d["random_push_duration_s"] <= 0:
        raise ValueError(f"push_duration_s and random_push_duration_s must be > 0, got {d['push_duration_s']}"
                         f" and {d['random_push_duration_s']}")
    if d["random_push_n"] < 0 or d["random_push_rate_hz"] < 0:
        raise ValueError("random_push_n and random_push_rate_hz must be >= 0")
    if not 0.0 <= d["obstacle_m"] <= OBSTACLE_MAX_M:
        raise ValueError(f"obstacle_m must be in [0, {OBSTACLE_MAX_M}] m, got {d['obstacle_m']}")
    if d["obstacle_length_m"] <= 0 or d["obstacle_gap_m"] < 0 or d["start_stride"] < 0:
        raise ValueError("obstacle_length_m must be > 0, obstacle_gap_m and start_stride >= 0")
    d["start_stride"] = int(d["start_stride"])
    if (d["push_x_n"] == 0.0 and d["push_z_n"] == 0.0 and d["obstacle_m"] == 0.0
            and d["random_push_n"] * d["random_push_rate_hz"] == 0.0):
        return None
    return d


@dataclass
class MDTResult:
    """Largest tolerated value (no fall in any seed) and every trial ``(value, fell)``; ``capped``: no
    trial up to the search's upper bound fell (the MDT is at least ``value``)."""

    kind: str
    value: float
    trials: list[tuple[float, bool]]
    capped: bool = False


def max_tolerated(falls_at: Callable[[float], bool], kind: str, resolution: float, start: float,
                  upper: float) -> MDTResult:
    """MDT by bracketing and bisection: double from ``start`` until a fall (or ``upper``), then bisect
    to ``resolution`` (A19 lowers the force in 1 N / the height in 1 mm steps until no fall; assuming a
    monotone tolerance, bisection finds the same value in fewer trials). ``falls_at(v)`` runs the
    trial(s) at disturbance value ``v``."""
    trials: list[tuple[float, bool]] = []

    def trial(v: float) -> bool:
        fell = bool(falls_at(v))
        trials.append((v, fell))
        return fell

    lo, hi = 0.0, None
    v = start
    while v <= upper:
        if trial(v):
            hi = v
            break
        lo = v
        v *= 2.0
    if hi is None:  # never fell up to the cap
        return MDTResult(kind, lo, trials, capped=True)
    while hi - lo > resolution:
        mid = round((lo + hi) / 2.0 / resolution) * resolution
        if mid <= lo or mid >= hi:
            break
        if trial(mid):
            hi = mid
        else:
            lo = mid
    return MDTResult(kind, lo, trials)


def mdt(policy: str, kind: str, env_id: str = "prosthenv/TransfemoralWalk-v0", env_kwargs: dict | None = None,
        strides: int = 20, episodes: int = 1, seed: int = 0, resolution: float | None = None,
        start: float | None = None, upper: float | None = None, progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """MDT of ``policy`` for ``kind`` (push_x, push_z [N] or obstacle [m]): the largest value at which
    every seeded episode (seeds ``seed … seed + episodes − 1``) walks ``strides`` strides (A19: 40 steps = 20 strides) without a fall."""
    from prosthenv.evaluate import evaluate

    if kind not in KINDS:
        raise ValueError(f"unknown disturbance kind {kind!r}; allowed: {sorted(KINDS)}")
    key = KINDS[kind]
    is_obstacle = kind == "obstacle"
    resolution = resolution or (0.001 if is_obstacle else 1.0)
    start = start or (0.005 if is_obstacle else 8.0)
    upper = upper or (OBSTACLE_MAX_M if is_obstacle else 4100.0)

    def falls_at(v: float) -> bool:
        kw = dict(env_kwargs or {})
        kw["disturbance"] = {**kw.get("disturbance", {}), key: v}
        doc = evaluate(policy, env_id, kw, episodes, strides, seed)
        fell = doc["summary"]["fall_rate"] > 0
        if progress:
            progress(f"{policy} {kind}={v:g}: {'fall' if fell else 'no fall'}")
        return fell

    r = max_tolerated(falls_at, kind, resolution, start, upper)
    return {"policy": policy, "kind": kind, "key": key, "mdt": r.value, "capped": r.capped, "strides": strides,
            "seeds": list(range(seed, seed + episodes)), "env_id": env_id, "env_kwargs": env_kwargs or {},
            "trials": r.trials, "resolution": resolution}
