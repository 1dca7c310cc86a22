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
from prosthenv.baselines.pushoff import PUSHOFF_MODE, PushOffConfig, PushOffPolicy
from prosthenv.baselines.rmraic import (MRAIC_GRF, MRAIC_GRF_PUSHOFF, RMRAIC_A18, RMRAIC_H19, RMRAIC_PUSHOFF,
                                        RMRAIC_PUSHOFF_MODE, RMRAICConfig, RMRAICPolicy)
from prosthenv.baselines.user import PY_PREFIX, SPEC_FORMS, is_user_spec, load_user_policy
from prosthenv.baselines.variable_impedance import VI_TUNED, VariableImpedancePolicy


class _Registry(dict):
    """Policy name → factory ``factory(env) -> Policy``. The built-in policies are its items; a ``py:`` name
    (a controller outside the package, :mod:`prosthenv.baselines.user`) is loaded on its first lookup
    (``name in _REGISTRY``, ``_REGISTRY[name]``) and kept out of iteration, so :func:`list_policies` lists
    the built-ins. A ``py:`` name that cannot be loaded raises ValueError saying why."""

    def __contains__(self, name: object) -> bool:
        return dict.__contains__(self, name) or (isinstance(name, str) and is_user_spec(name)
                                                 and _load_user(name) is not None)

    def __getitem__(self, name: str) -> Callable[[gym.Env], Policy]:
        if not dict.__contains__(self, name) and is_user_spec(name):
            return _load_user(name)
        return dict.__getitem__(self, name)


_REGISTRY: _Registry = _Registry({
    "passive": PassivePolicy,
    "pd": PDPolicy,
    "pd-mode": lambda env: PDPolicy(env, PD_MODE),
    "impedance-fsm": lambda env: ImpedanceFSMPolicy(env, OSL_PUBLISHED),
    "impedance-fsm-tuned": lambda env: ImpedanceFSMPolicy(env, TUNED),
})
for _v in IDCLFQP_VARIANTS:  # one implementation, configured: idclfqp-nosensor, -forceest, -sensor, -ess
    _REGISTRY[f"idclfqp-{_v}"] = (lambda v: lambda env: IDCLFQPPolicy(env, IDCLFQPConfig(variant=v)))(_v)
_REGISTRY["idclfqp-oracle"] = OraclePolicy  # full-order upper bound; needs obs_mode="full"
for _law in LAW_NAMES:  # Azimi et al. 2019: adc, rsac, aic and the rsc / rpc baselines (one implementation)
    _REGISTRY[_law] = make_adaptive(_law)
_REGISTRY["vi"] = VariableImpedancePolicy  # A19's published eq. 40 numbers
_REGISTRY["vi-tuned"] = lambda env: VariableImpedancePolicy(env, VI_TUNED)  # re-tuned on training seeds
_REGISTRY["rmraic"] = RMRAICPolicy  # Heidarzadeh et al. 2019 (re-tuned); needs prosthenv/TranstibialWalk-v0
_REGISTRY["rmraic-h19"] = lambda env: RMRAICPolicy(env, RMRAIC_H19)  # the published numbers
_REGISTRY["rmraic-pushoff"] = lambda env: RMRAICPolicy(env, RMRAIC_PUSHOFF)  # ours: stance model = pushoff's springs
_REGISTRY["rmraic-pushoff-mode"] = lambda env: RMRAICPolicy(env, RMRAIC_PUSHOFF_MODE)  # + pushoff-mode's uphill rule
_REGISTRY["mraic-grf"] = lambda env: RMRAICPolicy(env, MRAIC_GRF)  # H19's comparison law (Azimi et al. 2018), re-tuned
_REGISTRY["mraic-grf-a18"] = lambda env: RMRAICPolicy(env, RMRAIC_A18)  # its published numbers
_REGISTRY["mraic-grf-pushoff"] = lambda env: RMRAICPolicy(env, MRAIC_GRF_PUSHOFF)  # ours: stance model = pushoff's springs
_REGISTRY["pushoff"] = PushOffPolicy  # ours: phase-gated push-off springs for the transtibial ankle
_REGISTRY["pushoff-mode"] = lambda env: PushOffPolicy(env, PUSHOFF_MODE)  # ours: + a stronger push-off uphill


#: Env kwargs a policy needs (a richer observation: privileged state, terrain intent); evaluate()
#: adds them unless the caller set them.
POLICY_ENV_KWARGS: dict[str, dict] = {"idclfqp-oracle": {"obs_mode": "full"}, "pd-mode": {"obs_mode": "intent"},
                                      "pushoff-mode": {"obs_mode": "intent"}, "rmraic-pushoff-mode": {"obs_mode": "intent"}}


TRANSTIBIAL_ENV = "prosthenv/TranstibialWalk-v0"
ACTUATIONS = ("knee_ankle", "ankle", "sea_motor")
"""What an env's action commands: transfemoral knee + ankle torques, a transtibial ankle torque, or the
transtibial series-elastic actuator's motor torque (``sea=True``; with ``sea_command="torque"`` the action is
the ankle's spring-torque command, an "ankle" actuation: the device's own loop drives the motor)."""
#: The actuations a policy can command; unlisted policies command the transfemoral knee + ankle.
POLICY_ACTUATION: dict[str, tuple[str, ...]] = {
    "passive": ACTUATIONS, "pd": ("knee_ankle", "ankle"),
    "rmraic": ("ankle", "sea_motor"), "rmraic-h19": ("ankle", "sea_motor"), "rmraic-pushoff": ("ankle", "sea_motor"), "pushoff": ("ankle",),
    "pushoff-mode": ("ankle",), "rmraic-pushoff-mode": ("ankle",),
    "mraic-grf": ("ankle", "sea_motor"), "mraic-grf-a18": ("ankle", "sea_motor"), "mraic-grf-pushoff": ("ankle", "sea_motor"),
}


