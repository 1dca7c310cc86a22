"""``rmraic``: robust model-reference adaptive impedance control of a powered ankle (Heidarzadeh et al.
2019, "H19", Sec. 3, eqs. 11–23; ``../shared/reference/heidarzadeh-2019-azimi-2019.md`` §1.3), for
``prosthenv/TranstibialWalk-v0``.

Reference impedance model (eq. 11), integrated by the controller at the control rate:

    I_d (φ̈_m − φ̈_d) + C_d (φ̇_m − φ̇_d) + K_d (φ_m − φ_d) = τ_ext

with φ_d the reference ankle angle at the device's phase and τ_ext the ground moment about the ankle
(the insole's pitch moment). Law (eqs. 16–23) on the prosthesis model ``q = (x, y, θ, φ)``
(:func:`prosthenv.model.pinocchio_model.transtibial_prosthesis_model`):

    s   = (φ̇ − φ̇_m) + λ' (φ − φ_m)                                                   (19)
    v   = [ẋ, ẏ, θ̇, φ̇_m − λ'(φ − φ_m)],  v₁ = [0, 0, 0, φ̈_d − (C_d(φ̇−φ̇_d) + K_d(φ−φ_d) − τ_ext)/I_d
                                                        + λ'''²(φ − φ_m)]               (18)
    u_R = −γ̂ sat(s/Φ) − k₁ s / (s² + k₂)                                               (17)
    τ_ankle = Y(q, q̇, v₁, v) θ̂ + G_e + u_R                                              (16, 23)
    dθ̂/dt = −Γ Yᵀ s  (21),   dγ̂/dt = |s| outside the boundary layer |s| > Φ, 0 inside  (22)

``λ'''² = K_d/I_d − λ'²`` (the printed (A7)/(A14) have λ''² — a typo, see the reference notes); ẋ, ẏ do
not enter (the first two columns of C vanish) and are 0; θ, θ̇ are the socket IMU's pitch and rate.
The regressor is the Slotine–Li regressor of :mod:`prosthenv.baselines.regressor` (foot parameters and
the reflected motor inertia), ``θ̂(0) = 1.1 θ`` (H19: a 10 % initial error), ``γ̂(0) = 0``. ``G_e = 0``: our
device has no parallel spring (H19 gives no formula for theirs).

Published: I_d = 20, C_d = 120, K_d = 196.2, λ' = 3 (λ''' = 0.9), Γ = 50 I, Φ = 0.05 (``rmraic-h19``,
:data:`RMRAIC_H19`, with our k₁, k₂). H19 ran a continuous-time Simulink model with a computed-torque
human; on our 200 Hz device that walks with the virtual human, the published law falls within the
first stride. ``rmraic`` (the defaults of :class:`RMRAICConfig`) changes, each measured on S1:

* the measured ground moment τ_ext is fed forward (``τ −= τ_ext``): H19 treats ``Jᵀ F_e`` as a bounded
  disturbance that γ̂ sat(s/Φ) must dominate — ≈ 100 N·m in stance, i.e. a slope γ̂/Φ ≈ 2000 N·m·s/rad,
  unstable at 200 Hz on the swinging foot (J ≈ 0.11 kg·m², stable below ≈ 2J/Δt = 44); without it the
  ankle collapsed in the first stance;
* γ̂ is capped at 0.5 N·m (slope 10) and θ̂, γ̂ adapt in swing only, with Γ = 10⁻³ I: with Γ = 50 (and 1,
  0.05) the estimate diverged (‖θ̂ − θ‖/‖θ‖ = 4–2500) and the walker fell within 0–3 strides;
* a stiffer reference impedance I_d = 2, C_d = 40, K_d = 800 (λ' = 10, λ''' = 17.3, ζ = 0.71): with the
  published I_d = 20, K_d = 196.2 (0.5 Hz) the impedance model lets the ankle yield 0.2–0.3 rad from
  the reference under the stance moment (ankle RMSE 0.27 rad, falls by stride 5–10);
* k₁, k₂ (H19 gives none) as in :class:`RMRAICConfig`; the torque is clipped to the device limit; G_e = 0.

``rmraic-pushoff`` (:data:`RMRAIC_PUSHOFF`, ours) is ``rmraic`` with a different reference impedance model
in stance: eq. 11 about ``pushoff``'s two springs (:mod:`prosthenv.baselines.pushoff`) instead of the
reference trajectory,

    stance:  I_s φ̈_m + B φ̇_m + K(s) (φ_m − θ(s)) = τ_ext,   (K, θ) = (K_1, θ_1) for s < s_po, else (K_2, θ_2)

with ``pushoff``'s K_1, θ_1, K_2, θ_2, s_po and damping B; swing keeps eq. 11 about the reference. The
tracking law (eqs. 16–23) is H19's, so H19's tracking claim is measured against that model, with two changes in
stance (results/STATUS.md "Stop 40"):

* I_s is the drive chain's own inertia, the foot plus the motor's load-side inertia (``pushoff_inertia="drive"``,
  0.108 kg·m²; until stop 40 a fixed 0.2). With I_s equal to the inertia in the law's model, eq. 18's
  ``M τ_ext / I_s`` and the ground feed-forward ``−τ_ext`` cancel;
* eq. 18's ``λ'''² (φ − φ_m)`` term is dropped in stance (``stance_lam3=False``). With it the model's stiffness acts
  on φ_m instead of φ, and the stance torque becomes ``−τ_ext`` plus feedback on φ − φ_m: an integrator closed
  around the ground reaction, which a series spring's lag turns into a 12 Hz oscillation (stops 34, 36).

So the stance law renders the springs, ``τ ≈ −B φ̇ − K (φ − θ) + u_R``, and the ankle follows the model because it
is the model. The error dynamics become the model's own, ``I_s ë + B ė + K e = 0`` (modulo θ̂'s error and the
shank's acceleration).
``rmraic-pushoff-mode`` (:data:`RMRAIC_PUSHOFF_MODE`) takes ``pushoff-mode``'s springs instead (uphill: θ_1 + α
and a stronger push-off; ``obs_mode="intent"``, so no SEA); on level ground it equals ``rmraic-pushoff``.

With the SEA and the motor-torque action (``sea=True``) the law's model carries the motor's load-side inertia (below
the 15–21 Hz spring–motor mode the motor moves with the foot), and its ankle torque is the command of an inner
motor loop (:class:`SEAInnerLoop`): ``θ_L* = φ + atan(τ*/(K_s r²))`` (eq. 7 inverted), ``T_m = (τ* + k_p(θ_L* − θ_L)
+ k_d(φ̇ − θ̇_L)) / (η N)``. With ``sea_command="torque"`` the law's torque is the action, the device's loop
(:class:`prosthenv.sea.SpringTorqueLoop`) renders it, and the law's model is the bare foot.

At another control rate the law runs unchanged, except that the phase-rate low-pass of the reference
(:class:`prosthenv.baselines.desired.DesiredJoints`) is scaled with the control period
(``phase_rate_smoothing``). On a 1 kHz device loop (``control_hz=1000, human_hz=200``; H19 simulated in
continuous time) ``rmraic-pushoff`` follows its model to < 0.02 rad after the first stride
(``scripts/adaptation_report.py --control-hz 1000``; results/STATUS.md "Stop 32").

``mraic-grf`` (:data:`MRAIC_GRF`, ``law="a18"``) is H19's comparison controller, the earlier law of Azimi et al.
(2018) (H19 eqs. 25–29; ``../shared/reference/heidarzadeh-2019-azimi-2019.md`` §1.3, "Baseline"), on the same
reference model (eq. 28 = eq. 11, I_A, C_A, K_A) and regressor:

    s_A = ė + λ_A e,  e = φ − φ_m,   v_A = φ̇_m − λ_A e,   v̇_A = φ̈_m − λ_A ė                       (26)
    τ = Y(q, q̇, v_A, v̇_A) θ̂ + G_e − Jᵀ F_e − Γ_D sat(s_A / Φ_A)                                  (25)
    dθ̂/dt = −Γ_A Yᵀ s_Δ,   s_Δ = s_A − Φ_A sat(s_A / Φ_A)                                          (27)

with Jᵀ F_e the measured ground moment τ_ext (it "needs feedback of the GRFs", H19), no adaptive robust gain and
a dead zone in the adaptation. Published (:data:`RMRAIC_A18`, ``mraic-grf-a18``): Γ_D = 20, Φ_A = 0.1, λ_A = 3,
Γ_A = 0.01, I_A = 20, C_A = 120, K_A = 196.2. ``mraic-grf-pushoff`` takes ``pushoff``'s springs as its stance model.

Diagnostics: ``last_diagnostics["impedance_error"] = φ − φ_m`` (H19 Fig. 8's tracking error) and the
estimates θ̂, γ̂ in :attr:`param_log` every ``log_every`` steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import gymnasium as gym
import numpy as np
import pinocchio as pin

from prosthenv.baselines.regressor import SlotineLiRegressor, true_parameters
from prosthenv.baselines.desired import DesiredJoints
from prosthenv.baselines.pushoff import PUSHOFF, PUSHOFF_MODE, PushOffConfig, StanceSprings
from prosthenv.envs.observation import index
from prosthenv.model.pinocchio_model import transtibial_prosthesis_model
from prosthenv.reference import GaitReference
from prosthenv.sea import damped_drive_command, spring_deflection

LAW_NAMES = ("h19", "a18")
ANKLE_JOINT = 4  # Pinocchio joint id of the ankle in the transtibial prosthesis model
SMOOTHING_PERIOD = 0.005  # [s] the control period ``RMRAICConfig.phase_rate_smoothing`` is given for


@dataclass(frozen=True)
class RMRAICConfig:
    """H19's published numbers and our choices for what it leaves open (marked)."""

    inertia: float = 2.0  # I_d [kg·m²]; re-tuned (H19: 20), see RMRAIC_H19
    damping: float = 40.0  # C_d [kg·m²/s]; re-tuned (H19: 120)
    stiffness: float = 800.0  # K_d [kg·m²/s²]; re-tuned (H19: 196.2)
    lam: float = 10.0  # λ' = C_d / (2 I_d) [1/s]; re-tuned (H19: 3); λ''' = (K_d/I_d − λ'²)^½ = 17.3 (H19: 0.9)
    gamma: float = 1e-3  # Γ = γ I; re-tuned (H19: 50)
    boundary: float = 0.05  # Φ, boundary layer on s (H19)
    k1: float = 20.0  # ours: slope k₁/k₂ = 20 N·m·s/rad at s = 0, max |k₁ s/(s²+k₂)| = k₁/(2√k₂) = 10 N·m
    # (S1 seeds 0–1, 6 strides, max / RMS |φ − φ_m| after stride 1: k₁ = 10: 0.11 / 0.026; 20: 0.075 / 0.014;
    # 30 (k₂ 1.5): a fall; 40 (k₂ 2): 0.089 / 0.019 — the 200 Hz loop on the 0.11 kg·m² swinging foot
    # limits the slope to ≈ 2 J / Δt ≈ 44 N·m·s/rad)
    k2: float = 1.0  # ours
    gamma_max: float = 0.5  # ours: cap on γ̂ [N·m] (H19: none)
    ground_feedforward: bool = True  # ours: cancel the measured ground moment, τ −= τ_ext
    adapt_in_stance: bool = False  # ours: θ̂ and γ̂ adapt in swing only
    param_error: float = 0.10  # θ̂(0) = (1 + err) θ
    sea_kp: float = 0.0  # ours: SEA motor-angle loop [N·m/rad, load side]
    sea_kd: float = 20.0  # ours: spring deflection-rate damping [N·m·s/rad] (ζ ≈ 0.5–0.7 of the spring–motor
    # mode; S1 seeds 0–1 × 8 strides: 10 fell within 1–4 strides, 20 walked both, 30 fell at stride 1. Stop 40,
    # ``rmraic-pushoff``, S1 training seeds 108–143 × 10 strides, RMS |φ − φ_m| after stride 1 on flat ground /
    # sine falls of 36: 15 0.0188 / 18, 20 0.0189 / 14; on a 1 kHz loop (108–115) 15 fell 2 / 8, 25 0 / 8)
    log_every: int = 10
    phase_rate_smoothing: float = 0.2  # ours: DesiredJoints' phase-rate low-pass per 5 ms, scaled with Δt (below)
    pushoff: PushOffConfig | None = None  # ours: stance reference model = ``pushoff``'s springs and damping
    #: ours: I_s of that stance model [kg·m²], or "drive": the drive chain's own inertia, the foot about the ankle
    #: plus the motor's load-side inertia (0.108 kg·m²; the ankle's inertia below the SEA's spring–motor mode)
    pushoff_inertia: float | str = 0.2
    #: ours: H19 eq. 18's λ'''²(φ − φ_m) term in the stance model. With it the model's stiffness acts on φ_m, and with
    #: I_s equal to the ankle's inertia the stance law reduces to −τ_ext plus feedback on φ − φ_m (ground-moment
    #: cancellation); without it (``rmraic-pushoff``) the stiffness acts on φ and the law renders the springs.
    stance_lam3: bool = True
    #: "h19": RMRAIC, eqs. 16–23; "a18": the earlier controller of Azimi et al. 2018 (H19 eqs. 25–29) — the
    #: Slotine–Li reference acceleration φ̈_m − λ'(φ̇ − φ̇_m), the measured ground moment fed back (−Jᵀ F_e), a
    #: fixed robust gain Γ_D sat(s/Φ), and adaptation on the dead-zoned s_Δ = s − Φ sat(s/Φ) (module doc).
    law: str = "h19"
    gamma_d: float = 20.0  # Γ_D [N·m], the "a18" law's fixed robust gain (H19 Sec. 4.3)

    def __post_init__(self) -> None:
        if self.law not in LAW_NAMES:
            raise ValueError(f"RMRAIC law must be one of {LAW_NAMES}, got {self.law!r}")
        if self.law == "a18" and not self.ground_feedforward:
            raise ValueError("the a18 law feeds back the measured ground moment (−Jᵀ F_e, H19 eq. 25): "
                             "ground_feedforward must be True")
        if self.gamma_d < 0:
            raise ValueError(f"RMRAIC gamma_d must be >= 0, got {self.gamma_d}")
        if not 0.0 < self.phase_rate_smoothing <= 1.0:
            raise ValueError(f"RMRAIC phase_rate_smoothing must be in (0, 1], got {self.phase_rate_smoothing}")
        for k in ("inertia", "damping", "stiffness", "lam", "gamma", "boundary", "k2"):
            if getattr(self, k) <= 0:
                raise ValueError(f"RMRAIC {k} must be > 0, got {getattr(self, k)}")
        models = [(self.stiffness, self.inertia)]
        if self.pushoff is not None:
            if isinstance(self.pushoff_inertia, str):
                if self.pushoff_inertia != "drive":
                    raise ValueError(f"RMRAIC pushoff_inertia must be a number > 0 or 'drive', "
                                     f"got {self.pushoff_inertia!r}")
            elif self.pushoff_inertia <= 0:
                raise ValueError(f"RMRAIC pushoff_inertia must be > 0, got {self.pushoff_inertia}")
            else:
                models += [(k, self.pushoff_inertia) for k in self.pushoff.stiffnesses]
        check_reference_models(models, self.lam)


