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
* ``positive_work_j``: prosthesis positive mechanical work ``Σ_j Σ_k max(τ_j ω_j, 0) Δt`` [J] (motor
  work put into the joints; negative work is not credited back); ``cost_of_transport`` =
  positive work / (body weight · distance) [dimensionless], ``None`` when the walker did not advance.
* ``gait_cycle``: per phase bin (``GAIT_BINS`` equal bins of the prosthesis phase s ∈ [0, 1)) the
  sample count and the sums / sums of squares of the knee and ankle angle, their references and the
  joint velocities — aggregated by :func:`prosthenv.evaluate.evaluate` into mean ± sd over strides
  (the thesis's Fig. 9.4 and the phase portraits).
* Policy diagnostics, when the policy reports them (attribute ``last_diagnostics`` after each
  ``predict``, see :mod:`prosthenv.baselines.base`): ``clf_relaxation_active`` — fraction of control
  steps whose CLF relaxation ζ > ``CLF_ACTIVE_TOL``; ``clf_violation_per_stride`` — mean over strides
  of the per-stride mean of ``max(0, V̇ + (γ/ε) V)``, with V̇ a backward difference of the policy's own
  CLF value (the quantity of thesis Figs. 7.5 / 8.5: the exponential-convergence bound the real
  closed loop violates); ``solve_time_us`` — p50 / p99 wall-clock time of the policy's optimisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

GRF_WINDOW_S = 0.02  # s, moving-average window of the force-plate-like vertical GRF
GAIT_BINS = 50  # phase bins of the gait-cycle curves
CLF_ACTIVE_TOL = 1e-6  # relaxation above this counts as "active"
GAIT_FIELDS = ("knee", "ankle", "knee_ref", "ankle_ref", "knee_vel", "ankle_vel")


def empty_gait_cycle() -> dict[str, list]:
    """Per-bin count and, per field of ``GAIT_FIELDS``, sums and sums of squares."""
    z = [0.0] * GAIT_BINS
    return {"n": [0] * GAIT_BINS, **{f"{k}_sum": list(z) for k in GAIT_FIELDS},
            **{f"{k}_sq": list(z) for k in GAIT_FIELDS}}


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
    positive_work: float = 0.0
    gait: dict[str, list] = field(default_factory=empty_gait_cycle)
    clf_steps: int = 0
    clf_active: int = 0
    _clf_prev_v: float | None = None
    _clf_stride: list[float] = field(default_factory=list)
    clf_stride_violation: list[float] = field(default_factory=list)
    solve_times_us: list[float] = field(default_factory=list)

    def add(self, info: dict, diagnostics: dict | None = None) -> None:
        e = np.asarray(info["actual"]) - np.asarray(info["desired"])
        d = info["domain"]
        self.sq_err[d][0] += float(e[0] ** 2)
        self.sq_err[d][1] += float(e[1] ** 2)
        self.counts[d] += 1
        tau = np.asarray(info["torque"])
        self.torque_sq += tau**2
        self.torque_peak = np.maximum(self.torque_peak, np.abs(tau))
        self.steps += 1
        dt = info.get("dt", 0.005)
        w = np.asarray(info["joint_velocity"])
        self.positive_work += float(np.sum(np.maximum(tau * w, 0.0))) * dt
        self._add_gait(info["phase"], info["actual"], info["desired"], w)
        if info["event"] == "heel_strike" and self._clf_stride:
            self.clf_stride_violation.append(float(np.mean(self._clf_stride)))
            self._clf_stride = []
        if diagnostics:
            self._add_diagnostics(diagnostics, dt)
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

    def _add_gait(self, s: float, actual, desired, vel) -> None:
        b = min(int(s * GAIT_BINS), GAIT_BINS - 1)
        g = self.gait
        g["n"][b] += 1
        for k, v in zip(GAIT_FIELDS, (actual[0], actual[1], desired[0], desired[1], vel[0], vel[1])):
            g[f"{k}_sum"][b] += float(v)
            g[f"{k}_sq"][b] += float(v) ** 2

    def _add_diagnostics(self, d: dict, dt: float) -> None:
        if "solve_time_us" in d:
            self.solve_times_us.append(float(d["solve_time_us"]))
        if "clf_relaxation" in d:
            self.clf_steps += 1
            self.clf_active += int(d["clf_relaxation"] > CLF_ACTIVE_TOL)
        if "clf_value" in d:
            V = float(d["clf_value"])
            if self._clf_prev_v is not None:
                self._clf_stride.append(max(0.0, (V - self._clf_prev_v) / dt + float(d["clf_rate"]) * V))
            self._clf_prev_v = V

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
            "positive_work_j": self.positive_work,
            "cost_of_transport": self.positive_work / (info["weight"] * dist) if dist > 0.1 else None,
            "clf_relaxation_active": self.clf_active / self.clf_steps if self.clf_steps else None,
            "clf_violation_per_stride": (float(np.mean(self.clf_stride_violation))
                                         if self.clf_stride_violation else None),
            "solve_time_us_p50": float(np.percentile(self.solve_times_us, 50)) if self.solve_times_us else None,
            "solve_time_us_p99": float(np.percentile(self.solve_times_us, 99)) if self.solve_times_us else None,
            "gait_cycle": self.gait,
        }