#: ``py:`` policies loaded in this process: name → factory (their needs go into the two tables above).
_USER: dict[str, Callable[[gym.Env], Policy]] = {}


def _load_user(name: str) -> Callable[[gym.Env], Policy]:
    """Load the ``py:`` policy ``name`` once per process; record its ``ENV_KWARGS`` and ``ACTUATIONS``."""
    if name not in _USER:
        user = load_user_policy(name, ACTUATIONS)
        POLICY_ENV_KWARGS[name] = user.env_kwargs
        if user.actuations is not None:
            POLICY_ACTUATION[name] = user.actuations
        _USER[name] = user.factory
    return _USER[name]


def actuation(env_id: str, env_kwargs: dict | None = None) -> str:
    """The actuation (:data:`ACTUATIONS`) of ``env_id`` made with ``env_kwargs``."""
    if env_id != TRANSTIBIAL_ENV:
        return "knee_ankle"
    kw = env_kwargs or {}
    return "sea_motor" if kw.get("sea") and kw.get("sea_command", "motor") == "motor" else "ankle"


def supports(policy: str, env_id: str, env_kwargs: dict | None = None) -> bool:
    """Can ``policy`` run on ``env_id`` with ``env_kwargs``? A trained agent (``sb3:``) runs where the env
    it was trained on has the same actuation (its ``config.json``; agents trained elsewhere, e.g. by
    rl-zoo3: assumed yes — they fail on a shape mismatch)."""
    if policy.startswith(SB3_PREFIX):
        trained = _agent_env(policy[len(SB3_PREFIX):])
        return trained is None or actuation(*trained) == actuation(env_id, env_kwargs)
    if is_user_spec(policy):
        _load_user(policy)  # its ACTUATIONS
    return actuation(env_id, env_kwargs) in POLICY_ACTUATION.get(policy, ("knee_ankle",))


def _agent_env(path: str) -> tuple[str, dict] | None:
    """(env id, env kwargs) a ``prosthenv train`` agent was trained on, None if its config does not say."""
    from prosthenv.agents import agent_files

    try:
        cfg = agent_files(path).get("config") or {}
    except ValueError:  # no such file: make_policy says so
        return None
    return (cfg["env_id"], cfg.get("env_kwargs") or {}) if "env_id" in cfg else None


def register_policy(name: str, factory: Callable[[gym.Env], Policy]) -> None:
    """Add a policy factory ``factory(env) -> Policy`` under ``name``."""
    if name.startswith((SB3_PREFIX, PY_PREFIX)):
        raise ValueError(f"policy names starting with {SB3_PREFIX!r} or {PY_PREFIX!r} are loaded, not registered: "
                         f"{name!r}")
    if dict.__contains__(_REGISTRY, name):
        raise ValueError(f"policy {name!r} is already registered")
    _REGISTRY[name] = factory


def list_policies() -> list[str]:
    return sorted(_REGISTRY)


SB3_PREFIX = "sb3:"
"""``sb3:PATH/model.zip`` names a trained agent written by ``prosthenv train``."""


def policy_error(name: str) -> str | None:
    """Why ``name`` is not a policy (None if it is): unknown, no such agent file, or a ``py:`` controller
    that cannot be loaded (the loader's reason)."""
    if is_user_spec(name):
        try:
            _load_user(name)
        except Exception as exc:  # the user's module may raise anything at import
            return f"{type(exc).__name__}: {exc}" if not isinstance(exc, ValueError) else str(exc)
        return None
    if dict.__contains__(_REGISTRY, name):
        return None
    if name.startswith(SB3_PREFIX):
        path = name[len(SB3_PREFIX):]
        return None if os.path.exists(path) else f"no trained agent at {path!r}"
    return f"unknown policy {name!r}; allowed: {policy_choices()}"


def is_policy(name: str) -> bool:
    """Is ``name`` a registered policy, an existing ``sb3:`` agent file or a loadable ``py:`` controller?"""
    return policy_error(name) is None


def policy_env_kwargs(name: str) -> dict:
    """The env kwargs ``name`` needs (:data:`POLICY_ENV_KWARGS`; a ``py:`` controller's ``ENV_KWARGS``)."""
    if is_user_spec(name):
        _load_user(name)
    return dict(POLICY_ENV_KWARGS.get(name, {}))


def policy_choices() -> str:
    """What a policy name may be (for error messages)."""
    return (f"{', '.join(list_policies())}, {SB3_PREFIX}PATH/model.zip of a trained agent, or your own "
            f"controller as {SPEC_FORMS}")


def make_policy(name: str, env: gym.Env) -> Policy:
    """Build the registered policy ``name`` for ``env``; ``sb3:DIR/model.zip`` loads a trained agent."""
    if name.startswith(SB3_PREFIX):
        from prosthenv.agents import SB3Policy

        return SB3Policy(env, name[len(SB3_PREFIX):])
    if name not in _REGISTRY:
        raise ValueError(f"unknown policy {name!r}; registered: {list_policies()}")
    return _REGISTRY[name](env)


__all__ = ["Policy", "AdaptiveConfig", "AdaptivePolicy", "VariableImpedancePolicy", "RMRAICConfig", "RMRAICPolicy", "IDCLFQPConfig", "IDCLFQPPolicy", "ImpedanceFSMConfig", "ImpedanceFSMPolicy", "PDConfig", "PDPolicy", "PassivePolicy", "PushOffConfig", "PushOffPolicy", "make_policy", "list_policies", "register_policy", "policy_env_kwargs", "policy_error", "PY_PREFIX"]
