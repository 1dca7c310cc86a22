"""``pushoff``: a phase-gated push-off law for the transtibial ankle (ours; results/STATUS.md "Stop 27").

The tracking controllers' prosthetic ankle does net negative work per stride on the transtibial walker
(``pd``: −0.08 J/kg on flat ground, −0.36 on Heidarzadeh's sine profile), and they fall on the sine
profile's uphill halves. This law replaces the stance tracking by two springs about fixed equilibria,
switched at the device's phase estimate s (thesis eq. 3.27), so that the ankle stores energy while the
shank rotates over the foot and returns it as push-off:

    stance, s < s_po:   τ = K_1 (θ_1 − φ) − B φ̇
    stance, s ≥ s_po:   τ = K_2 (θ_2 − φ) − B φ̇        (θ_2 plantarflexed: the push-off)
    swing:              ``pd``'s swing PD on the reference

with φ the ankle angle (+ dorsiflexion). Its numbers (:data:`PUSHOFF`) were chosen by a random search,
then a ±20 % refinement around the best two, on training seeds 100–107 × 15 strides of the sine profile
(S1; 0 / 8 falls, the next best 2 / 8; ``pd`` 8 / 8) — they are not from a paper.

``pushoff-mode`` (:data:`PUSHOFF_MODE`, stop 28): while the prosthesis's step is on a ramp up (the terrain
mode and ground angle α that an intent-recognition front end reports, ``obs_mode="intent"``, as for
``pd-mode``) the first stance spring's equilibrium follows the ground, θ_1 + α, and the push-off spring is
stronger, ``K_2↑ (θ_2↑ − φ)``; elsewhere it is ``pushoff``. On a +3° ramp (S1, training seeds 100–111 × 15
strides; falls out of 12): ``pushoff`` 11 (seeds 100–103 and 104–111); the stronger push-off alone
(K_2↑ = 400 N·m/rad about θ_2↑ = −0.4 rad) 6; with θ_1 + α as well 2 (θ_1 + 0.05: 1; θ_1 + 0.1: 5; θ_1 + α with
``pushoff``'s push-off: 4; K_2↑ 500 about −0.45: 6 alone, 11 with θ_1 + 0.05). The stronger push-off on level
ground over-drives the walker (1.35 m/s; sine 7 / 8 falls, flat 2 / 8, training seeds 100–107), hence the
mode switch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from prosthenv.baselines.pd import PDPolicy
from prosthenv.adaptation import TerrainContext
from prosthenv.envs.observation import INTENT_FIELDS, index


@dataclass(frozen=True)
class PushOffConfig:
    """Stance springs [N·m/rad, rad], the phase of the switch, and the stance damping [N·m·s/rad]."""

    k_stance: float = 352.941
    theta_stance: float = 0.007
    phase_switch: float = 0.401
    k_pushoff: float = 237.671
    theta_pushoff: float = -0.297
    damping: float = 15.237
    mode_aware: bool = False  # pushoff-mode: K_2↑, θ_2↑ on ramps up (needs obs_mode="intent")
    k_pushoff_up: float = 400.0
    theta_pushoff_up: float = -0.4

    @property
    def stiffnesses(self) -> tuple[float, ...]:
        """Every stance stiffness :class:`StanceSprings` can return with this configuration."""
        return (self.k_stance, self.k_pushoff) + ((self.k_pushoff_up,) if self.mode_aware else ())


PUSHOFF = PushOffConfig()
PUSHOFF_MODE = PushOffConfig(mode_aware=True)


class StanceSprings:
    """The stance spring ``(K, θ)`` at an observation: the first spring before ``phase_switch``, the
    push-off spring after it, and with ``mode_aware`` the uphill rule of ``pushoff-mode`` (module
    docstring). Shared by ``pushoff`` and ``rmraic-pushoff``'s reference model."""

    def __init__(self, config: PushOffConfig, mode: str) -> None:
        self.config = config
        self._i_phase = index("phase", mode)
        if config.mode_aware:
            if mode != "intent":
                raise ValueError(f"a mode-aware push-off (pushoff-mode) needs the terrain mode in the observation: "
                                 f"make the env with obs_mode='intent' (got {mode!r})")
            self._i_intent = [index(n, mode) for n in INTENT_FIELDS]

    def __call__(self, o: np.ndarray) -> tuple[float, float]:
        c = self.config
        uphill, alpha = False, 0.0
        if c.mode_aware:
            ctx = TerrainContext.from_intent(o[self._i_intent])
            uphill, alpha = ctx.steps[1][0] == "ramp_up", ctx.alpha
        if o[self._i_phase] < c.phase_switch:
            return c.k_stance, c.theta_stance + (alpha if uphill else 0.0)
        if uphill:
            return c.k_pushoff_up, c.theta_pushoff_up
        return c.k_pushoff, c.theta_pushoff


class PushOffPolicy:
    """Ankle-only (the transtibial id); stateless. Swing: :class:`~prosthenv.baselines.pd.PDPolicy`."""

    def __init__(self, env: gym.Env, config: PushOffConfig = PUSHOFF) -> None:
        sea_motor = bool(getattr(env.unwrapped, "sea_enabled", False))
        if env.action_space.shape != (1,) or sea_motor:
            raise ValueError(f"pushoff commands the transtibial ankle alone (action shape (1,)), got "
                             f"{env.action_space.shape}{' (a SEA motor torque)' if sea_motor else ''}; "
                             "use prosthenv/TranstibialWalk-v0 without the SEA or with sea_command='torque'")
        self.config = config
        self._swing = PDPolicy(env)
        mode = getattr(env.unwrapped, "obs_mode", "prosthesis")
        self._i = {n: index(n, mode) for n in ("domain", "ankle_angle", "ankle_velocity")}
        self._springs = StanceSprings(config, mode)
        self._low, self._high = env.action_space.low, env.action_space.high

    def reset(self) -> None:
        self._swing.reset()

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        o, i, c = np.asarray(observation, dtype=np.float64), self._i, self.config
        if o[i["domain"]] <= 0.5:
            return self._swing.predict(observation, state)
        k, theta = self._springs(o)
        tau = k * (theta - o[i["ankle_angle"]]) - c.damping * o[i["ankle_velocity"]]
        return np.clip([tau], self._low, self._high).astype(np.float32), state
