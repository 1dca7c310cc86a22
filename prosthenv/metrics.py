"""Per-episode metrics (one place for every definition).

* RMSE [rad] of the prosthesis knee and ankle against the reference at the estimated phase, over
  control steps, split by the estimated domain (``stance``/``swing``) and over ``all`` steps.
* ``strides``: completed prosthesis strides (heel strike to heel strike); ``fell``: the episode ended
  in a fall; ``distance_m``: hip forward travel; ``speed_mps`` = distance / duration.
* ``stride_length_m``: mean hip travel per completed stride.
* ``peak_grf_bw``: vertical ground force (both feet, body weights) as a force plate reports it —
  the total force averaged over ``GRF_WINDOW_S`` (20 ms, i.e. a ≈ 25 Hz low-pass, typical of gait
  labs) — its peak within each completed stride after the first, median over strides.
  ``peak_grf_raw_bw``: the largest unfiltered per-control-step value (impact transients included).
* ``torque_rms`` / ``torque_peak`` [N·m] of the commanded (clipped) prosthesis torques.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

GRF_WINDOW_S = 0.02  # s, moving-average window of the force-plate-like vertical GRF


@dataclass
class EpisodeMetrics:
    """Accumulates per-step quantities; :meth:`summary` returns the JSON-ready record."""

    sq_err: dict[str, list[float]] = field(default_factory=lambda: {"stance": [0.0, 0.0], "swing": [0.0, 0.0]})
    counts: dict[str, int] = field(default_factory=lambda: {"stance": 0, "swing": 0})
    torque_sq: np.ndarray = field(default_factory=lambda: np.zeros(2))
    torque_peak: np.ndarray = field(default_factory=lambda: np.zeros(2))
    steps: int = 0
    peak_grf: float = 0.0
    stride_starts: list[float] = field(default_factory=list)
    _grf_window: list[float] = field(default_factory=list)
    _stride_grf_peak: float = 0.0
    stride_grf_peaks: list[float] = field(default_factory=list)

    def add(self, info: dict) -> None:
        e = np.asarray(info["actual"]) - np.asarray(info["desired"])
        d = info["domain"]
        self.sq_err[d][0] += float(e[0] ** 2)
        self.sq_err[d][1] += float(e[1] ** 2)
        self.counts[d] += 1
        tau = np.asarray(info["torque"])
        self.torque_sq += tau**2
        self.torque_peak = np.maximum(self.torque_peak, np.abs(tau))
        self.steps += 1
        grf = info["grf_z"] / info["weight"]
        win = self._grf_window
        win.append(grf)
        if len(win) > max(int(round(GRF_WINDOW_S / info.get("dt", 0.005))), 1):
            win.pop(0)
        if info["event"] == "heel_strike":
            self.stride_starts.append(info["hip_x"])
            if info["strides"] >= 2:  # a completed stride after the first
                self.stride_grf_peaks.append(self._stride_grf_peak)
            self._stride_grf_peak = 0.0
        self._stride_grf_peak = max(self._stride_grf_peak, sum(win) / len(win))
        if info["strides"] >= 1:
            self.peak_grf = max(self.peak_grf, grf)

    def _rmse(self, joint: int, domains: tuple[str, ...]) -> float | None:
        n = sum(self.counts[d] for d in domains)
        if n == 0:
            return None
        return math.sqrt(sum(self.sq_err[d][joint] for d in domains) / n)

    def summary(self, info: dict, fell: bool) -> dict:
        rmse = {j: {"stance": self._rmse(k, ("stance",)), "swing": self._rmse(k, ("swing",)),
                    "all": self._rmse(k, ("stance", "swing"))} for k, j in enumerate(("knee", "ankle"))}
        dur = float(info["time"])
        dist = float(info["distance"])
        starts = self.stride_starts
        stride_len = float(np.mean(np.diff(starts))) if len(starts) >= 2 else None
        n = max(self.steps, 1)
        return {
            "fell": bool(fell), "strides": int(info["strides"]), "duration_s": dur, "distance_m": dist,
            "speed_mps": dist / dur if dur > 0 else 0.0, "stride_length_m": stride_len,
            "peak_grf_bw": float(np.median(self.stride_grf_peaks)) if self.stride_grf_peaks else None,
            "peak_grf_raw_bw": self.peak_grf if info["strides"] >= 1 else None, "rmse": rmse,
            "torque_rms": np.sqrt(self.torque_sq / n).tolist(), "torque_peak": self.torque_peak.tolist(),
            "clipped_steps": int(info["clipped"]), "qp_failures": int(info.get("qp_failures", 0)),
        }
