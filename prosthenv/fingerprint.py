"""Code fingerprints: hashes of everything a benchmark run's numbers depend on besides its suite and policy.

A run's fingerprint (:func:`code_fingerprint` with the policy's name) has two parts:

* the **environment** (:func:`env_fingerprint`): the ``prosthenv`` modules the run can execute
  (:func:`env_modules`: the run's env class's module, the runner :mod:`prosthenv.evaluate`, the package
  ``__init__`` with the registered presets, and every ``prosthenv`` module the policy's modules import,
  with the modules they import, transitively; never the modules that only run and report benchmarks,
  :data:`EXCLUDED`), the shipped data files (the reference gait) and the versions of Python, the
  simulator and the solvers (:func:`prosthenv.evaluate.versions`; a MuJoCo patch release alone changed
  100-stride outcomes). So a transfemoral run does not depend on :mod:`prosthenv.envs.transtibial` or
  :mod:`prosthenv.sea`, which only the transtibial env imports;
* the **policy** (:func:`policy_code_digest`): the modules of ``prosthenv.baselines`` /
  ``prosthenv.agents`` that the policy's factory is defined in or refers to, and every module of those
  packages they import, transitively (:func:`policy_modules`); the factory's own code and the values it
  closes over (a registry lambda's configuration); and the env kwargs the policy asks for
  (``POLICY_ENV_KWARGS``). Trained agents (``sb3:``) take the agents package whole, plus the modules of
  the baseline their actions are a residual on.

So editing one baseline makes only the runs of the policies that use it stale, editing a module only one
env imports makes only that env's runs stale, and adding a policy makes none stale. A package's
``__init__`` is hashed with any module of the package, but the sibling modules it imports are followed
only when the run's own modules import them: importing a module runs only definitions
(``test_env_modules_define_and_never_act_at_import`` checks every module's top level), so a module
nothing in the run calls cannot change its numbers. Code is hashed as syntax trees without docstrings, comments or formatting, so editing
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
                      "prosthenv:fingerprint.py", "prosthenv:compare.py"})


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


def _env_files(env_id: str | None, policy: str | None) -> list[tuple[str, str]]:
    """(key, path) of the environment's files a run hashes: the modules of :func:`env_modules` and every
    data file, sorted by key."""
    modules = set(env_modules(env_id, policy))
    return [(k, p) for k, p in _package_files((ENV_PACKAGE,)) if k in modules or not k.endswith(".py")]


@functools.lru_cache(maxsize=None)
def env_fingerprint(env_id: str | None = None, policy: str | None = None) -> str:
    """The environment part: the modules of :func:`env_modules` (``env_id`` None: the whole ``prosthenv``
    package without :data:`EXCLUDED`), the shipped data and the versions."""
    h = hashlib.sha256()
    _hash_files(h, _env_files(env_id, policy))
    h.update(_versions_text().encode())
    return h.hexdigest()


def _versions_text() -> str:
    from prosthenv.evaluate import versions

    v = versions()
    v.pop("prosthenv", None)  # the code itself is hashed
    return repr(sorted(v.items()))


def _module_key(module: str, packages: tuple[str, ...] = POLICY_PACKAGES) -> str | None:
    """``package:relative/path.py`` of a module of ``packages``, None for any other module (the policy
    packages are never modules of the environment package, though their names start with it)."""
    for pkg in packages:
        if module == pkg or module.startswith(pkg + "."):
            if pkg == ENV_PACKAGE and any(module == q or module.startswith(q + ".") for q in POLICY_PACKAGES):
                return None
            try:
                spec = importlib.util.find_spec(module)
            except (ImportError, AttributeError, ValueError):  # e.g. "pkg.module.name": a name, not a module
                return None
            if spec is None or not spec.origin:
                return None
            key = f"{pkg}:{os.path.relpath(os.path.realpath(spec.origin), _package_root(pkg))}"
            return None if key in EXCLUDED else key
    return None


def _imported_modules(key: str, packages: tuple[str, ...] = POLICY_PACKAGES) -> set[str]:
    """Modules of ``packages`` that the module file ``key`` imports anywhere in its body."""
    pkg, rel = key.split(":", 1)
    here = (pkg + "." + rel[:-3].replace(os.sep, ".")).removesuffix(".__init__")
    package = here if rel.endswith("__init__.py") else here.rpartition(".")[0]
    return _file_imports(os.path.join(_package_root(pkg), rel), package, packages)


def _file_imports(path: str, package: str, packages: tuple[str, ...]) -> set[str]:
    """Modules of ``packages`` that the Python file ``path`` (of package ``package``, for relative
    imports) imports anywhere in its body."""
    with open(path) as f:
        tree = ast.parse(f.read())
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
                out.add(sub if _module_key(sub, packages) is not None else base)
    return {m for m in out if _module_key(m, packages) is not None}


def _closure(start: set[str], packages: tuple[str, ...] = POLICY_PACKAGES) -> list[str]:
    """Keys of ``start``'s modules and of every module of ``packages`` they import, transitively, sorted."""
    keys: set[str] = set()
    todo = [k for k in (_module_key(m, packages) for m in start) if k is not None]
    while todo:
        k = todo.pop()
        if k in keys:
            continue
        keys.add(k)
        todo.extend(_module_key(m, packages) for m in _imported_modules(k, packages))
    return sorted(keys)


