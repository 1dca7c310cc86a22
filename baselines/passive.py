"""``passive``: zero torque — the floor every working controller must beat."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np


class PassivePolicy:
    """Always commands zero knee and ankle torque (the device's own friction and inertia remain)."""

    def __init__(self, env: gym.Env) -> None:
        self._zero = np.zeros(env.action_space.shape, dtype=np.float32)

    def reset(self) -> None:
        pass

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        return self._zero.copy(), state
