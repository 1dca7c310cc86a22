"""``vi``: the 3-phase variable-impedance knee of Azimi et al. 2019 (A19 eq. 40), their treadmill baseline.

    τ_knee = k^p (q_knee − q_e^p) + b^p q̇_knee,   p ∈ {stance, swing-back, swing-forward}

with A19's published values (their sign convention: k, b ≤ 0 is a restoring spring / damper)::

    k   = (−250.81, −15.91, −25.31) N·m/rad
    b   = (−21.0,    1.68,   2.82) N·m·s/rad      (the swing values are printed positive)
    q_e = (0.40,     1.0,    0.28) rad            (knee flexion +, as ours)

``vi-tuned`` (:data:`VI_TUNED`) is the same law re-tuned for our model, on training seeds only
(``scripts/tune_vi.py``, four stages of random search on seeds 100–107, S1, then S1 and S2, ranked by
strides walked, then knee RMSE): A19's stance stiffness and damping kept, the stance equilibrium
0.40 → 0.259 rad (23° → 15°: the published bent-knee stance collapses), and the swing phases damped
(A19's printed swing b are positive — negative damping) and stiffer (swing-back k −15.9 → −101 at
0.91 rad, swing-forward k −25.3 → −141 at 0.15 rad): the published swing spring does not extend the
shank in time for the next heel strike.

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


VI_TUNED = VIConfig(k=(-250.81, -100.58417993040207, -141.399155535776),
                    b=(-21.0, -13.726235495067868, -12.681357149892646),
                    q_eq=(0.25895490666212007, 0.9148136002405058, 0.14952934891046177))
"""``vi-tuned``: the best stage-4 candidate of ``python scripts/tune_vi.py`` (16/16 training episodes, S1 and
S2 × seeds 100–107 × 40 strides; knee RMSE 0.189 rad, 1.65 m/s). Values as the search printed them."""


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
