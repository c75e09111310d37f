#!/usr/bin/env python3
"""Structure checks of a source tree (issue 23, item 6 and item 4's CI side): small pieces, types
on, no import circle, no duplicated block.

    python .ci/check_structure.py [ROOT] [--check functions|mypy|cycles|duplicates ...]

ROOT is the repository root (default: the current folder). Every check reads the tree as text
(``ast``); nothing of it is imported, so the checker measures any checkout, e.g. an older commit
in a ``git worktree``. The package folders come from ``[tool.setuptools]`` of ROOT's
``pyproject.toml`` (``package-dir`` and ``packages``, e.g. ``frictiongym.envs`` = ``envs/``).

Checks (each exits the run with 1 when it finds something; all findings are listed):

``functions``
    A function (or method) longer than ``--max-lines`` lines (80), counted from its ``def`` line
    to its last line, decorators excluded, in the package's modules and in ``benchmarks/``; a
    numba-jitted function (``@njit``, ``@jit``, ``@numba.njit``, ``@numba.jit``, with or without
    arguments) may have up to ``--max-jit-lines`` (120). Tests aside. Listed as
    ``file:line function length (limit N)``; nested functions count on their own (and inside
    their parent).
``mypy``
    Any ``ignore_errors`` key in the mypy configuration of ``pyproject.toml`` (``[tool.mypy]``
    and its ``[[tool.mypy.overrides]]``).
``cycles``
    An import circle among the package's modules. The graph has an edge for every import that
    names a module of the package, absolute (``frictiongym.envs.scenario``) or relative
    (``from ..envs.scenario import Scenario``), wherever it stands: module level,
    function-local, or under ``if TYPE_CHECKING:`` (a type named across a circle is a circle of
    concepts too). ``from package import name`` is an edge to the submodule ``package.name``
    when that is a module, else to the package's ``__init__``; importing ``a.b.c`` does not add
    edges to ``a`` and ``a.b``. An import statement carrying the comment
    ``# import-cycle-ok: <reason>`` (a non-empty reason, e.g. a public convenience that builds
    an env from a scenario) is left out of the graph. Each circle is listed as its modules and
    the import lines that close it.
``duplicates``
    pylint's duplicate-code (R0801) over the package's modules and ``benchmarks/``, tests aside:
    8 similar lines or more (``--min-similarity-lines``), imports, docstrings and comments
    ignored. Needs pylint (the ``test`` extra).
"""

from __future__ import annotations

import argparse
import ast
import re
import subprocess
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10: pylint depends on tomli there
    import tomli as tomllib  # type: ignore[no-redef]

CHECKS = ("functions", "mypy", "cycles", "duplicates")
#: Folders outside the package whose functions and duplicates are checked too.
EXTRA_DIRS = ("benchmarks",)
#: Decorator names that mark a numba-jitted function (the last dotted part is compared).
JIT_DECORATORS = frozenset({"njit", "jit"})
#: The comment that exempts one import statement from the circle check; a reason must follow.
CYCLE_OK = re.compile(r"#\s*import-cycle-ok:\s*\S")


@dataclass(frozen=True)
class Module:
    """A module of the package: its dotted name, its file and whether it is a package ``__init__``."""

    name: str
    path: Path
    is_package: bool


@dataclass(frozen=True)
class Edge:
    """One import of one package module by another, with where it stands."""

    source: str
    target: str
    line: int
    kind: str  # "module-level", "function-local" or "TYPE_CHECKING"


# ---------------------------------------------------------------------------------------------
# the package layout from pyproject.toml


def load_pyproject(root: Path) -> dict:
    """The parsed ``pyproject.toml`` of ``root`` ({} when it has none)."""
    path = root / "pyproject.toml"
    if not path.is_file():
        return {}
    with path.open("rb") as f:
        return tomllib.load(f)


def package_folders(root: Path, pyproject: dict) -> dict[str, Path]:
    """Each package's dotted name mapped to its folder, following setuptools' ``package-dir``.

    A package missing from ``package-dir`` lies in its parent package's folder (setuptools'
    rule), or, with no mapped ancestor, at its dotted path under ``root`` (or under the folder
    mapped to ``""``). Without an explicit ``packages`` list, every folder with an
    ``__init__.py`` under the mapped folders is a package.
    """
    st = pyproject.get("tool", {}).get("setuptools", {})
    package_dir: dict[str, str] = dict(st.get("package-dir", {}))
    packages = st.get("packages")

    def folder(name: str) -> Path:
        parts = name.split(".")
        for i in range(len(parts), 0, -1):
            prefix = ".".join(parts[:i])
            if prefix in package_dir:
                return root.joinpath(package_dir[prefix], *parts[i:])
        return root.joinpath(package_dir.get("", "."), *parts)

    if isinstance(packages, list):
        return {name: folder(name) for name in packages}
    found: dict[str, Path] = {}
    for name, rel in package_dir.items():
        base = root / rel
        for init in sorted(base.rglob("__init__.py")):
            sub = init.parent.relative_to(base).parts
            dotted = ".".join(([name] if name else []) + list(sub))
            if dotted:
                found.setdefault(dotted, init.parent)
    return found