def check_reference_models(models: list[tuple[float, float]], lam: float) -> None:
    """Each (K_d, I_d) of the reference model must give H19's poles −λ' ± iλ''' (eqs. 12–14): K_d/I_d ≥ λ'²."""
    for k, i in models:
        if k / i < lam**2:
            raise ValueError(f"RMRAIC needs K_d/I_d >= λ'² (complex or double poles −λ' ± iλ''', eqs. 12–14); "
                             f"got K_d {k}, I_d {i}, λ' {lam}")


#: The earlier controller of Azimi et al. 2018 with the numbers H19 compared against (Sec. 4.3: Γ_D = 20, Φ_A = 0.1,
#: λ_A = 3, Γ_A = 0.01, I_A = 20, C_A = 120, K_A = 196.2), adapting in stance and swing.
RMRAIC_A18 = RMRAICConfig(law="a18", inertia=20.0, damping=120.0, stiffness=196.2, lam=3.0, gamma=0.01, boundary=0.1,
                          gamma_d=20.0, adapt_in_stance=True)

#: ``mraic-grf``: the a18 law with ``rmraic``'s re-tuned reference model (I_d 2, C_d 40, K_d 800, λ' 10), its Γ = 10⁻³ and
#: swing-only adaptation; A18's Γ_D = 20 and Φ = 0.1 (training seeds 100–103 × 10 strides, S1 flat: the published
#: numbers fell 4 / 4; the re-tuned model 1 / 4 adapting in stance too, 0 / 4 in swing only; results/STATUS.md "Stop 35").
MRAIC_GRF = replace(RMRAIC_A18, inertia=2.0, damping=40.0, stiffness=800.0, lam=10.0, gamma=1e-3, adapt_in_stance=False)
#: ``mraic-grf-pushoff``: ``mraic-grf`` whose stance reference model is ``pushoff``'s springs (as ``rmraic-pushoff``).
MRAIC_GRF_PUSHOFF = replace(MRAIC_GRF, pushoff=PUSHOFF)