def _parent_inits(keys: list[str]) -> set[str]:
    """Keys of the ``__init__.py`` of every package above the modules ``keys`` (run on import, hashed;
    what they import is not followed, see the module doc)."""
    out = set()
    for key in keys:
        pkg, rel = key.split(":", 1)
        parts = rel.split(os.sep)[:-1]
        for i in range(len(parts) + 1):
            init = os.path.join(*parts[:i], "__init__.py")
            if os.path.exists(os.path.join(_package_root(pkg), init)):
                out.add(f"{pkg}:{init}")
    return out


#: Modules every run executes besides its env's and its policy's: the registration of the env ids
#: and their presets, and the runner that steps the env and measures the episodes.
RUNNER_MODULES = ("prosthenv", "prosthenv.evaluate")


def env_entry_module(env_id: str) -> str | None:
    """The module that defines the env class of the registered ``env_id`` (None for an id this package
    does not register, whose code this fingerprint cannot follow)."""
    import gymnasium as gym

    import prosthenv  # noqa: F401  (registers the ids)

    try:
        entry = gym.spec(env_id).entry_point
    except gym.error.Error:
        return None
    if not isinstance(entry, str):
        return None
    module = entry.split(":", 1)[0]
    return module if _module_key(module, (ENV_PACKAGE,)) is not None else None


@functools.lru_cache(maxsize=None)
def env_modules(env_id: str | None, policy: str | None = None) -> list[str]:
    """Keys (``prosthenv:path``) of the environment modules a run of ``policy`` on ``env_id`` can execute
    (see the module doc): every module of the package but :data:`EXCLUDED` when ``env_id`` is None or
    not registered by this package."""
    entry = None if env_id is None else env_entry_module(env_id)
    if entry is None:
        return [k for k, _ in _package_files((ENV_PACKAGE,)) if k.endswith(".py")]
    start = {entry, *RUNNER_MODULES}
    if policy is not None:
        from prosthenv.baselines import SB3_PREFIX

        for key in policy_modules(policy):
            start |= _imported_modules(key, (ENV_PACKAGE,))
        if not policy.startswith(SB3_PREFIX):  # environment classes a registry entry names itself
            start |= {m for m in _defining_modules(policy) if _module_key(m, (ENV_PACKAGE,)) is not None}
            start |= _outside_imports(policy, (ENV_PACKAGE,))
    keys = _closure(start, (ENV_PACKAGE,))
    return sorted(set(keys) | _parent_inits(keys))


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
    return _closure(_defining_modules(policy) | _outside_imports(policy, POLICY_PACKAGES))


def _defining_modules(policy: str) -> set[str]:
    """Names of the modules that define ``policy``'s factory and the values it refers to."""
    from prosthenv.baselines import _REGISTRY

    modules: set[str] = set()
    _callable_parts(_REGISTRY[policy], [], modules)
    return modules


def _outside_modules(policy: str) -> list[tuple[str, str]]:
    """(name, source file) of the modules outside :data:`PACKAGES` that define a policy: a ``py:`` controller's
    module (:mod:`prosthenv.baselines.user`) or one that called :func:`prosthenv.baselines.register_policy`.
    Installed libraries (numpy, gymnasium, …) are versioned, not hashed; what those modules import from
    outside ``prosthenv`` is not followed. None for a trained agent (``sb3:``): its code is the packages'."""
    from prosthenv.baselines import SB3_PREFIX

    if policy.startswith(SB3_PREFIX):
        return []
    out = []
    for name in sorted(_defining_modules(policy)):
        top = name.split(".")[0]
        if top == "prosthenv" or top in sys.stdlib_module_names or name not in sys.modules:
            continue
        path = getattr(sys.modules[name], "__file__", None)
        if path and path.endswith(".py") and not any(d in path for d in ("site-packages", "dist-packages")):
            out.append((name, path))
    return out


