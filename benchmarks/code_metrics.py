"""Structure figures of the source tree (issue 13): lines per module, the longest functions, test count.

    python benchmarks/code_metrics.py [ROOT] [--json]

Counts physical lines of every ``.py`` file of the package folders (envs, agents, eval, train,
cli, and frictiongym of checkouts before 0.3), the longest functions by line span (decorators excluded), and the test functions
under ``tests/`` (a parametrized test counts once; ``pytest --collect-only -q`` gives the
expanded count). Pure ``ast``: nothing is imported, so it measures any checkout, e.g. an older
commit in a ``git worktree``.
"""

from __future__ import annotations

import argparse
import ast
import json
import sys
from pathlib import Path

PACKAGE_DIRS = ("envs", "agents", "eval", "train", "cli", "frictiongym")


def functions(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno is not None:
            out.append((node.end_lineno - node.lineno + 1, node.name))
    return out


def metrics(root: Path, top: int = 10) -> dict:
    modules: dict[str, int] = {}
    longest: list[tuple[int, str]] = []
    for d in PACKAGE_DIRS:
        for path in sorted((root / d).rglob("*.py")):
            rel = str(path.relative_to(root))
            modules[rel] = len(path.read_text(encoding="utf-8").splitlines())
            longest += [(n, f"{rel}:{name}") for n, name in functions(path)]
    tests = 0
    for path in sorted((root / "tests").glob("test_*.py")):
        tests += sum(1 for n, name in functions(path) if name.startswith("test_"))
    longest.sort(reverse=True)
    lines = sorted(modules.values())
    return {
        "modules": len(modules),
        "lines_total": sum(lines),
        "lines_median": lines[len(lines) // 2],
        "largest_modules": sorted(modules.items(), key=lambda kv: -kv[1])[:top],
        "longest_functions": [{"lines": n, "function": f} for n, f in longest[:top]],
        "test_functions": tests,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", nargs="?", default=str(Path(__file__).resolve().parents[1]))
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    m = metrics(Path(args.root))
    if args.json:
        json.dump(m, sys.stdout, indent=1)
        print()
        return
    print(f"{m['modules']} modules, {m['lines_total']} lines (median {m['lines_median']}); {m['test_functions']} tests")
    for name, n in m["largest_modules"]:
        print(f"  {n:5d}  {name}")
    print("longest functions:")
    for f in m["longest_functions"]:
        print(f"  {f['lines']:5d}  {f['function']}")


if __name__ == "__main__":
    main()
