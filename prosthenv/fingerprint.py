"""Code fingerprint: one hash of everything a benchmark run's numbers depend on besides its suite and policy.

The hash covers the installed ``prosthenv`` packages' Python code (but the modules that only run and
report benchmarks, :data:`EXCLUDED`) as syntax trees — without docstrings,
comments or formatting, so editing documentation does not make a run stale — the shipped data files
(the reference gait), and the versions of Python, the simulator and the solvers
(:func:`prosthenv.evaluate.versions`; a MuJoCo patch release alone changed 100-stride outcomes). The
leaderboard records it in every run file and reports runs made with other code (:mod:`prosthenv.leaderboard`).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import os

#: Packages whose code and data enter the fingerprint.
PACKAGES = ("prosthenv", "prosthenv.baselines", "prosthenv.agents")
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


def _package_files() -> list[tuple[str, str]]:
    """(key, path) of every .py and data file of :data:`PACKAGES` and their subfolders, sorted by key
    (``baselines/`` and ``agents/`` are installed as ``prosthenv.baselines`` / ``prosthenv.agents`` from
    their own folders, so no file is counted twice)."""
    files = []
    for name in PACKAGES:
        spec = importlib.util.find_spec(name)  # locates the package without importing it (agents: torch)
        if spec is None or not spec.submodule_search_locations:
            raise ImportError(f"cannot locate package {name!r} for the code fingerprint")
        root = list(spec.submodule_search_locations)[0]
        for d, subdirs, names in os.walk(root):
            subdirs[:] = sorted(s for s in subdirs if s != "__pycache__" and not s.startswith("."))
            for n in names:
                key = f"{name}:{os.path.relpath(os.path.join(d, n), root)}"
                if n.endswith((".py", ".csv")) and key not in EXCLUDED:  # code, and the shipped data (package-data: *.csv)
                    files.append((key, os.path.join(d, n)))
    return sorted(files)


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """The fingerprint of the code in this process (computed once)."""
    from prosthenv.evaluate import versions

    h = hashlib.sha256()
    for key, path in _package_files():
        h.update(key.encode())
        with open(path, "rb") as f:
            data = f.read()
        h.update((source_digest(data.decode()) if path.endswith(".py") else hashlib.sha256(data).hexdigest()).encode())
    v = versions()
    v.pop("prosthenv", None)  # the code itself is hashed
    h.update(repr(sorted(v.items())).encode())
    return h.hexdigest()