#: H19's published numbers (Sec. 4.1–4.2) with our k₁, k₂ and none of our other changes.
RMRAIC_H19 = RMRAICConfig(inertia=20.0, damping=120.0, stiffness=196.2, lam=3.0, gamma=50.0, k1=10.0, k2=1.0,
                          gamma_max=math.inf, ground_feedforward=False, adapt_in_stance=True)

#: ``rmraic`` whose stance reference model is ``pushoff``'s two springs (ours; results/STATUS.md "Stop 28").
#: Since stop 40 its stance model has the drive's inertia and is rendered (no stance λ''' term; results/STATUS.md
#: "Stop 40": S1 training seeds 108–119 × 10 strides with the SEA in the loop, RMS |φ − φ_m| after stride 1
#: 0.0332 → 0.0173, the stiff drive 0.0076 → 0.0059).
RMRAIC_PUSHOFF = RMRAICConfig(pushoff=PUSHOFF, pushoff_inertia="drive", stance_lam3=False)
#: ``rmraic-pushoff`` whose stance model follows ``pushoff-mode``'s uphill rule (needs ``obs_mode="intent"``).
RMRAIC_PUSHOFF_MODE = replace(RMRAIC_PUSHOFF, pushoff=PUSHOFF_MODE)


def drive_inertia(model: pin.Model, device: Any) -> float:
    """The drive chain's inertia about the ankle [kg·m²]: the foot's (the ankle's diagonal of M(q), independent of q
    for the last joint of the chain) plus the motor's load-side inertia ``device.sea_inertia`` — the stiff drive's
    armature, or the SEA's motor, which moves with the foot below the spring–motor mode."""
    m = pin.crba(model, model.createData(), pin.neutral(model))[ANKLE_JOINT - 1, ANKLE_JOINT - 1]
    return float(m - model.armature[ANKLE_JOINT - 1] + device.sea_inertia)


