"""Stable-Baselines3 agents (installed as ``prosthenv.agents``).

Training, configs and checkpoints are tracked in the agents issue; this module currently provides
the wrapper an agent needs to act on prosthenv's torque actions.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np


def wrap_for_agent(env: gym.Env) -> gym.Env:
    """Rescale the torque action space to [-1, 1] (``gymnasium.wrappers.RescaleAction``)."""
    return gym.wrappers.RescaleAction(env, min_action=-np.ones(2, np.float32), max_action=np.ones(2, np.float32))