def package_modules(root: Path, pyproject: dict) -> dict[str, Module]:
    """Every module of the package by dotted name (``pkg.__init__`` is the module ``pkg``)."""
    modules: dict[str, Module] = {}
    for package, path in sorted(package_folders(root, pyproject).items()):
        for file in sorted(path.glob("*.py")):
            if file.stem == "__init__":
                modules[package] = Module(package, file, True)
            else:
                modules[f"{package}.{file.stem}"] = Module(f"{package}.{file.stem}", file, False)
    return modules


def checked_files(root: Path, modules: dict[str, Module]) -> list[Path]:
    """The files of the function and duplicate checks: the package's modules and ``benchmarks/``."""
    files = {m.path.resolve() for m in modules.values()}
    for extra in EXTRA_DIRS:
        files.update(p.resolve() for p in (root / extra).rglob("*.py") if "__pycache__" not in p.parts)
    return sorted(files)


def rel(root: Path, path: Path) -> str:
    """``path`` relative to ``root`` when it lies under it (as POSIX text)."""
    try:
        return path.resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        return path.as_posix()


def parse(path: Path) -> ast.Module:
    """The syntax tree of one file."""
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


# ---------------------------------------------------------------------------------------------
# functions


def _decorator_name(node: ast.expr) -> str:
    """The last dotted part of a decorator (``numba.njit(cache=True)`` -> ``njit``)."""
    if isinstance(node, ast.Call):
        node = node.func
    if isinstance(node, ast.Attribute):
        return node.attr
    if isinstance(node, ast.Name):
        return node.id
    return ""


