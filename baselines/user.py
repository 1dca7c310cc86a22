"""Controllers from outside the package: the policy names ``py:FILE.py:FACTORY`` and ``py:MODULE:FACTORY``.

A researcher benchmarks their own controller without registering it in this package: any name that
starts with ``py:`` is loaded from the file (a path, relative to the working directory) or importable
module before the last ``:``, and ``FACTORY`` — a class or function taking the env — builds the policy
(``FACTORY(env)`` returns an object with ``predict(observation) -> (action, state)`` and ``reset()``,
:class:`prosthenv.baselines.base.Policy`). Everything that takes a policy name takes these
(``prosthenv evaluate``, ``prosthenv leaderboard --policies``, ``prosthenv render``,
:func:`prosthenv.baselines.make_policy`), and the leaderboard's worker processes load the same name.

Two optional attributes of the factory say what the policy needs:

* ``ENV_KWARGS`` — env kwargs the policy needs (e.g. ``{"obs_mode": "intent"}``), added unless the
  caller sets them (as :data:`prosthenv.baselines.POLICY_ENV_KWARGS` does for the built-in policies);
* ``ACTUATIONS`` — which actuations it can command, a subset of
  :data:`prosthenv.baselines.ACTUATIONS` (default: the transfemoral knee + ankle torques only).

Runs of such a policy are fingerprinted by the policy's source file (``prosthenv/fingerprint.py``:
editing it makes its leaderboard runs stale) and by the ``prosthenv`` modules it imports.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import re
import sys
from dataclasses import dataclass
from typing import Any, Callable

PY_PREFIX = "py:"
SPEC_FORMS = "py:PATH/TO/FILE.py:FACTORY or py:IMPORTABLE.MODULE:FACTORY"
#: Package under which policy files are imported (``sys.modules`` names; a file's name follows its path as given).
FILE_MODULE_PACKAGE = "prosthenv_user_policies"


@dataclass(frozen=True)
class UserPolicy:
    """A loaded ``py:`` policy: its factory and what it declares it needs."""

    factory: Callable[..., Any]
    env_kwargs: dict
    actuations: tuple[str, ...] | None


def is_user_spec(name: str) -> bool:
    return isinstance(name, str) and name.startswith(PY_PREFIX)


def _split(name: str) -> tuple[str, str]:
    """(source, factory attribute) of a ``py:`` name; ValueError saying what a name may look like."""
    body = name[len(PY_PREFIX):]
    source, sep, attr = body.rpartition(":")
    if not sep or not source or not attr.isidentifier():
        raise ValueError(f"policy {name!r}: expected {SPEC_FORMS} (FACTORY a class or function taking the env)")
    return source, attr


def _module_name(path: str) -> str:
    """A stable ``sys.modules`` name for a policy file: the path as given, made an identifier."""
    stem = re.sub(r"\W", "_", os.path.normpath(path).removesuffix(".py")).strip("_") or "policy"
    return f"{FILE_MODULE_PACKAGE}.{stem}"


def _import(name: str, source: str):
    if source.endswith(".py"):
        if not os.path.isfile(source):
            raise ValueError(f"policy {name!r}: no file {source!r} (relative to {os.getcwd()!r})")
        module_name = _module_name(source)
        if module_name in sys.modules:
            return sys.modules[module_name]
        spec = importlib.util.spec_from_file_location(module_name, os.path.abspath(source))
        module = importlib.util.module_from_spec(spec)
        sys.modules[module_name] = module  # before executing it: dataclasses and pickling look it up
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[module_name]
            raise
        return module
    try:
        return importlib.import_module(source)
    except ImportError as exc:
        raise ValueError(f"policy {name!r}: cannot import module {source!r} ({exc}); a file must end in .py") from exc


def load_user_policy(name: str, allowed_actuations: tuple[str, ...]) -> UserPolicy:
    """Import the factory that ``name`` (``py:...``) points to and read its declared needs."""
    source, attr = _split(name)
    module = _import(name, source)
    factory = getattr(module, attr, None)
    if factory is None:
        raise ValueError(f"policy {name!r}: {source!r} defines no {attr!r}")
    if not callable(factory):
        raise ValueError(f"policy {name!r}: {attr!r} must be a class or function taking the env, "
                         f"got {type(factory).__name__}")
    env_kwargs = getattr(factory, "ENV_KWARGS", None) or {}
    if not isinstance(env_kwargs, dict):
        raise ValueError(f"policy {name!r}: ENV_KWARGS must be a dict of env kwargs, got {env_kwargs!r}")
    actuations = getattr(factory, "ACTUATIONS", None)
    if actuations is not None:
        actuations = (actuations,) if isinstance(actuations, str) else tuple(actuations)
        bad = [a for a in actuations if a not in allowed_actuations]
        if bad or not actuations:
            raise ValueError(f"policy {name!r}: ACTUATIONS {actuations!r}: allowed {allowed_actuations}")
    return UserPolicy(factory, dict(env_kwargs), actuations)
