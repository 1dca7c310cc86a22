"""The model-based adaptive / robust controllers of Azimi et al. 2019 (IEEE TSMC, "A19") and their
comparison baselines, on our transfemoral prosthesis — one implementation, configured by the law.

Common definitions (A19 Sec. III; ``../shared/reference/heidarzadeh-2019-azimi-2019.md`` §2.4), on the
prosthesis subsystem ``q_p = (x, z, pitch of the socket, knee, ankle)`` (:func:`prosthesis_model`):

    e = q_p − q_d,   s = ė + Λ e,   v = q̇_d − Λ e               (A19 eq. 12)
    Y(q, q̇, v, v̇) p = M v̇ + C(q, q̇) v + g                       (Slotine–Li regressor, Remark 2)

Laws (on the knee row, as in A19, whose ankle is a PD made passive — ours is the `pd` baseline's ankle
PD by default; ``ankle="law"`` applies the law to the ankle row too):

* ``adc``  — ``u = Y p̂ − K_d s``,            ``dp̂/dt = −γ⁻¹ Yᵀ s``                     (eq. 13)
* ``rsac`` — ``u = Y p̂ − K_d sat(s/φ)``,     ``dp̂/dt = −γ⁻¹ Yᵀ s_Δ``, ``s_Δ = s − φ sat(s/φ)`` (eqs. 20–22;
  no adaptation inside the boundary layer)
* ``aic``  — ``s_I = ė + 2Λe + Λ²∫e``, ``v_I = q̇_d − 2Λe − Λ²∫e``, ``u = Y(q, q̇, v_I, v̇_I) p̂ − K_d s_I``,
  ``dp̂/dt = −γ⁻¹ Yᵀ s_I``                                                            (eqs. 31–33)
* ``rsc``  — ``u = Y p₀ − K_d sat(s/φ)``, fixed best prior estimate p₀                (eq. 36)
* ``rpc``  — ``u = Y (p₀ + δp) − K_d s`` with the robust passivity-based switching term of Spong
  (1992), ``δp = −ρ Yᵀs / max(‖Yᵀs‖, ε)`` (eq. 38: A19 defers the law to its ref. [20]; the form is
  our choice, see :class:`AdaptiveConfig`)

The socket coordinates are driven by the human (A19 sets them to their desired values): their error is
zero, ``v = q̇`` and ``v̇ = q̈`` there, with q̈ of the socket from the IMU (accelerometer + finite-
differenced gyro; ``socket_accel=False`` takes it as 0, as H19's eq. 18 does). The socket's linear
position and velocity do not enter (Galilean invariance) and are set to zero.

Regressor: :class:`~prosthenv.baselines.regressor.SlotineLiRegressor` (Pinocchio's joint-torque regressor with
Christoffel-symbol Coriolis terms). The parameters are those of the shank and foot (the only bodies the knee and
ankle rows see) plus the reflected motor inertias: 22 entries, of which the planar motion excites 10.

Gains: A19 Table II (simulation column), per domain (stance / swing from the device's domain
estimate), as the defaults in :data:`LAWS`; the initial estimate is deliberately off by
``param_error`` (A19 starts with a 10 % error): ``p̂(0) = (1 + param_error) p`` of the controller's
body model. The estimate history is logged every ``log_every`` steps (:attr:`param_log`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import gymnasium as gym
import numpy as np

from prosthenv.baselines.desired import DesiredJoints
from prosthenv.baselines.pd import PDConfig
from prosthenv.baselines.regressor import SlotineLiRegressor, true_parameters
from prosthenv.envs.observation import index
from prosthenv.model.pinocchio_model import prosthesis_model
from prosthenv.params import GRAVITY
from prosthenv.reference import GaitReference

NQ = 5
POWERED = slice(3, 5)  # knee, ankle rows / columns of the subsystem


@dataclass(frozen=True)
class DomainGains:
    """Per-domain gains (diagonal, the same for knee and ankle as in A19's ``λI``): ``lam`` Λ [1/s],
    ``kd`` K_d [N·m·s/rad], ``gamma`` γ (adaptation gain is γ⁻¹; ``inf``: no adaptation), ``phi`` φ
    boundary-layer width on s [rad/s] (0: none)."""

    lam: float
    kd: float
    gamma: float = math.inf
    phi: float = 0.0


@dataclass(frozen=True)
class AdaptiveConfig:
    """One place for every number of the adaptive family (A19 Table II; our choices marked)."""

    law: str
    stance: DomainGains
    swing: DomainGains
    param_error: float = 0.10  # p̂(0) = (1 + err) p  (A19/H19: 10 % initial error)
    socket_accel: bool = False  # feed the IMU's socket acceleration into v̇ (default False: 0, as H19 — the IMU-based estimate made swing tracking worse, measured)
    rpc_rho: float = 0.10  # RPC: bound on ‖p̃‖ as a fraction of ‖p₀‖ (ours: the 10 % error)
    rpc_eps: float = 1.0  # RPC: switching width of ‖Yᵀs‖ (ours; A19 prints an unplaceable "10000")
    integral_limit: float = 0.05  # AIC: |∫e dt| clamp [rad·s] (ours; anti-windup)
    accel_smoothing: float = 0.1  # low-pass of the socket acceleration estimate (ours)
    log_every: int = 10  # control steps between logged estimates
    ankle: str = "pd"  # "pd": the ankle is the `pd` baseline's PD (as A19's hardware); "law": the ankle too
    kd_scaling: str = "per-step"  # how K_d follows the control period: "per-step", "faster" or "none" (:meth:`gains_at`)
    swing_lam_scaling: str = "slower"  # how the swing Λ follows a slower control period: "slower" or "none" (:meth:`gains_at`)

    def __post_init__(self) -> None:
        if self.law not in LAW_NAMES:
            raise ValueError(f"unknown adaptive law {self.law!r}; allowed: {LAW_NAMES}")
        for name, g in (("stance", self.stance), ("swing", self.swing)):
            if g.lam <= 0 or g.kd <= 0 or g.gamma <= 0 or g.phi < 0:
                raise ValueError(f"{name} gains need lam > 0, kd > 0, gamma > 0, phi >= 0; got {g}")
        if self.ankle not in ("pd", "law"):
            raise ValueError(f"ankle must be 'pd' or 'law', got {self.ankle!r}")
        if self.kd_scaling not in KD_SCALINGS:
            raise ValueError(f"kd_scaling must be one of {KD_SCALINGS}, got {self.kd_scaling!r}")
        if self.swing_lam_scaling not in LAM_SCALINGS:
            raise ValueError(f"swing_lam_scaling must be one of {LAM_SCALINGS}, got {self.swing_lam_scaling!r}")
        if self.law in ("rsac", "rsc") and (self.stance.phi <= 0 or self.swing.phi <= 0):
            raise ValueError(f"{self.law} needs a boundary layer phi > 0 in both domains")

    def gains_at(self, dt: float) -> dict[bool, DomainGains]:
        """Per-domain gains at the control period ``dt`` [s], keyed by ``stance`` (exactly the tabled gains at
        200 Hz, :data:`GAINS_TUNED_DT`). :attr:`kd_scaling` "per-step": K_d · GAINS_TUNED_DT / dt on any loop,
        so that K_d·Δt/J, the knee loop's per-step damping, is the one tuned; "faster": the same on a loop
        faster than 200 Hz only (K_d as tabled on a slower one); "none": K_d as tabled.
        :attr:`swing_lam_scaling` "slower": on a loop slower than 200 Hz the swing Λ · GAINS_TUNED_DT / dt, so that
        Λ·Δt, the per-step damping of the law's inertial term ``M v̇_r ∋ −M Λ ė`` (A19 eq. 12), is the one tuned
        (:data:`LAM_SCALINGS`); as tabled on a faster loop and in stance; "none": as tabled."""
        if dt <= 0.0:
            raise ValueError(f"control period must be > 0, got {dt}")
        r = GAINS_TUNED_DT / dt
        gains = {True: self.stance, False: self.swing}
        if not (self.kd_scaling == "none" or (self.kd_scaling == "faster" and r <= 1.0)):
            gains = {stance: replace(g, kd=g.kd * r) for stance, g in gains.items()}
        if self.swing_lam_scaling == "slower" and r < 1.0:
            gains[False] = replace(gains[False], lam=gains[False].lam * r)
        return gains

    def phase_rate_smoothing_at(self, dt: float) -> float:
        """``DesiredJoints``' phase-rate low-pass gain per control step at the period ``dt`` [s]: 0.2 (its
        default, tuned at 200 Hz) on a loop as slow as 200 Hz or slower, 0.2 · Δt / Δt₀ on a faster one, so the
        low-pass keeps its ≈ 22 ms time constant and the swing-start q̈_d pulse its size (unscaled, a 1 kHz
        loop makes that pulse ≈ 17 × larger: results/STATUS.md "Stop 32", "Stop 34")."""
        return PHASE_RATE_SMOOTHING * min(dt / GAINS_TUNED_DT, 1.0)


LAW_NAMES = ("adc", "rsac", "aic", "rsc", "rpc")
KD_SCALINGS = ("per-step", "faster", "none")
LAM_SCALINGS = ("slower", "none")
"""How the swing Λ follows the control period (:attr:`AdaptiveConfig.swing_lam_scaling`). With K_d scaled per step,
``aic`` and ``rsac`` still fell on the thesis's 166 Hz loop, and the sensors are not why: S1 training seeds 100–109 ×
100 strides (``python scripts/adaptive_sweep.py --law L --seed 100 --episodes 10 --strides 100 --env-kwargs ...``),
falls with the tabled swing Λ: 166 Hz with ideal sensors ``aic`` 5/10, ``rsac`` 7/10; 200 Hz with the realistic
sensors 0/10 and 0/10. The law's inertial term ``M v̇_r`` carries ``−M Λ ė``, a damping whose per-step size is Λ·Δt;
"slower" keeps it (swing Λ × 200 Hz / rate: at 166 Hz ``aic`` 30 → 25, ``rsac`` 40 → 33.3). On
``TransfemoralWalkRealistic-v0`` (166 Hz and the sensors), same seeds, falls / knee RMSE, tabled → "slower":
``aic`` 10/10 → 0/10 / 0.0155, ``rsac`` 6/10 → 2/10 / 0.0337 (a fixed Λ 20 / 25 instead: 0/10 / 0.0164, 1/10; Λ·Δt²
kept instead: 0/10 / 0.0178, 2/10). The cost: on S2 (same env and seeds) ``rsac`` walks either way and tracks worse
with the rule (0/10 / 0.0209 tabled, 0/10 / 0.0314 scaled). Stance keeps its Λ: lowering the swing Λ alone removes
the falls. ``adc`` keeps
its swing Λ ("none"): it walks those seeds either way and tracks better as tabled (0/10 / 0.0240 against 0/10 /
0.0255). ``rsc`` and ``rpc`` keep theirs, as they keep their K_d on a slower loop (:data:`GAINS_TUNED_DT`): both walk
the realistic suite without a fall (results/STATUS.md "Stop 39")."""
PHASE_RATE_SMOOTHING = 0.2  # DesiredJoints' phase-rate low-pass per 5 ms control step (its default)

GAINS_TUNED_DT = 1.0 / 200.0
"""Control period the gains below were tuned at (Table II's and our re-tunes). There the knee loop's
per-step damping K_d·Δt/J is close to the discrete-time limit: at the thesis's 166 Hz the same K_d makes
the knee torque alternate sign from step to step. High-frequency knee torque, ``python scripts/rate_probe.py
--loop ideal --control-hz 166.667 --seeds 0-1 --strides 3``: ``aic`` 40 N·m and ``rsac`` 45 N·m (200 Hz:
5 and 6), and ``aic`` falls on 3 of 3 training seeds even with ideal sensors. ``kd_scaling="per-step"`` multiplies
K_d by Δt₀/Δt (at 200 Hz exactly 1; γ, φ kept — scaling Λ in both domains as well tracked worse and fell more; the swing Λ alone: :data:`LAM_SCALINGS`, stop 39): ``aic`` 15,
``rsac`` 10 N·m. On ``TransfemoralWalkRealistic-v0`` (166 Hz, the thesis's sensors), S1 training seeds
100–114 × 30 strides, falls without / with it: ``aic`` 14 / 2, ``rsac`` 10 / 4, ``adc`` 2 / 2. Two laws keep
their K_d because it is not where their chatter comes from, which is the same at 200 Hz: ``rsc``, whose
saturated feedback K_d·sat(s/φ) is bounded at any rate (17–23 N·m at 166 and 200 Hz, scaled or not; falls
0 / 1, and scaled it tracked worse: knee 0.040 against 0.029 rad), and ``rpc``, whose high-frequency
torque is its switching term (27 N·m at 200 Hz, and at 166 Hz scaled or not; falls 10 / 3 over 30 strides
but 6 / 6 of 8 over 100; ``results/STATUS.md``, stop 25). On a *faster* loop ``rpc`` scales its K_d
(``kd_scaling="faster"``) and ``rsc`` must keep its own (``"none"``): 1 kHz device loop, human at 200 Hz, S1
training seeds 100–104 × 20 strides, falls tabled / scaled: ``rpc`` 4 / 0, ``rsc`` 0 / 3 (with the scaled
phase-rate low-pass, :meth:`AdaptiveConfig.phase_rate_smoothing_at`; results/STATUS.md "Stop 34"). With ``rpc``'s
re-tuned swing Λ (:data:`RPC_SWING_LAM`, stop 38) the tabled K_d walks those five too (0 / 5, as scaled); the
scaling is kept, as the per-step rule the other laws follow."""

STANCE_GAMMA = 1000.0
"""Re-tuned stance γ of ADC / RSAC / AIC (Table II: 0.01 / 0.1 / 0.1; now equal to the published swing
γ). With Table II's values the estimate diverged within 1–3 strides on S1 (‖p̂ − p‖/‖p‖ reached 10³–10⁴,
then a fall): the stance knee row also carries the unmodelled ground reaction (A19's point-foot model
with a passive ankle has none in its knee row), which the gradient law integrates as parameter error.
Sweep on S1 seed 0, 20 strides, stance γ ∈ {1, 10, 100, 1000, ∞}: 1 and 10 fell for all three laws; 100
walked 20 strides but drifted over 40 (ADC seed 1: error 1.5 → fall at stride 11; AIC 1/5 seeds fell);
1000 kept the drift slow (ADC seed 1: error 0.11 → 0.17 over 40 strides, no fall)."""
RSAC_STANCE_GAMMA = 100.0
"""RSAC adapts only outside its boundary layer, so a faster stance law does not drift: with 100 it
walked S1 seeds 0–4 × 40 strides without a fall (knee 0.025 rad); with 1000, seed 1 fell at stride 28."""

AIC_STANCE_GAMMA = 10000.0
"""AIC's stance γ, re-tuned again with the 200 Hz human: its integral term drives the stance estimate
further than ADC's, and at 1000 it diverged on some seeds (benchmark S1 seed 1: 3.55× the parameter error,
a fall at stride 12). Chosen on training seeds only (S1, seeds 100–109 × 40 strides; falls / knee RMSE):
γ 300 → 9/10, 1000 → 3/10 / 0.050, 3000 → 1/10 / 0.023, **10000 → 0/10 / 0.024**; the benchmark seeds
were run once, afterwards (``results/STATUS.md``)."""

AIC_SWING_GAMMA = 10000.0
"""AIC's swing γ (Table II: 1000, kept for ADC and RSAC). Over the full suite's 100 strides AIC fell on every
S1 training seed with the published swing value, with its stance adaptation on or off (seeds 100–109 × 100
strides: stance γ 10000 → 10/10 falls, stance γ ∞ → 10/10, strides 39–67; ‖p̂ − p‖/‖p‖ 0.6–5.7 at the
fall), and walked every one with no adaptation at all (seeds 100–105: 0/6): the *swing* estimate drifts.
Chosen on training seeds only (stance γ 10000; seeds 100–109 × 100 strides, falls / knee RMSE): swing γ
1000 → 10/10 / 0.055, 3000 → 2/10 / 0.035, **10000 → 1/10 / 0.024**, 30000 → 3/10 / 0.029; over 40 strides
(seeds 100–119) 10000 falls 2/20 (knee 0.0287), as the published 1000 did (2/20, 0.0273)."""

RPC_SWING_LAM = 20.0
"""RPC's swing Λ (Table II: 10; its K_d 20 kept). With the published Λ the swing knee lands more and more flexed
as a walk goes on (0.01 → 0.6 rad at the prosthetic heel strike by stride 12, S1 seed 109), the toe scuffs in
pre-swing and the walker slows until the knee buckles: benchmark seed 0 fell at stride 10 (stop 37). Chosen on
training seeds only (S1, seeds 100–119 × 40 strides; falls / knee RMSE): Λ 10 → 2/20 / 0.049, 15 → 0/20 / 0.041,
**20 → 0/20 / 0.038**, 25 → 0/20 / 0.034, 30 → 2/20 / 0.034 (K_d 40 instead: 10/20; Λ 20 with K_d 40: 2/20;
ε 10: 1/20; ρ 0.05: 14/20). 20 is the middle of the fall-free range. Checked on training seeds, Λ 10 → 20: seeds
100–109 × 100 strides 1/10 → 0/10 falls (knee 0.050 → 0.038); S2 seeds 100–109 × 40 strides 0/10 → 0/10 (0.036
→ 0.031); the 166 Hz realistic env, S1 seeds 100–119 × 30 strides, 16/20 → 4/20 (results/STATUS.md "Stop 38")."""

#: A19 Table II, simulation column (stance, non-stance), stance γ of the adaptive laws and AIC's swing γ re-tuned
#: (above), RPC's swing Λ re-tuned (:data:`RPC_SWING_LAM`); K_d rate-scaled except for ``rsc`` and ``rpc``
#: (:data:`GAINS_TUNED_DT`).
LAWS: dict[str, AdaptiveConfig] = {
    "adc": AdaptiveConfig("adc", DomainGains(40.0, 40.0, STANCE_GAMMA), DomainGains(40.0, 40.0, 1000.0),
                          swing_lam_scaling="none"),
    "rsac": AdaptiveConfig("rsac", DomainGains(40.0, 100.0, RSAC_STANCE_GAMMA, 2.0), DomainGains(40.0, 100.0, 1000.0, 2.0)),
    "aic": AdaptiveConfig("aic", DomainGains(30.0, 40.0, AIC_STANCE_GAMMA), DomainGains(30.0, 40.0, AIC_SWING_GAMMA)),
    "rsc": AdaptiveConfig("rsc", DomainGains(50.0, 50.0, math.inf, 0.5), DomainGains(30.0, 30.0, math.inf, 0.5),
                          kd_scaling="none", swing_lam_scaling="none"),
    "rpc": AdaptiveConfig("rpc", DomainGains(30.0, 40.0), DomainGains(RPC_SWING_LAM, 20.0), kd_scaling="faster",
                          swing_lam_scaling="none"),
}


def sat(x: np.ndarray) -> np.ndarray:
    return np.clip(x, -1.0, 1.0)


class AdaptivePolicy:
    """Stateful (parameter estimate, integral): :meth:`reset` every episode restarts from p̂(0)."""

    def __init__(self, env: gym.Env, config: AdaptiveConfig) -> None:
        self.config = config
        u = env.unwrapped
        self.model = prosthesis_model(u.controller_body_model)
        self.regressor = SlotineLiRegressor(self.model)
        self.p_true = true_parameters(self.model)
        self.p0 = (1.0 + config.param_error) * self.p_true
        self._p_norm = float(np.linalg.norm(self.p_true))
        self._rpc_rho = config.rpc_rho * float(np.linalg.norm(self.p0))  # RPC bound ρ on ‖p̃‖
        self.dt = float(u.dt)
        self._gains = config.gains_at(self.dt)
        mode = getattr(u, "obs_mode", "prosthesis")
        names = ("knee_angle", "ankle_angle", "knee_velocity", "ankle_velocity", "imu_pitch", "imu_pitch_rate",
                 "imu_acc_x", "imu_acc_z", "domain")
        self._i = {n: index(n, mode) for n in names}
        self.desired = DesiredJoints(GaitReference(u.controller_body_model), self.dt, mode,
                                     smoothing=config.phase_rate_smoothing_at(self.dt))
        self.u_max = np.asarray(env.action_space.high, dtype=float)
        pd = PDConfig()
        self._pd_gains = {True: (pd.kp_stance[1], pd.kd_stance[1]), False: (pd.kp_swing[1], pd.kd_swing[1])}
        self.reset()

    def reset(self) -> None:
        self.p_hat = self.p0.copy()
        self.integral = np.zeros(2)
        self.desired.reset()
        self._acc = np.zeros(3)
        self._prev_rate: float | None = None
        self._stance: bool | None = None
        self._k = 0
        self.param_log: list[tuple[float, np.ndarray]] = []

    def _socket_acceleration(self, o: np.ndarray) -> np.ndarray:
        """World-frame (ẍ, z̈, θ̈) of the socket: accelerometer specific force + gravity, gyro rate diff."""
        i = self._i
        th, rate = o[i["imu_pitch"]], o[i["imu_pitch_rate"]]
        c, s = math.cos(th), math.sin(th)
        fx, fz = o[i["imu_acc_x"]], o[i["imu_acc_z"]]
        a = np.array([c * fx + s * fz, -s * fx + c * fz - GRAVITY,
                      0.0 if self._prev_rate is None else (rate - self._prev_rate) / self.dt])
        self._prev_rate = rate
        self._acc += self.config.accel_smoothing * (a - self._acc)
        return self._acc

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        c, i = self.config, self._i
        o = np.asarray(observation, dtype=np.float64)
        stance = bool(o[i["domain"]] > 0.5)
        if stance != self._stance:
            self.integral[:] = 0.0  # AIC: the integral restarts with each domain (ours)
            self._stance = stance
        g = self._gains[stance]
        qj = np.array([o[i["knee_angle"]], o[i["ankle_angle"]]])
        vj = np.array([o[i["knee_velocity"]], o[i["ankle_velocity"]]])
        qd, vd, ad = self.desired(o)
        e, ed = qj - qd, vj - vd
        acc = self._socket_acceleration(o) if c.socket_accel else np.zeros(3)
        if c.law == "aic":
            self.integral = np.clip(self.integral + e * self.dt, -c.integral_limit, c.integral_limit)
            s = ed + 2.0 * g.lam * e + g.lam**2 * self.integral
            vr = vd - 2.0 * g.lam * e - g.lam**2 * self.integral
            vr_dot = ad - 2.0 * g.lam * ed - g.lam**2 * e
        else:
            s = ed + g.lam * e
            vr, vr_dot = vd - g.lam * e, ad - g.lam * ed
        q = np.array([0.0, 0.0, o[i["imu_pitch"]], qj[0], qj[1]])
        qdot = np.array([0.0, 0.0, o[i["imu_pitch_rate"]], vj[0], vj[1]])
        v = qdot.copy()
        v[POWERED] = vr
        a = np.concatenate([acc, vr_dot])
        Y = self.regressor(q, qdot, v, a)

        if c.law in ("rsac", "rsc"):
            feedback = g.kd * sat(s / g.phi)
            s_adapt = s - g.phi * sat(s / g.phi)  # s_Δ (zero inside the layer)
        else:
            feedback, s_adapt = g.kd * s, s
        p = self.p_hat
        if c.law == "rpc":
            w = Y.T @ s
            p = self.p0 - self._rpc_rho * w / max(float(np.linalg.norm(w)), c.rpc_eps)
        tau = Y @ p - feedback
        if c.ankle == "pd":  # the law drives the knee only; adaptation sees the knee row only
            kp, kd = self._pd_gains[stance]
            tau[1] = kp * (qd[1] - qj[1]) + kd * (vd[1] - vj[1])
            s_adapt = s_adapt * np.array([1.0, 0.0])
        if c.law in ("adc", "rsac", "aic") and math.isfinite(g.gamma):
            self.p_hat = self.p_hat - (self.dt / g.gamma) * (Y.T @ s_adapt)
        if self._k % c.log_every == 0:
            self.param_log.append((self._k * self.dt, self.p_hat.copy()))
        self._k += 1
        err = float(np.linalg.norm(self.p_hat - self.p_true)) / self._p_norm
        self.last_diagnostics = {"param_error": err}
        return np.clip(tau, -self.u_max, self.u_max).astype(np.float32), state


def make_adaptive(law: str, **overrides: Any):
    """Factory ``env -> AdaptivePolicy`` for the registry (``overrides`` replace config fields)."""
    cfg = replace(LAWS[law], **overrides) if overrides else LAWS[law]
    return lambda env: AdaptivePolicy(env, cfg)
