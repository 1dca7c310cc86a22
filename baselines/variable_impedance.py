"""``vi``: the 3-phase variable-impedance knee of Azimi et al. 2019 (A19 eq. 40), their treadmill baseline.

    τ_knee = k^p (q_knee − q_e^p) + b^p q̇_knee,   p ∈ {stance, swing-back, swing-forward}

with A19's published values (their sign convention: k, b ≤ 0 is a restoring spring / damper)::

    k   = (−250.81, −15.91, −25.31) N·m/rad
    b   = (−21.0,    1.68,   2.82) N·m·s/rad      (the swing values are printed positive)
    q_e = (0.40,     1.0,    0.28) rad            (knee flexion +, as ours)

``vi-tuned`` (:data:`VI_TUNED`) is the same law re-tuned for our model, on training seeds only
(``scripts/tune_vi.py``, five stages of random search on seeds 100–107, S1, then S1 and S2, ranked by
strides walked, then knee RMSE; stage 5 re-tuned for the current virtual human): A19's stance stiffness
and damping kept, the stance equilibrium 0.40 → 0.265 rad (23° → 15°: the published bent-knee stance
collapses), and the swing phases damped (A19's printed swing b are positive — negative damping) and
stiffer (swing-back k −15.9 → −107 at 1.01 rad, swing-forward k −25.3 → −149 at 0.15 rad): the published
swing spring does not extend the shank in time for the next heel strike.

Phases from the device's domain estimate: stance; swing-back from toe-off until the knee starts to
extend (q̇_knee < 0, latched); swing-forward until the next heel strike. A19's ankle is a PD made to
behave passively; ours is the `pd` baseline's ankle PD (:class:`prosthenv.baselines.pd.PDConfig`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from prosthenv.baselines.pd import PDConfig
from prosthenv.envs.observation import index

STANCE, SWING_BACK, SWING_FORWARD = 0, 1, 2


@dataclass(frozen=True)
class VIConfig:
    """A19 eq. 40 parameters per phase (stance, swing-back, swing-forward)."""

    k: tuple[float, float, float] = (-250.81, -15.91, -25.31)
    b: tuple[float, float, float] = (-21.0, 1.68, 2.82)
    q_eq: tuple[float, float, float] = (0.40, 1.0, 0.28)
    ankle: PDConfig = PDConfig()


VI_TUNED = VIConfig(k=(-250.81, -106.57208587617937, -148.71321659020137),
                    b=(-21.0, -11.900289168596467, -11.923907543746932),
                    q_eq=(0.2649351915960407, 1.0051589790046425, 0.14695916567199208))
"""``vi-tuned``: the best stage-5 candidate of ``python scripts/tune_vi.py`` (stop 23, the current virtual
human: 12/12 training episodes, S1 and S2 × seeds 100–105 × 40 strides; knee RMSE 0.196 rad, 1.52 m/s). The
stage-4 winner shipped before walked 37.0 of 40 strides there on average. Values as the search printed them."""


class VariableImpedancePolicy:
    """Stateful (the swing sub-phase latch): :meth:`reset` every episode."""

    def __init__(self, env: gym.Env, config: VIConfig | None = None) -> None:
        self.config = c = config or VIConfig()
        mode = getattr(env.unwrapped, "obs_mode", "prosthesis")
        self._i = {n: index(n, mode) for n in ("knee_angle", "knee_velocity", "ankle_angle", "ankle_velocity",
                                                "ankle_desired", "ankle_desired_velocity", "domain")}
        self._ankle = {True: (c.ankle.kp_stance[1], c.ankle.kd_stance[1]),
                       False: (c.ankle.kp_swing[1], c.ankle.kd_swing[1])}
        self.u_max = np.asarray(env.action_space.high, dtype=float)
        self.reset()

    def reset(self) -> None:
        self.phase = STANCE

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        c, i = self.config, self._i
        o = np.asarray(observation, dtype=np.float64)
        stance = bool(o[i["domain"]] > 0.5)
        qk, vk = o[i["knee_angle"]], o[i["knee_velocity"]]
        if stance:
            self.phase = STANCE
        elif self.phase == STANCE:
            self.phase = SWING_BACK
        elif self.phase == SWING_BACK and vk < 0.0:
            self.phase = SWING_FORWARD
        p = self.phase
        knee = c.k[p] * (qk - c.q_eq[p]) + c.b[p] * vk
        kp, kd = self._ankle[stance]
        ankle = kp * (o[i["ankle_desired"]] - o[i["ankle_angle"]]) + kd * (o[i["ankle_desired_velocity"]] - o[i["ankle_velocity"]])
        return np.clip(np.array([knee, ankle]), -self.u_max, self.u_max).astype(np.float32), state