def outside_sources(policy: str) -> list[str]:
    """Digests of the source files of :func:`_outside_modules` (none for a trained agent): code that no
    whole-package fingerprint (:func:`code_fingerprint` of None) covers."""
    return [f"{name}:{_file_digest(path)}" for name, path in _outside_modules(policy)]


def _outside_imports(policy: str, packages: tuple[str, ...]) -> set[str]:
    """Modules of ``packages`` that the modules of :func:`_outside_modules` import (a user's controller
    built on ``prosthenv.baselines.pd`` depends on it)."""
    out: set[str] = set()
    for name, path in _outside_modules(policy):
        out |= _file_imports(path, name.rpartition(".")[0], packages)
    return out


def _policy_files(policy: str) -> list[tuple[str, str]]:
    """(key, path) of the modules of :func:`policy_modules`."""
    files = []
    for key in policy_modules(policy):
        pkg, rel = key.split(":", 1)
        files.append((key, os.path.join(_package_root(pkg), rel)))
    return files


def policy_code_digest(policy: str) -> str:
    """The policy part of a run's fingerprint: its modules (:func:`policy_modules`), its factory's code and
    values, the env kwargs it asks for, and :func:`prosthenv.baselines.make_policy`'s code."""
    from prosthenv.baselines import SB3_PREFIX, _REGISTRY, make_policy, policy_env_kwargs

    h = hashlib.sha256()
    _hash_files(h, _policy_files(policy))
    parts: list[str] = [repr(sorted(policy_env_kwargs(policy).items()))]
    _callable_parts(make_policy, parts, set())
    if not policy.startswith(SB3_PREFIX):
        _callable_parts(_REGISTRY[policy], parts, set())
        parts += outside_sources(policy)
    h.update("\n".join(parts).encode())
    return h.hexdigest()


@functools.lru_cache(maxsize=None)
def code_parts(policy: str, env_id: str) -> dict[str, str]:
    """What :func:`code_fingerprint` of ``policy`` on ``env_id`` is made of, part by part: the digest of each
    environment module and data file it hashes (``prosthenv:path``), of each of the policy's modules
    (``prosthenv.baselines:path``), of a user's controller file (``user:<module>``), of the policy part as a whole (``policy``: its modules, factory, values
    and env kwargs) and of the versions (``versions``). A run file keeps them, so when its fingerprint
    no longer matches, the parts that differ say what changed (``prosthenv leaderboard --dry-run``)."""
    parts = {k: _file_digest(p) for k, p in _env_files(env_id, policy) + _policy_files(policy)}
    parts.update({f"user:{name}": _file_digest(path) for name, path in _outside_modules(policy)})
    parts["policy"] = policy_code_digest(policy)
    parts["versions"] = hashlib.sha256(_versions_text().encode()).hexdigest()
    return {k: v[:16] for k, v in parts.items()}  # a diagnosis, not the proof: 64 bits each are plenty


def changed_parts(recorded: dict[str, str] | None, policy: str, env_id: str) -> list[str]:
    """Keys of :func:`code_parts` that differ from ``recorded`` (a run file's), added or gone; None
    recorded: ``["unknown"]`` (runs made before the parts were recorded)."""
    if not recorded:
        return ["unknown"]
    now = code_parts(policy, env_id)
    return sorted(k for k in set(now) | set(recorded) if now.get(k) != recorded.get(k))


@functools.lru_cache(maxsize=None)
def code_fingerprint(policy: str | None = None, env_id: str | None = None) -> str:
    """The fingerprint of the code in this process: of everything (``policy`` None), or of what the runs of
    ``policy`` on ``env_id`` depend on — the environment modules they can execute and the policy's own
    code (computed once per policy and env)."""
    if policy is None:  # every package's files in one hash (the only fingerprint before stop 23)
        h = hashlib.sha256()
        _hash_files(h, _package_files())
        h.update(_versions_text().encode())
        return h.hexdigest()
    if env_id is None:
        raise ValueError(f"code_fingerprint({policy!r}) needs the env id its runs use (env_id=...): the "
                         "environment part depends on it")
    return hashlib.sha256(f"{env_fingerprint(env_id, policy)}:{policy_code_digest(policy)}".encode()).hexdigest()
