"""Code fingerprints: hashes of everything a benchmark run's numbers depend on besides its suite and policy.

A run's fingerprint (:func:`code_fingerprint` with the policy's name) has two parts:

* the **environment** (:func:`env_fingerprint`): the ``prosthenv`` package's Python code (but the
  modules that only run and report benchmarks, :data:`EXCLUDED`), the shipped data files (the reference
  gait) and the versions of Python, the simulator and the solvers (:func:`prosthenv.evaluate.versions`;
  a MuJoCo patch release alone changed 100-stride outcomes);
* the **policy** (:func:`policy_code_digest`): the modules of ``prosthenv.baselines`` /
  ``prosthenv.agents`` that the policy's factory is defined in or refers to, and every module of those
  packages they import, transitively (:func:`policy_modules`); the factory's own code and the values it
  closes over (a registry lambda's configuration); and the env kwargs the policy asks for
  (``POLICY_ENV_KWARGS``). Trained agents (``sb3:``) take the agents package whole, plus the modules of
  the baseline their actions are a residual on.

So editing one baseline makes only the runs of the policies that use it stale, and adding a policy makes
none stale. Code is hashed as syntax trees without docstrings, comments or formatting, so editing
documentation changes nothing. The leaderboard records a run's fingerprint in its run file and reports
runs made with other code (:mod:`prosthenv.leaderboard`).
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import hashlib
import importlib.util
import inspect
import os
import sys
import types

#: Packages whose code and data enter a fingerprint: the environment, then the policies' packages.
PACKAGES = ("prosthenv", "prosthenv.baselines", "prosthenv.agents")
ENV_PACKAGE, POLICY_PACKAGES = PACKAGES[0], PACKAGES[1:]
AGENTS_PACKAGE = PACKAGES[2]
#: The policy registry's module (``baselines/__init__.py``): it imports every baseline.
REGISTRY_MODULE = "prosthenv.baselines"
#: Modules that only run, tabulate, plot or render runs: they cannot change a run's numbers.
EXCLUDED = frozenset({"prosthenv:cli.py", "prosthenv:leaderboard.py", "prosthenv:report.py", "prosthenv:render.py",
                      "prosthenv:fingerprint.py"})


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    """Remove every bare string statement (module, class and function docstrings, attribute docs)."""
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list):
            kept = [s for s in body if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant)
                                            and isinstance(s.value.value, str))]
            node.body = kept or [ast.Pass()]
    return tree


def source_digest(text: str) -> str:
    """sha256 of a Python source's syntax tree without docstrings (comments and layout never enter it)."""
    tree = _strip_docstrings(ast.parse(text))
    return hashlib.sha256(ast.dump(tree, include_attributes=False).encode()).hexdigest()


@functools.lru_cache(maxsize=None)
def _package_root(name: str) -> str:
    spec = importlib.util.find_spec(name)  # locates the package without importing it (agents: torch)
    if spec is None or not spec.submodule_search_locations:
        raise ImportError(f"cannot locate package {name!r} for the code fingerprint")
    return os.path.realpath(list(spec.submodule_search_locations)[0])


def _package_files(packages: tuple[str, ...] = PACKAGES) -> list[tuple[str, str]]:
    """(key, path) of every .py and data file of ``packages`` and their subfolders, sorted by key
    (``baselines/`` and ``agents/`` are installed as ``prosthenv.baselines`` / ``prosthenv.agents`` from
    their own folders, so no file is counted twice)."""
    files = []
    for name in packages:
        root = _package_root(name)
        for d, subdirs, names in os.walk(root):
            subdirs[:] = sorted(s for s in subdirs if s != "__pycache__" and not s.startswith("."))
            for n in names:
                key = f"{name}:{os.path.relpath(os.path.join(d, n), root)}"
                if n.endswith((".py", ".csv")) and key not in EXCLUDED:  # code, and the shipped data (package-data: *.csv)
                    files.append((key, os.path.join(d, n)))
    return sorted(files)


def _file_digest(path: str) -> str:
    with open(path, "rb") as f:
        data = f.read()
    return source_digest(data.decode()) if path.endswith(".py") else hashlib.sha256(data).hexdigest()


def _hash_files(h, files: list[tuple[str, str]]) -> None:
    for key, path in files:
        h.update(key.encode())
        h.update(_file_digest(path).encode())


