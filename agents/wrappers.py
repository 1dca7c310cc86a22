"""What an agent needs around a prosthenv env: actions in [-1, 1], optionally as a residual.

Both wrappers are importable by dotted name, so the same YAML ``env_wrapper`` entry configures
``prosthenv train`` and rl-zoo3 (``python -m rl_zoo3.train --gym-packages prosthenv``):

.. code-block:: yaml

    env_wrapper:
      - prosthenv.agents.ResidualAction: {baseline: pd, scale: 0.1}

The action map is :func:`residual_torque`, shared by training and deployment
(:class:`~prosthenv.agents.policy.SB3Policy`), so a saved agent acts exactly as it was trained.
"""

from __future__ import annotations

import importlib
from typing import Any, Callable

import gymnasium as gym
import numpy as np


def residual_torque(base: np.ndarray, action: np.ndarray, scale: float, tau_max: np.ndarray) -> np.ndarray:
    """``clip(base + scale · τ_max · clip(a, −1, 1), ±τ_max)``: the agent action map.

    A torques-from-scratch agent is the special case ``base = 0, scale = 1`` (a linear map of
    [-1, 1] onto [-τ_max, τ_max], what ``RescaleAction`` does for a symmetric box).
    """
    a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
    return np.clip(base + scale * tau_max * a, -tau_max, tau_max).astype(np.float32)


DEFAULT_BASELINE, DEFAULT_SCALE = "pd", 0.3  # ResidualAction's defaults (also when a YAML entry omits them)


class UnitAction(gym.ActionWrapper):
    """Agent action ``a ∈ [-1, 1]ⁿ`` → torque ``τ_max · a``: torques from scratch (and the base of
    :class:`ResidualAction`, which adds a baseline's torque and scales the agent's part)."""

    scale = 1.0

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.tau_max = np.asarray(env.unwrapped.torque_limit, dtype=np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, env.action_space.shape, dtype=np.float32)

    def base_torque(self) -> np.ndarray:
        return np.zeros_like(self.tau_max)

    def action(self, action):
        return residual_torque(self.base_torque(), action, self.scale, self.tau_max)


class ResidualAction(UnitAction):
    """Agent action ``a ∈ [-1, 1]ⁿ`` → torque ``baseline(obs) + scale · τ_max · a`` (clipped).

    ``baseline`` is any registered policy name (``prosthenv list``); it sees the same observation
    the agent sees, before the agent's normalisation.
    """

    def __init__(self, env: gym.Env, baseline: str = DEFAULT_BASELINE, scale: float = DEFAULT_SCALE) -> None:
        super().__init__(env)
        from prosthenv.baselines import make_policy

        if not 0.0 < float(scale) <= 1.0:
            raise ValueError(f"residual scale must be in (0, 1] (a fraction of the torque limit), got {scale!r}")
        self.baseline_name, self.scale = baseline, float(scale)
        self.baseline = make_policy(baseline, env)
        self._obs = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.baseline.reset()
        self._obs = obs
        return obs, info

    def step(self, action):
        obs, r, term, trunc, info = super().step(action)
        self._obs = obs
        return obs, r, term, trunc, info

    def base_torque(self) -> np.ndarray:
        return self.baseline.predict(self._obs)[0]


def residual_wrapper_spec(residual: str | None, scale: float) -> list[Any]:
    """The YAML ``env_wrapper`` value for a residual on ``residual`` (or torques from scratch)."""
    if residual:
        return [{"prosthenv.agents.ResidualAction": {"baseline": residual, "scale": float(scale)}}]
    return ["prosthenv.agents.UnitAction"]


def parse_wrapper_spec(spec: Any) -> list[tuple[Callable[..., gym.Env], dict]]:
    """rl-zoo3's ``env_wrapper`` syntax: a dotted name, a ``{name: kwargs}`` dict, or a list of them."""
    if spec is None:
        return []
    items = spec if isinstance(spec, list) else [spec]
    out = []
    for item in items:
        if isinstance(item, str):
            name, kwargs = item, {}
        elif isinstance(item, dict) and len(item) == 1:
            name, kwargs = next(iter(item.items()))
            kwargs = dict(kwargs or {})
        else:
            raise ValueError(f"env_wrapper entry must be a dotted class name or {{name: kwargs}}, got {item!r}")
        module, _, attr = name.rpartition(".")
        try:
            cls = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError, ValueError) as exc:
            raise ValueError(f"env_wrapper {name!r} cannot be imported: {exc}") from None
        out.append((cls, kwargs))
    return out


def wrap_from_spec(env: gym.Env, spec: Any) -> gym.Env:
    """Apply the ``env_wrapper`` spec to ``env`` (innermost first, as rl-zoo3 does)."""
    for cls, kwargs in parse_wrapper_spec(spec):
        env = cls(env, **kwargs)
    return env


def residual_of(spec: Any) -> tuple[str | None, float]:
    """(baseline name, scale) of the spec's :class:`ResidualAction`, or (None, 1.0) for torques from scratch."""
    for cls, kwargs in parse_wrapper_spec(spec):
        if issubclass(cls, ResidualAction):
            return kwargs.get("baseline", DEFAULT_BASELINE), float(kwargs.get("scale", DEFAULT_SCALE))
    return None, 1.0


def wrap_for_agent(env: gym.Env, residual: str | None = None, residual_scale: float = 0.3) -> gym.Env:
    """Actions in [-1, 1]: torques from scratch, or a residual on top of the ``residual`` baseline."""
    return wrap_from_spec(env, residual_wrapper_spec(residual, residual_scale))
