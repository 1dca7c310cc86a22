"""``pd``: PD tracking of the prosthesis reference — the thesis's "PD control" baseline (Sec. 3.9).

``u_j = K_p,j(domain) · (q_j^d(s) − q_j) + K_d,j(domain) · (q̇_j^d(s) − q̇_j)`` for j ∈ {knee, ankle},
with the desired angle and velocity at the estimated phase s taken from the observation (the device
computes them from its own phase estimate) and domain-dependent gains. The thesis gives no gains;
ours (below) were chosen for the AMPRO3-like device (reflected inertia ≈ 0.14 / 0.31 kg·m²):
swing gains give a ≈ 4 Hz knee bandwidth, the stance knee gain holds the loaded knee within a few
degrees, and the stance ankle is deliberately soft (400 N·m/rad): with the state-based phase a stiff
ankle (≥ 800) turned the late-stance plantarflexion reference into an over-strong push-off that drove
the walker 25–40 % above the target speed and into falls (measured, see results/STATUS.md).
No gravity compensation or feedforward (the thesis's PD is "traditional").

``pd-mode`` (:data:`PD_MODE`): the same PD tracking the *terrain-appropriate* reference — the level
reference from the observation plus the adaptation offsets of :mod:`prosthenv.adaptation`
(``leg_offsets``) for the prosthesis's and the sound leg's current steps and the ramp ground angle that
an intent-recognition front end reports (``obs_mode="intent"``) — with a mode-scheduled stance ankle:
800 N·m/rad while the terrain mode is level (flat, rough, the sine profile, every surface), `pd`'s 400 on
ramps and stairs (stop 23, chosen on training seeds; results/STATUS.md "Stop 23").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from prosthenv.adaptation import TerrainContext, leg_offsets, leg_velocity_offsets
from prosthenv.envs.observation import INTENT_FIELDS, index


@dataclass(frozen=True)
class PDConfig:
    """Gains per domain: (knee, ankle) in N·m/rad and N·m·s/rad."""

    kp_stance: tuple[float, float] = (1500.0, 400.0)
    kd_stance: tuple[float, float] = (30.0, 10.0)
    kp_swing: tuple[float, float] = (250.0, 150.0)
    kd_swing: tuple[float, float] = (12.0, 6.0)
    mode_aware: bool = False  # pd-mode: track the terrain-appropriate reference (needs obs_mode="intent")
    #: Stance gains while the reported terrain mode is level (mode-aware only; None: ``kp_stance``).
    kp_stance_level: tuple[float, float] | None = None


PD_MODE = PDConfig(mode_aware=True, kp_stance_level=(1500.0, 800.0))
"""``pd-mode``: a stiffer stance ankle on level ground. S1, ±2 cm rough ground, training seeds 100–139 ×
30 strides: 9/40 falls with 400, 5/40 with 600, 2/40 with 800; on 10 training seeds × 30 strides 800 was
fall-free on flat, grass, the sine profile (400: 1/10), track, rubber floor and sidewalk, and on flat S1 and
S2 × 100 strides (6 training seeds each; 1.36 / 1.30 m/s), but fell 1/10 on −8° and on +3° (400: 0/10), so
ramps and stairs keep 400."""


class PDPolicy:
    """Stateless PD tracking; parameters in :class:`PDConfig`."""

    def __init__(self, env: gym.Env, config: PDConfig | None = None) -> None:
        self.config = config or PDConfig()
        mode = getattr(env.unwrapped, "obs_mode", "prosthesis")
        self._i_q = [index("knee_angle", mode), index("ankle_angle", mode)]
        self._i_v = [index("knee_velocity", mode), index("ankle_velocity", mode)]
        self._i_qd = [index("knee_desired", mode), index("ankle_desired", mode)]
        self._i_vd = [index("knee_desired_velocity", mode), index("ankle_desired_velocity", mode)]
        self._i_dom = index("domain", mode)
        c = self.config
        self._gains = {True: (np.array(c.kp_stance), np.array(c.kd_stance)),
                       False: (np.array(c.kp_swing), np.array(c.kd_swing))}
        self._kp_level = np.array(c.kp_stance_level if c.kp_stance_level is not None else c.kp_stance)
        if c.kp_stance_level is not None and not c.mode_aware:
            raise ValueError("kp_stance_level needs mode_aware=True (the terrain mode decides when it applies)")
        self._low, self._high = env.action_space.low, env.action_space.high
        # Ankle-only devices (TranstibialWalk-v0): the action is the last joint, the ankle.
        self._joints = slice(2 - env.action_space.shape[0], 2)
        if getattr(env.unwrapped, "sea_enabled", False):
            raise ValueError("pd commands joint torques; with sea=True the action is the SEA motor torque — pass "
                             "sea_command='torque' (the device's spring-torque loop) or use rmraic")
        if self.config.mode_aware:
            if mode != "intent":
                raise ValueError(f"pd-mode needs the terrain mode in the observation: make the env with "
                                 f"obs_mode='intent' (got {mode!r})")
            self._i_intent = [index(n, mode) for n in INTENT_FIELDS]
            self._i_s = index("phase", mode)
            u = env.unwrapped
            self._stride_time = float(u.reference.stride_time)

    def reset(self) -> None:
        pass

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        o = np.asarray(observation, dtype=np.float64)
        stance = bool(o[self._i_dom] > 0.5)
        kp, kd = self._gains[stance]
        qd, vd = o[self._i_qd], o[self._i_vd]
        if self.config.mode_aware:
            ctx = TerrainContext.from_intent(o[self._i_intent])
            if stance and ctx.level:
                kp = self._kp_level
            (own, other), s = ctx.steps[::-1], float(o[self._i_s])
            qd = qd + leg_offsets(own, other, ctx.alpha, s)[1:]
            vd = vd + leg_velocity_offsets(own, other, ctx.alpha, s, 1.0 / self._stride_time)[1:]
        u = kp * (qd - o[self._i_q]) + kd * (vd - o[self._i_v])
        return np.clip(u[self._joints], self._low, self._high).astype(np.float32), state