@functools.lru_cache(maxsize=1)
def env_fingerprint() -> str:
    """The environment part: the ``prosthenv`` package (without :data:`EXCLUDED`), its data and the versions."""
    h = hashlib.sha256()
    _hash_files(h, _package_files((ENV_PACKAGE,)))
    h.update(_versions_text().encode())
    return h.hexdigest()


def _versions_text() -> str:
    from prosthenv.evaluate import versions

    v = versions()
    v.pop("prosthenv", None)  # the code itself is hashed
    return repr(sorted(v.items()))


def _module_key(module: str) -> str | None:
    """``package:relative/path.py`` of a module of :data:`POLICY_PACKAGES`, None for any other module."""
    for pkg in POLICY_PACKAGES:
        if module == pkg or module.startswith(pkg + "."):
            try:
                spec = importlib.util.find_spec(module)
            except (ImportError, AttributeError, ValueError):  # e.g. "pkg.module.name": a name, not a module
                return None
            if spec is None or not spec.origin:
                return None
            return f"{pkg}:{os.path.relpath(os.path.realpath(spec.origin), _package_root(pkg))}"
    return None


def _imported_modules(key: str) -> set[str]:
    """Modules of :data:`POLICY_PACKAGES` that the module file ``key`` imports anywhere in its body."""
    pkg, rel = key.split(":", 1)
    path = os.path.join(_package_root(pkg), rel)
    with open(path) as f:
        tree = ast.parse(f.read())
    here = (pkg + "." + rel[:-3].replace(os.sep, ".")).removesuffix(".__init__")
    package = here if rel.endswith("__init__.py") else here.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                base = f"{parent}.{base}" if base else parent
            # "from pkg import name": name is a submodule if it resolves to one, else pkg itself is meant
            for a in node.names:
                sub = f"{base}.{a.name}"
                out.add(sub if _module_key(sub) is not None else base)
    return {m for m in out if _module_key(m) is not None}


def _closure(start: set[str]) -> list[str]:
    """Keys of ``start``'s modules and of every policy-package module they import, transitively, sorted."""
    keys: set[str] = set()
    todo = [k for k in (_module_key(m) for m in start) if k is not None]
    while todo:
        k = todo.pop()
        if k in keys:
            continue
        keys.add(k)
        todo.extend(_module_key(m) for m in _imported_modules(k))
    return sorted(keys)


def _callable_parts(obj, parts: list[str], modules: set[str], depth: int = 0) -> None:
    """Describe a policy factory (or a value it refers to): the modules that define it, its bytecode and
    the values it closes over or names (a lambda ``env -> Policy(env, CONFIG)`` in the registry)."""
    if depth > 8:
        return
    if isinstance(obj, (types.FunctionType, types.MethodType)):
        fn = obj.__func__ if isinstance(obj, types.MethodType) else obj
        if fn.__module__ != REGISTRY_MODULE:  # a registry lambda stands for what it names, not the whole registry
            modules.add(fn.__module__)
        stack = [fn.__code__]
        while stack:  # the code and every nested code object: bytecode, constants, names (no line numbers)
            code = stack.pop()
            parts.append(code.co_code.hex())
            parts.append(repr(code.co_names))
            for c in code.co_consts:
                if isinstance(c, types.CodeType):
                    stack.append(c)
                else:
                    parts.append(_stable_repr(c))
            for name in code.co_names:
                if name in fn.__globals__:
                    _callable_parts(fn.__globals__[name], parts, modules, depth + 1)
        for cell in fn.__closure__ or ():
            try:
                _callable_parts(cell.cell_contents, parts, modules, depth + 1)
            except ValueError:  # an empty cell
                pass
    elif inspect.isclass(obj):
        modules.update(c.__module__ for c in obj.__mro__)  # a subclass depends on its bases' modules
    elif inspect.ismodule(obj):
        modules.add(obj.__name__)
    elif isinstance(obj, (str, bytes, int, float, complex, bool, type(None), tuple, frozenset)):
        parts.append(_stable_repr(obj))
    elif dataclasses.is_dataclass(obj):  # a configuration instance: its values, and the module of its class
        modules.add(type(obj).__module__)
        parts.append(repr(obj))
    else:  # any other object (a dict, a module-level table): the module of its class; its repr may hold addresses
        modules.add(type(obj).__module__)