def is_jitted(node: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    """Whether a function carries a numba jit decorator."""
    return any(_decorator_name(d) in JIT_DECORATORS for d in node.decorator_list)


def iter_functions(tree: ast.AST, prefix: str = "") -> Iterator[tuple[str, ast.FunctionDef | ast.AsyncFunctionDef]]:
    """Every function of a tree with its qualified name (``Class.method``, ``outer.inner``)."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            name = f"{prefix}{node.name}"
            yield name, node
            yield from iter_functions(node, f"{name}.")
        elif isinstance(node, ast.ClassDef):
            yield from iter_functions(node, f"{prefix}{node.name}.")
        else:
            yield from iter_functions(node, prefix)


def function_length(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines from the ``def`` line to the last line of the body (decorators excluded)."""
    assert node.end_lineno is not None
    return node.end_lineno - node.lineno + 1


def long_functions(root: Path, files: Sequence[Path], max_lines: int, max_jit_lines: int) -> list[str]:
    """``file:line function length (limit N)`` for every function over its limit."""
    out: list[str] = []
    for path in files:
        for name, node in iter_functions(parse(path)):
            limit = max_jit_lines if is_jitted(node) else max_lines
            length = function_length(node)
            if length > limit:
                kind = ", numba" if is_jitted(node) else ""
                out.append(f"{rel(root, path)}:{node.lineno} {name} {length} (limit {limit}{kind})")
    return out


# ---------------------------------------------------------------------------------------------
# mypy


def ignore_errors_lines(root: Path, pyproject: dict) -> list[str]:
    """Every ``ignore_errors`` key of the mypy tables of ``pyproject.toml``, with its line."""
    path = root / "pyproject.toml"
    if not path.is_file():
        return []
    out: list[str] = []
    table = ""
    overrides_seen = 0
    modules_of_override: list[str] = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        header = re.match(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$", line)
        if header:
            table = header.group(1)
            if table == "tool.mypy.overrides":
                overrides_seen += 1
            continue
        if (table == "tool.mypy" or table.startswith("tool.mypy.")) and re.match(r"^\s*ignore_errors\s*=", line):
            where = f"[{table}]" if table == "tool.mypy" else f"[[{table}]] #{overrides_seen}"
            modules_of_override = _override_modules(pyproject, overrides_seen) if table != "tool.mypy" else []
            what = f" for {', '.join(modules_of_override)}" if modules_of_override else ""
            out.append(f"pyproject.toml:{number} {where} {line.strip()}{what}")
    # a key the line scan cannot see (e.g. an inline table) still counts
    mypy = pyproject.get("tool", {}).get("mypy", {})
    parsed = int("ignore_errors" in mypy) + sum("ignore_errors" in o for o in mypy.get("overrides", []))
    if parsed > len(out):
        out.append(f"pyproject.toml: {parsed - len(out)} more ignore_errors key(s) in the mypy configuration")
    return out


def _override_modules(pyproject: dict, index: int) -> list[str]:
    """The ``module`` list of the ``index``-th (1-based) mypy override table."""
    overrides = pyproject.get("tool", {}).get("mypy", {}).get("overrides", [])
    if not 0 < index <= len(overrides):
        return []
    modules = overrides[index - 1].get("module", [])
    return [modules] if isinstance(modules, str) else list(modules)


# ---------------------------------------------------------------------------------------------
# import circles


def _is_type_checking(test: ast.expr) -> bool:
    """Whether an ``if`` test is ``TYPE_CHECKING`` or ``typing.TYPE_CHECKING``."""
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST, kind: str = "module-level") -> Iterator[tuple[ast.Import | ast.ImportFrom, str]]:
    """Every import statement of a tree with where it stands."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node, kind
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            yield from _imports(node, "function-local")
        elif isinstance(node, ast.If) and _is_type_checking(node.test) and kind == "module-level":
            for child in node.body:
                yield from _imports(ast.Module(body=[child], type_ignores=[]), "TYPE_CHECKING")
            for child in node.orelse:
                yield from _imports(ast.Module(body=[child], type_ignores=[]), kind)
        else:
            yield from _imports(node, kind)


def _resolve(name: str, modules: dict[str, Module]) -> str | None:
    """The deepest module of the package that ``name`` (a dotted path) names, if any."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        prefix = ".".join(parts[:i])
        if prefix in modules:
            return prefix
    return None


def _targets(node: ast.Import | ast.ImportFrom, module: Module, modules: dict[str, Module]) -> set[str]:
    """The package modules one import statement of ``module`` imports."""
    found: set[str] = set()
    if isinstance(node, ast.Import):
        for alias in node.names:
            target = _resolve(alias.name, modules)
            if target:
                found.add(target)
        return found
    if node.level:
        package = module.name if module.is_package else module.name.rpartition(".")[0]
        parts = package.split(".")
        if node.level - 1 >= len(parts):
            return found  # beyond the top package: not ours
        base = ".".join(parts[: len(parts) - (node.level - 1)])
        base = f"{base}.{node.module}" if node.module else base
    else:
        if node.module is None:
            return found
        base = node.module
    for alias in node.names:
        sub = f"{base}.{alias.name}"
        if sub in modules:
            found.add(sub)
        else:
            target = _resolve(base, modules)
            if target:
                found.add(target)
    return found


def import_graph(modules: dict[str, Module]) -> tuple[list[Edge], list[Edge]]:
    """The import edges among the package's modules, and those exempted by ``# import-cycle-ok:``."""
    edges: list[Edge] = []
    exempt: list[Edge] = []
    for module in modules.values():
        lines = module.path.read_text(encoding="utf-8").splitlines()
        for node, kind in _imports(parse(module.path)):
            end = node.end_lineno or node.lineno
            ok = any(CYCLE_OK.search(lines[i - 1]) for i in range(node.lineno, end + 1))
            for target in sorted(_targets(node, module, modules)):
                if target == module.name:
                    continue
                (exempt if ok else edges).append(Edge(module.name, target, node.lineno, kind))
    return edges, exempt


def strongly_connected(nodes: Sequence[str], edges: Sequence[Edge]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    succ: dict[str, list[str]] = {n: [] for n in nodes}
    for e in edges:
        succ.setdefault(e.source, []).append(e.target)
        succ.setdefault(e.target, [])
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    counter = 0
    for start in sorted(succ):
        if start in index:
            continue
        work: list[tuple[str, int]] = [(start, 0)]
        while work:
            node, i = work.pop()
            if i == 0:
                index[node] = low[node] = counter
                counter += 1
                stack.append(node)
                on_stack.add(node)
            children = sorted(set(succ[node]))
            if i < len(children):
                work.append((node, i + 1))
                child = children[i]
                if child not in index:
                    work.append((child, 0))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            if low[node] == index[node]:
                component: list[str] = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    out.append(sorted(component))
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
    return sorted(out)


def import_cycles(root: Path, modules: dict[str, Module]) -> list[str]:
    """One entry per import circle: its modules, then each import line inside it."""
    edges, _ = import_graph(modules)
    out: list[str] = []
    for component in strongly_connected(sorted(modules), edges):
        members = set(component)
        lines = [f"import circle among {', '.join(component)}:"]
        for e in sorted(edges, key=lambda e: (e.source, e.line, e.target)):
            if e.source in members and e.target in members:
                lines.append(f"    {rel(root, modules[e.source].path)}:{e.line} imports {e.target} ({e.kind})")
        out.append("\n".join(lines))
    return out


# ---------------------------------------------------------------------------------------------
# duplicates


def duplicates(root: Path, files: Sequence[Path], min_lines: int) -> list[str]:
    """pylint's R0801 findings over ``files``, each as pylint prints it."""
    if not files:
        return []
    cmd = [
        sys.executable,
        "-m",
        "pylint",
        "--rcfile=/dev/null",
        "--disable=all",
        "--enable=duplicate-code",
        f"--min-similarity-lines={min_lines}",
        "--ignore-imports=y",
        "--ignore-docstrings=y",
        "--ignore-comments=y",
        "--score=n",
        "--persistent=n",
        "--jobs=1",
        *[rel(root, f) for f in files],
    ]
    try:
        proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True, check=False)
    except OSError as exc:  # pragma: no cover
        return [f"pylint could not run: {exc}"]
    if "No module named pylint" in proc.stderr:
        return ["pylint is not installed (pip install pylint, or the test extra)"]
    if proc.returncode & 1 or proc.returncode & 32:  # fatal error or usage error
        return [f"pylint failed (exit {proc.returncode}):\n{proc.stdout}{proc.stderr}"]
    findings: list[str] = []
    current: list[str] = []
    for line in proc.stdout.splitlines():
        if "R0801" in line:
            if current:
                findings.append("\n    ".join(current))
            current = [line]
        elif current and line.strip() and not line.startswith("*****"):
            current.append(line)
    if current:
        findings.append("\n    ".join(current))
    return findings


# ---------------------------------------------------------------------------------------------


def run(root: Path, checks: Sequence[str], max_lines: int, max_jit_lines: int, min_similarity: int) -> int:
    """Run the chosen checks on ``root``, print what they find; 1 when anything was found, else 0."""
    pyproject = load_pyproject(root)
    modules = package_modules(root, pyproject)
    files = checked_files(root, modules)
    failed = False
    sections = {
        "functions": (
            f"functions over {max_lines} lines (numba-jitted over {max_jit_lines}): file:line function length",
            lambda: long_functions(root, files, max_lines, max_jit_lines),
        ),
        "mypy": ("ignore_errors in the mypy configuration", lambda: ignore_errors_lines(root, pyproject)),
        "cycles": ("import circles among the package's modules", lambda: import_cycles(root, modules)),
        "duplicates": (
            f"duplicated blocks (pylint R0801, {min_similarity} lines or more)",
            lambda: duplicates(root, files, min_similarity),
        ),
    }
    for check in checks:
        title, find = sections[check]
        try:
            findings = find()
        except SyntaxError as exc:  # a file that does not parse fails every check that reads it
            title = "file that does not parse"
            findings = [f"{rel(root, Path(exc.filename or '?'))}:{exc.lineno} {exc.msg}"]
        if findings:
            failed = True
            print(f"FAIL {check}: {len(findings)} {title}")
            for f in findings:
                print(f"  {f}")
        else:
            print(f"ok   {check}")
    print(f"{len(modules)} package modules, {len(files)} files checked under {root}")
    return 1 if failed else 0


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("root", nargs="?", default=".", help="repository root (default: the current folder)")
    ap.add_argument("--check", action="append", choices=CHECKS, help="run only this check (repeatable)")
    ap.add_argument("--max-lines", type=int, default=80, help="longest function allowed (lines)")
    ap.add_argument("--max-jit-lines", type=int, default=120, help="longest numba-jitted function allowed (lines)")
    ap.add_argument("--min-similarity-lines", type=int, default=8, help="shortest duplicated block reported")
    args = ap.parse_args(argv)
    root = Path(args.root)
    if not root.is_dir():
        ap.error(f"not a folder: {root}")
    return run(root, args.check or list(CHECKS), args.max_lines, args.max_jit_lines, args.min_similarity_lines)


if __name__ == "__main__":
    sys.exit(main())
