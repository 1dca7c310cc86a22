"""Sensor realism for the prosthesis's measurements: noise, bias, delay and sample rate per sensor.

The observation's sensor channels (indices 0–12, :data:`prosthenv.envs.observation.PROSTHESIS_FIELDS`)
come in four groups; each has ``noise`` (white Gaussian, std per channel, the channel's unit),
``bias`` (constant per episode, drawn uniform in ±bias at reset), ``delay_s`` (transport delay,
rounded to control periods) and ``rate_hz`` (sample-and-hold at that rate; ``None`` = every control
step). The device's phase estimator uses the *measured* insole reading, like the hardware.

``sensors`` env kwarg: ``None``/``"ideal"`` (default: exact, undelayed), ``"realistic"`` (the
thesis's hardware, :data:`REALISTIC`: insole ≈ 200 Hz with 5 ms delay, IMU 750 Hz, load cell and
encoders at the control rate; noise levels typical of such sensors — chosen, the thesis gives
none), or a dict ``{group: {key: value}}`` overriding the ideal model. Draws come from the env's
``np_random``: biases at reset (group order), noise every step (channel order).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

GROUPS: dict[str, tuple[int, ...]] = {
    "encoder": (0, 1, 2, 3),  # knee, ankle angle [rad]; velocities [rad/s]
    "imu": (4, 5, 6, 7),  # pitch [rad], pitch rate [rad/s], specific force x, z [m/s²]
    "loadcell": (8, 9, 10),  # Fx, Fz [N], My [N·m]
    "insole": (11, 12),  # vertical force [N], pitch moment [N·m]
}
N_SENSOR = 13
KEYS = ("noise", "bias", "delay_s", "rate_hz")

IDEAL: dict[str, dict] = {g: {"noise": 0.0, "bias": 0.0, "delay_s": 0.0, "rate_hz": None} for g in GROUPS}
REALISTIC: dict[str, dict] = {
    "encoder": {"noise": [2e-4, 2e-4, 0.01, 0.01], "bias": 0.0, "delay_s": 0.0, "rate_hz": None},
    "imu": {"noise": [2e-3, 0.01, 0.05, 0.05], "bias": [0.01, 0.005, 0.05, 0.05], "delay_s": 0.0, "rate_hz": 750.0},
    "loadcell": {"noise": [2.0, 2.0, 0.2], "bias": [5.0, 5.0, 0.5], "delay_s": 0.0, "rate_hz": None},
    "insole": {"noise": [5.0, 0.5], "bias": [10.0, 1.0], "delay_s": 0.005, "rate_hz": 200.0},
}


def parse_sensors(spec: str | dict | None) -> dict[str, dict]:
    """``sensors`` kwarg → full per-group model (validated)."""
    if spec is None or spec == "ideal":
        return {g: dict(v) for g, v in IDEAL.items()}
    if spec == "realistic":
        return {g: dict(v) for g, v in REALISTIC.items()}
    if not isinstance(spec, dict):
        raise ValueError(f"sensors must be 'ideal', 'realistic' or a dict {{group: {{key: value}}}}, got {spec!r}")
    out = {g: dict(v) for g, v in IDEAL.items()}
    for g, over in spec.items():
        if g not in GROUPS:
            raise ValueError(f"unknown sensor group {g!r}; allowed: {sorted(GROUPS)}")
        unknown = set(over) - set(KEYS)
        if unknown:
            raise ValueError(f"unknown keys {sorted(unknown)} for sensor group {g!r}; allowed: {list(KEYS)}")
        out[g].update(over)
    return out


@dataclass
class _Group:
    idx: np.ndarray
    noise: np.ndarray
    bias_range: np.ndarray
    delay_steps: int
    hold_steps: float  # control steps between samples (≤ 1: every step)


class SensorModel:
    """Applies the per-group sensor model to the 13 sensor channels of each observation."""

    def __init__(self, spec: str | dict | None, dt: float) -> None:
        self.spec = parse_sensors(spec)
        self.dt = dt
        self.groups: list[_Group] = []
        for g, idx in GROUPS.items():
            p = self.spec[g]
            n = len(idx)
            rate = p["rate_hz"]
            self.groups.append(_Group(np.array(idx), np.broadcast_to(np.asarray(p["noise"], float), (n,)).copy(),
                                      np.broadcast_to(np.asarray(p["bias"], float), (n,)).copy(),
                                      int(round(float(p["delay_s"]) / dt)),
                                      0.0 if rate is None else 1.0 / (float(rate) * dt)))
        self.ideal = all(not g.noise.any() and not g.bias_range.any() and g.delay_steps == 0 and g.hold_steps <= 1
                         for g in self.groups)
        max_delay = max(g.delay_steps for g in self.groups)
        self._history: deque[np.ndarray] = deque(maxlen=max_delay + 1)

    def reset(self, rng: np.random.Generator) -> None:
        self._bias = np.zeros(N_SENSOR)
        for g in self.groups:  # fixed order: groups, then channels
            if g.bias_range.any():
                self._bias[g.idx] = rng.uniform(-g.bias_range, g.bias_range)
        self._history.clear()
        self._held = None
        self._step = 0
        self._next_sample = np.zeros(len(self.groups))

    def __call__(self, true: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Measured channels from the true ones (call once per control step)."""
        if self.ideal:
            return true
        self._history.append(np.asarray(true, dtype=float).copy())
        out = np.empty(N_SENSOR) if self._held is None else self._held.copy()
        for k, g in enumerate(self.groups):
            if self._held is not None and self._step < self._next_sample[k]:
                continue  # hold the last sample
            self._next_sample[k] += max(g.hold_steps, 1.0)
            past = self._history[max(len(self._history) - 1 - g.delay_steps, 0)]
            v = past[g.idx] + self._bias[g.idx]
            if g.noise.any():
                v = v + rng.normal(0.0, 1.0, len(g.idx)) * g.noise
            out[g.idx] = v
        self._held = out
        self._step += 1
        return out
