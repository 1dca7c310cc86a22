"""Baseline prosthesis controllers as policies (installed as ``prosthenv.baselines``).

Every policy follows the SB3-style protocol
``predict(observation, state=None, episode_start=None, deterministic=True) -> (action, state)`` and is
built from the env it runs in with :func:`make_policy`. A policy reads only the observation (what the
prosthesis measures) plus its own model/configuration — never the simulator's internals.
"""

from __future__ import annotations

import os
from typing import Callable

import gymnasium as gym

from prosthenv.baselines.adaptive import LAW_NAMES, AdaptiveConfig, AdaptivePolicy, make_adaptive
from prosthenv.baselines.base import Policy
from prosthenv.baselines.idclfqp import VARIANTS as IDCLFQP_VARIANTS
from prosthenv.baselines.idclfqp import IDCLFQPConfig, IDCLFQPPolicy
from prosthenv.baselines.oracle import OraclePolicy
from prosthenv.baselines.impedance import OSL_PUBLISHED, TUNED, ImpedanceFSMConfig, ImpedanceFSMPolicy
from prosthenv.baselines.passive import PassivePolicy
from prosthenv.baselines.pd import PD_MODE, PDConfig, PDPolicy
from prosthenv.baselines.rmraic import RMRAIC_H19, RMRAICConfig, RMRAICPolicy
from prosthenv.baselines.variable_impedance import VI_TUNED, VariableImpedancePolicy

_REGISTRY: dict[str, Callable[[gym.Env], Policy]] = {
    "passive": PassivePolicy,
    "pd": PDPolicy,
    "pd-mode": lambda env: PDPolicy(env, PD_MODE),
    "impedance-fsm": lambda env: ImpedanceFSMPolicy(env, OSL_PUBLISHED),
    "impedance-fsm-tuned": lambda env: ImpedanceFSMPolicy(env, TUNED),
}
for _v in IDCLFQP_VARIANTS:  # one implementation, configured: idclfqp-nosensor, -forceest, -sensor, -ess
    _REGISTRY[f"idclfqp-{_v}"] = (lambda v: lambda env: IDCLFQPPolicy(env, IDCLFQPConfig(variant=v)))(_v)
_REGISTRY["idclfqp-oracle"] = OraclePolicy  # full-order upper bound; needs obs_mode="full"
for _law in LAW_NAMES:  # Azimi et al. 2019: adc, rsac, aic and the rsc / rpc baselines (one implementation)
    _REGISTRY[_law] = make_adaptive(_law)
_REGISTRY["vi"] = VariableImpedancePolicy  # A19's published eq. 40 numbers
_REGISTRY["vi-tuned"] = lambda env: VariableImpedancePolicy(env, VI_TUNED)  # re-tuned on training seeds
_REGISTRY["rmraic"] = RMRAICPolicy  # Heidarzadeh et al. 2019 (re-tuned); needs prosthenv/TranstibialWalk-v0
_REGISTRY["rmraic-h19"] = lambda env: RMRAICPolicy(env, RMRAIC_H19)  # the published numbers


#: Env kwargs a policy needs (a richer observation: privileged state, terrain intent); evaluate()
#: adds them unless the caller set them.
POLICY_ENV_KWARGS: dict[str, dict] = {"idclfqp-oracle": {"obs_mode": "full"}, "pd-mode": {"obs_mode": "intent"}}


TRANSTIBIAL_ENV = "prosthenv/TranstibialWalk-v0"
ACTUATIONS = ("knee_ankle", "ankle", "sea_motor")
"""What an env's action commands: transfemoral knee + ankle torques, a transtibial ankle torque, or the
transtibial series-elastic actuator's motor torque (``sea=True``)."""
#: The actuations a policy can command; unlisted policies command the transfemoral knee + ankle.
POLICY_ACTUATION: dict[str, tuple[str, ...]] = {
    "passive": ACTUATIONS, "pd": ("knee_ankle", "ankle"),
    "rmraic": ("ankle", "sea_motor"), "rmraic-h19": ("ankle", "sea_motor"),
}


def actuation(env_id: str, env_kwargs: dict | None = None) -> str:
    """The actuation (:data:`ACTUATIONS`) of ``env_id`` made with ``env_kwargs``."""
    if env_id != TRANSTIBIAL_ENV:
        return "knee_ankle"
    return "sea_motor" if (env_kwargs or {}).get("sea") else "ankle"


def supports(policy: str, env_id: str, env_kwargs: dict | None = None) -> bool:
    """Can ``policy`` run on ``env_id`` with ``env_kwargs``? (``sb3:`` agents: assumed yes everywhere —
    they fail on a shape mismatch.)"""
    if policy.startswith(SB3_PREFIX):
        return True
    return actuation(env_id, env_kwargs) in POLICY_ACTUATION.get(policy, ("knee_ankle",))


def register_policy(name: str, factory: Callable[[gym.Env], Policy]) -> None:
    """Add a policy factory ``factory(env) -> Policy`` under ``name``."""
    if name in _REGISTRY:
        raise ValueError(f"policy {name!r} is already registered")
    _REGISTRY[name] = factory


def list_policies() -> list[str]:
    return sorted(_REGISTRY)


SB3_PREFIX = "sb3:"
"""``sb3:PATH/model.zip`` names a trained agent written by ``prosthenv train``."""


def is_policy(name: str) -> bool:
    """Is ``name`` a registered policy or an existing ``sb3:`` agent file?"""
    return name in _REGISTRY or (name.startswith(SB3_PREFIX) and os.path.exists(name[len(SB3_PREFIX):]))


def policy_choices() -> str:
    """What a policy name may be (for error messages)."""
    return f"{', '.join(list_policies())}, or {SB3_PREFIX}PATH/model.zip of a trained agent"


def make_policy(name: str, env: gym.Env) -> Policy:
    """Build the registered policy ``name`` for ``env``; ``sb3:DIR/model.zip`` loads a trained agent."""
    if name.startswith(SB3_PREFIX):
        from prosthenv.agents import SB3Policy

        return SB3Policy(env, name[len(SB3_PREFIX):])
    if name not in _REGISTRY:
        raise ValueError(f"unknown policy {name!r}; registered: {list_policies()}")
    return _REGISTRY[name](env)


__all__ = ["Policy", "AdaptiveConfig", "AdaptivePolicy", "VariableImpedancePolicy", "RMRAICConfig", "RMRAICPolicy", "IDCLFQPConfig", "IDCLFQPPolicy", "ImpedanceFSMConfig", "ImpedanceFSMPolicy", "PDConfig", "PDPolicy", "PassivePolicy", "make_policy", "list_policies", "register_policy"]
