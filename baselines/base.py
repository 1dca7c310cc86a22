"""The policy protocol shared by baselines and Stable-Baselines3 agents."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Policy(Protocol):
    """``predict`` maps an observation to an action (N·m) and a recurrent state (SB3 signature)."""

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        ...

    def reset(self) -> None:
        ...