def _stable_repr(value) -> str:
    """repr that does not depend on the process (set order follows string hashing, which is salted)."""
    if isinstance(value, frozenset):
        return "frozenset(" + repr(sorted(map(_stable_repr, value))) + ")"
    if isinstance(value, tuple):
        return "(" + ", ".join(map(_stable_repr, value)) + ",)"
    return repr(value)


def policy_modules(policy: str) -> list[str]:
    """Keys (``package:path``) of the policy-package modules ``policy``'s runs depend on (see the module doc)."""
    from prosthenv.baselines import SB3_PREFIX, _REGISTRY

    if policy.startswith(SB3_PREFIX):  # the agents package, and the baseline its actions are a residual on
        agents = [k for k, _ in _package_files((AGENTS_PACKAGE,)) if k.endswith(".py")]
        try:
            from prosthenv.agents import agent_files, residual_of

            baseline = residual_of(agent_files(policy[len(SB3_PREFIX):])["env_wrapper"])[0]
        except Exception:  # an agent whose config cannot be read here: depend on every policy module
            return [k for k, _ in _package_files(POLICY_PACKAGES) if k.endswith(".py")]
        return sorted(set(agents) | set(policy_modules(baseline) if baseline else ()))
    if policy not in _REGISTRY:
        raise ValueError(f"unknown policy {policy!r}; registered: {sorted(_REGISTRY)}")
    return _closure(_defining_modules(policy))


def _defining_modules(policy: str) -> set[str]:
    """Names of the modules that define ``policy``'s factory and the values it refers to."""
    from prosthenv.baselines import _REGISTRY

    modules: set[str] = set()
    _callable_parts(_REGISTRY[policy], [], modules)
    return modules


def _outside_sources(policy: str) -> list[str]:
    """Digests of the source files of modules outside :data:`PACKAGES` that define a registered policy
    (one added with :func:`prosthenv.baselines.register_policy` from a user's module; what those modules
    import is not followed). Installed libraries (numpy, gymnasium, …) are versioned, not hashed."""
    out = []
    for name in sorted(_defining_modules(policy)):
        top = name.split(".")[0]
        if top == "prosthenv" or top in sys.stdlib_module_names or name not in sys.modules:
            continue
        path = getattr(sys.modules[name], "__file__", None)
        if path and path.endswith(".py") and not any(d in path for d in ("site-packages", "dist-packages")):
            out.append(f"{name}:{_file_digest(path)}")
    return out


def policy_code_digest(policy: str) -> str:
    """The policy part of a run's fingerprint: its modules (:func:`policy_modules`), its factory's code and
    values, the env kwargs it asks for, and :func:`prosthenv.baselines.make_policy`'s code."""
    from prosthenv.baselines import POLICY_ENV_KWARGS, SB3_PREFIX, _REGISTRY, make_policy

    h = hashlib.sha256()
    roots = {pkg: _package_root(pkg) for pkg in POLICY_PACKAGES}
    for key in policy_modules(policy):
        pkg, rel = key.split(":", 1)
        h.update(key.encode())
        h.update(_file_digest(os.path.join(roots[pkg], rel)).encode())
    parts: list[str] = [repr(sorted(POLICY_ENV_KWARGS.get(policy, {}).items()))]
    _callable_parts(make_policy, parts, set())
    if not policy.startswith(SB3_PREFIX):
        _callable_parts(_REGISTRY[policy], parts, set())
        parts += _outside_sources(policy)
    h.update("\n".join(parts).encode())
    return h.hexdigest()


@functools.lru_cache(maxsize=None)
def code_fingerprint(policy: str | None = None) -> str:
    """The fingerprint of the code in this process: of everything (``policy`` None), or of what the runs of
    ``policy`` depend on — the environment and that policy's own code (computed once per policy)."""
    if policy is None:  # every package's files in one hash (the only fingerprint before stop 23)
        h = hashlib.sha256()
        _hash_files(h, _package_files())
        h.update(_versions_text().encode())
        return h.hexdigest()
    return hashlib.sha256(f"{env_fingerprint()}:{policy_code_digest(policy)}".encode()).hexdigest()
