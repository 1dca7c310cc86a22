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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from prosthenv.baselines.pd import PDPolicy
from prosthenv.envs.observation import index


@dataclass(frozen=True)
class PushOffConfig:
    """Stance springs [N·m/rad, rad], the phase of the switch, and the stance damping [N·m·s/rad]."""

    k_stance: float = 352.941
    theta_stance: float = 0.007
    phase_switch: float = 0.401
    k_pushoff: float = 237.671
    theta_pushoff: float = -0.297
    damping: float = 15.237


PUSHOFF = PushOffConfig()


class PushOffPolicy:
    """Ankle-only (the transtibial id); stateless. Swing: :class:`~prosthenv.baselines.pd.PDPolicy`."""

    def __init__(self, env: gym.Env, config: PushOffConfig = PUSHOFF) -> None:
        if env.action_space.shape != (1,) or getattr(env.unwrapped, "sea_enabled", False):
            raise ValueError(f"pushoff commands the transtibial ankle alone (action shape (1,)), got "
                             f"{env.action_space.shape}{' (a SEA motor torque)' if getattr(env.unwrapped, 'sea_enabled', False) else ''}; "
                             "use prosthenv/TranstibialWalk-v0 without the SEA")
        self.config = config
        self._swing = PDPolicy(env)
        mode = getattr(env.unwrapped, "obs_mode", "prosthesis")
        self._i = {n: index(n, mode) for n in ("phase", "domain", "ankle_angle", "ankle_velocity")}
        self._low, self._high = env.action_space.low, env.action_space.high

    def reset(self) -> None:
        self._swing.reset()

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        o, i, c = np.asarray(observation, dtype=np.float64), self._i, self.config
        if o[i["domain"]] <= 0.5:
            return self._swing.predict(observation, state)
        k, theta = (c.k_stance, c.theta_stance) if o[i["phase"]] < c.phase_switch else (c.k_pushoff, c.theta_pushoff)
        tau = k * (theta - o[i["ankle_angle"]]) - c.damping * o[i["ankle_velocity"]]
        return np.clip([tau], self._low, self._high).astype(np.float32), state