class SEAInnerLoop:
    """Spring-moment command τ* → SEA motor torque (ours; H19 has no motor loop): the static motor torque
    of eq. 6 at rest, ``τ*/(η N)``, plus a motor-angle loop towards ``θ_L* = φ + atan(τ*/(K_s r²))`` (eq. 7
    inverted) and damping of the spring's deflection rate:
    ``T_m = (τ* + k_p (θ_L* − θ_L) + k_d (φ̇ − θ̇_L)) / (η N)``."""

    def __init__(self, env: gym.Env, config: RMRAICConfig, mode: str) -> None:
        self.p = env.unwrapped.device
        self.c = config
        self._i = (index("motor_angle", mode), index("motor_velocity", mode))

    def __call__(self, tau: float, phi: float, phi_dot: float, o: np.ndarray) -> float:
        p, c = self.p, self.c
        theta_cmd = phi + spring_deflection(p, tau)
        theta, omega = o[self._i[0]], o[self._i[1]]
        return damped_drive_command(p, tau + c.sea_kp * (theta_cmd - theta), phi_dot, omega, c.sea_kd)


class RMRAICPolicy:
    """Stateful (impedance-model state, θ̂, γ̂): :meth:`reset` every episode."""

    def __init__(self, env: gym.Env, config: RMRAICConfig | None = None) -> None:
        u = env.unwrapped
        if env.action_space.shape != (1,) or not hasattr(u, "device"):
            raise ValueError("rmraic controls a powered ankle: use prosthenv/TranstibialWalk-v0 "
                             f"(got action space {env.action_space})")
        self.config = c = config or RMRAICConfig()
        self.model = transtibial_prosthesis_model(u.controller_body_model)
        if getattr(u, "sea_enabled", False):
            # The law commands the SEA's motor: below the spring–motor mode (15–21 Hz) the motor moves with the
            # foot, so the law's rigid-body model carries its load-side inertia, as the stiff drive's armature.
            self.model.armature[ANKLE_JOINT - 1] = u.device.sea_inertia
        self.regressor = SlotineLiRegressor(self.model, (ANKLE_JOINT,))
        self.theta_true = true_parameters(self.model, (ANKLE_JOINT,))
        self.theta0 = (1.0 + c.param_error) * self.theta_true
        self.dt = float(u.dt)
        mode = u.obs_mode
        self._i = {n: index(n, mode) for n in ("ankle_angle", "ankle_velocity", "imu_pitch", "imu_pitch_rate",
                                                "insole_my", "domain")}
        # DesiredJoints' phase-rate low-pass is a gain per control step, chosen at 200 Hz: scaled with the control
        # period it keeps its ≈ 22 ms time constant, and the q̈_d pulse it passes at toe-off (the phase estimate's
        # jump counts as a rate) its size, at any rate. At 1 kHz the unscaled 0.2 made that pulse ≈ 17 × larger
        # and the swing model ran away (results/STATUS.md "Stop 32"). Exact (0.2) at 200 Hz.
        smoothing = min(1.0, c.phase_rate_smoothing * self.dt / SMOOTHING_PERIOD)
        self.desired = DesiredJoints(GaitReference(u.controller_body_model), self.dt, mode, smoothing=smoothing)
        self.sea = SEAInnerLoop(env, c, mode) if getattr(u, "sea_enabled", False) else None
        self._springs = StanceSprings(c.pushoff, mode) if c.pushoff is not None else None
        self.u_max = float(env.action_space.high[0])
        self.tau_max = float(u.device.torque_peak)
        drive = c.pushoff_inertia == "drive"
        self.stance_inertia = drive_inertia(self.model, u.device) if drive else float(c.pushoff_inertia)
        if drive and c.pushoff is not None:  # known only with the env; a number is checked by the config
            check_reference_models([(k, self.stance_inertia) for k in c.pushoff.stiffnesses], c.lam)
        self.reset()

    def reset(self) -> None:
        self.theta_hat = self.theta0.copy()
        self.gamma_hat = 0.0
        self.phi_m: float | None = None
        self.phi_m_dot = 0.0
        self.desired.reset()
        self._k = 0
        self.param_log: list[tuple[float, np.ndarray, float]] = []

    def _target(self, o: np.ndarray, springs: bool) -> tuple[float, float, float, float, float, float]:
        """The reference model of eq. 11, ``(φ_d, φ̇_d, φ̈_d, I_d, C_d, K_d)``: the reference at the device's phase
        with the configured impedance, or, with ``config.pushoff`` and in stance, ``pushoff``'s spring of the
        phase (a fixed equilibrium θ, stiffness K, its damping) with inertia :attr:`stance_inertia` when ``springs``
        (:meth:`_in_stance_model`, decided once per step by :meth:`predict`)."""
        c = self.config
        qd, vd, ad = self.desired(o)
        if not springs:
            return qd[1], vd[1], ad[1], c.inertia, c.damping, c.stiffness
        k, theta = self._springs(o)
        return theta, 0.0, 0.0, self.stance_inertia, c.pushoff.damping, k

    def _in_stance_model(self, o: np.ndarray) -> bool:
        """True while the reference model is the push-off springs (``config.pushoff``, in stance)."""
        return self._springs is not None and o[self._i["domain"]] > 0.5

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        c, i = self.config, self._i
        o = np.asarray(observation, dtype=np.float64)
        phi, phi_dot = o[i["ankle_angle"]], o[i["ankle_velocity"]]
        tau_ext = o[i["insole_my"]]
        springs = self._in_stance_model(o)
        phi_d, phi_d_dot, phi_d_dd, i_d, c_d, k_d = self._target(o, springs)
        if self.phi_m is None:  # the reference model starts where the ankle is
            self.phi_m, self.phi_m_dot = float(phi), float(phi_d_dot)
        em, em_dot = phi - self.phi_m, phi_dot - self.phi_m_dot
        s = em_dot + c.lam * em  # eq. 19 (a18: s_A, eq. 26)
        v4 = self.phi_m_dot - c.lam * em  # (a18: v_A)
        # The model's acceleration (eq. 11 / eq. 28) at its state.
        phi_m_dd = phi_d_dd + (tau_ext - c_d * (self.phi_m_dot - phi_d_dot) - k_d * (self.phi_m - phi_d)) / i_d
        if c.law == "a18":
            v1_4 = phi_m_dd - c.lam * em_dot  # v̇_A (Slotine–Li)
        else:
            v1_4 = phi_d_dd - (c_d * (phi_dot - phi_d_dot) + k_d * (phi - phi_d) - tau_ext) / i_d  # eq. 18
            if c.stance_lam3 or not springs:  # λ''' as in the text; (A7)/(A14) print λ''
                v1_4 += (k_d / i_d - c.lam**2) * em
        q = np.array([0.0, 0.0, o[i["imu_pitch"]], phi])
        qdot = np.array([0.0, 0.0, o[i["imu_pitch_rate"]], phi_dot])
        v = qdot.copy()
        v[3] = v4
        Y = self.regressor(q, qdot, v, np.array([0.0, 0.0, 0.0, v1_4]))[0]
        sat = min(max(s / c.boundary, -1.0), 1.0)
        if c.law == "a18":
            u_r = -c.gamma_d * sat  # eq. 25
        else:
            u_r = -self.gamma_hat * sat - c.k1 * s / (s * s + c.k2)  # eq. 17
        tau = Y @ self.theta_hat + u_r  # eqs. 16, 23 (G_e = 0)
        if c.ground_feedforward:
            tau -= tau_ext
        tau = float(np.clip(tau, -self.tau_max, self.tau_max))
        # Adaptation (eqs. 21–22), then the reference model (eq. 11) one step ahead.
        if c.adapt_in_stance or o[i["domain"]] < 0.5:
            if c.law == "a18":  # eq. 27: on s_Δ = s − Φ sat(s/Φ), zero inside the boundary layer
                self.theta_hat = self.theta_hat - self.dt * c.gamma * Y * (s - c.boundary * sat)
            else:
                self.theta_hat = self.theta_hat - self.dt * c.gamma * Y * s
                if abs(s) > c.boundary:
                    self.gamma_hat = min(self.gamma_hat + self.dt * abs(s), c.gamma_max)
        self.phi_m_dot += self.dt * phi_m_dd
        self.phi_m += self.dt * self.phi_m_dot
        if self._k % c.log_every == 0:
            self.param_log.append((self._k * self.dt, self.theta_hat.copy(), self.gamma_hat))
        self._k += 1
        self.last_diagnostics = {"impedance_error": float(em), "gamma_hat": self.gamma_hat}
        cmd = self.sea(tau, phi, phi_dot, o) if self.sea is not None else tau
        return np.array([np.clip(cmd, -self.u_max, self.u_max)], dtype=np.float32), state
