"""The structure checker of CI (.ci/check_structure.py) on small planted trees.

Each check is run on a tree in a tmp folder where the answer is known: a function one line over
the limit and one at it, a numba kernel under its larger limit and one over it, an import circle
closed by a function-local import (absolute and relative spellings, through the setuptools
mapping of a folder into the package), the same circle exempted by its comment, an
``ignore_errors`` override and a duplicated block.
"""

from __future__ import annotations

import importlib.util
import sys
import textwrap
from pathlib import Path
from types import ModuleType

import pytest

CHECKER = Path(__file__).resolve().parents[1] / ".ci" / "check_structure.py"

PYPROJECT = """\
[project]
name = "pkg"

[tool.setuptools]
package-dir = { "pkg" = "pkg", "pkg.core" = "core" }
packages = ["pkg", "pkg.core", "pkg.core.sub"]

[tool.mypy]
disallow_untyped_defs = true
"""


@pytest.fixture(scope="module")
def checker() -> ModuleType:
    spec = importlib.util.spec_from_file_location("check_structure", CHECKER)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["check_structure"] = module
    spec.loader.exec_module(module)
    return module


def write(root: Path, rel: str, text: str) -> Path:
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def body(n: int, indent: str = "    ") -> str:
    """``n`` distinct statement lines."""
    return "".join(f"{indent}x{i} = {i}\n" for i in range(n))


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A clean tree: the package ``pkg`` in ``pkg/``, its subpackage ``pkg.core`` mapped to ``core/``."""
    write(tmp_path, "pyproject.toml", PYPROJECT)
    write(tmp_path, "pkg/__init__.py", '"""Root."""\n')
    write(tmp_path, "core/__init__.py", '"""Core."""\n')
    write(tmp_path, "core/sub/__init__.py", "")
    write(tmp_path, "core/a.py", "from pkg.core import b\n\n\ndef f():\n    return b\n")
    write(tmp_path, "core/b.py", "VALUE = 1\n")
    write(tmp_path, "tests/test_long.py", "def test_long():\n" + body(200))
    return tmp_path


def run(checker: ModuleType, root: Path, check: str, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = checker.main([str(root), "--check", check])
    return code, capsys.readouterr().out


def test_clean_tree_passes_every_check_but_duplicates(checker, tree, capsys) -> None:
    for check in ("functions", "mypy", "cycles"):
        code, out = run(checker, tree, check, capsys)
        assert code == 0, out
        assert f"ok   {check}" in out


def test_package_modules_follow_the_setuptools_mapping(checker, tree) -> None:
    modules = checker.package_modules(tree, checker.load_pyproject(tree))
    assert sorted(modules) == ["pkg", "pkg.core", "pkg.core.a", "pkg.core.b", "pkg.core.sub"]
    assert modules["pkg.core.a"].path == tree / "core" / "a.py"


def test_a_function_over_80_lines_fails_and_one_at_80_passes(checker, tree, capsys) -> None:
    # def line + 79 body lines = 80; def line + 80 = 81; decorators do not count
    write(tree, "pkg/long.py", "def at_limit():\n" + body(79) + "\n\ndef over():\n" + body(80))
    write(
        tree, "benchmarks/bench.py", "import functools\n\n\n@functools.cache\n@functools.cache\ndef ok():\n" + body(79)
    )
    code, out = run(checker, tree, "functions", capsys)
    assert code == 1
    assert "pkg/long.py:83 over 81 (limit 80)" in out
    assert "at_limit" not in out and "bench.py" not in out and "tests/" not in out
    write(tree, "benchmarks/bench.py", "class Bench:\n    def method(self):\n" + body(80, "        "))
    code, out = run(checker, tree, "functions", capsys)
    assert "benchmarks/bench.py:2 Bench.method 81 (limit 80)" in out


def test_numba_kernels_may_have_120_lines(checker, tree, capsys) -> None:
    write(
        tree,
        "core/kernel.py",
        "import numba\nfrom numba import njit\n\n\n@njit(cache=True)\ndef step():\n"
        + body(110)
        + "\n\n@numba.jit\ndef big():\n"
        + body(120),
    )
    code, out = run(checker, tree, "functions", capsys)
    assert code == 1
    assert "core/kernel.py:120 big 121 (limit 120, numba)" in out
    assert "step" not in out


def test_a_circle_through_a_function_local_import_fails(checker, tree, capsys) -> None:
    # a imports b at module level (absolute, through the mapping); b imports a inside a function
    write(tree, "core/b.py", "VALUE = 1\n\n\ndef g():\n    from . import a\n\n    return a\n")
    code, out = run(checker, tree, "cycles", capsys)
    assert code == 1
    assert "import circle among pkg.core.a, pkg.core.b" in out
    assert "core/a.py:1 imports pkg.core.b (module-level)" in out
    assert "core/b.py:5 imports pkg.core.a (function-local)" in out


def test_relative_imports_across_packages_and_type_checking_count(checker, tree, capsys) -> None:
    # pkg/__init__ -> pkg.core.sub.c (absolute) -> pkg (relative, three dots, under TYPE_CHECKING)
    write(tree, "pkg/__init__.py", "import pkg.core.sub.c\n")
    write(
        tree,
        "core/sub/c.py",
        "from typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n    from ... import core\n    from ...core.b import VALUE\n",
    )
    code, out = run(checker, tree, "cycles", capsys)
    assert code == 0, out  # c -> pkg.core and pkg.core.b: no way back to c
    write(tree, "core/b.py", "import pkg.core.sub.c\n")
    code, out = run(checker, tree, "cycles", capsys)
    assert code == 1
    assert "core/sub/c.py:5 imports pkg.core.b (TYPE_CHECKING)" in out


def test_an_exempt_circle_passes_and_the_comment_needs_a_reason(checker, tree, capsys) -> None:
    exempt = (
        "def g():\n    from pkg.core import a  # import-cycle-ok: a public shortcut that builds an a\n\n    return a\n"
    )
    write(tree, "core/b.py", exempt)
    code, out = run(checker, tree, "cycles", capsys)
    assert code == 0, out
    write(tree, "core/b.py", exempt.replace("import-cycle-ok: a public shortcut that builds an a", "import-cycle-ok:"))
    code, out = run(checker, tree, "cycles", capsys)
    assert code == 1
    assert "core/b.py:2 imports pkg.core.a (function-local)" in out


def test_ignore_errors_in_the_mypy_config_fails(checker, tree, capsys) -> None:
    text = PYPROJECT + '\n[[tool.mypy.overrides]]\nmodule = ["pkg.core.a"]\nignore_errors = true\n'
    write(tree, "pyproject.toml", text)
    code, out = run(checker, tree, "mypy", capsys)
    assert code == 1
    assert "pyproject.toml:13 [[tool.mypy.overrides]] #1 ignore_errors = true for pkg.core.a" in out


def test_a_duplicated_block_fails(checker, tree, capsys) -> None:
    pytest.importorskip("pylint")
    block = "".join(f"    total = total * {i} + data[{i}] - {i * i}\n" for i in range(12))
    write(tree, "core/one.py", "def one(data, total):\n" + block + "    return total\n")
    write(tree, "benchmarks/two.py", '"""Two."""\n\n\ndef two(data, total):\n' + block + "    return total + 1\n")
    write(tree, "tests/test_three.py", "def three(data, total):\n" + block + "    return total\n")
    code, out = run(checker, tree, "duplicates", capsys)
    assert code == 1
    assert "R0801" in out
    assert "total = total * 3 + data[3] - 9" in out
    assert "test_three" not in out  # tests aside
    write(
        tree,
        "benchmarks/two.py",
        '"""Two."""\n\n\ndef two(data, total):\n' + block[: block.index("    total = total * 5")],
    )
    code, out = run(checker, tree, "duplicates", capsys)
    assert code == 0, out  # 5 similar lines: under 8


def test_a_file_that_does_not_parse_fails_with_its_line(checker, tree, capsys) -> None:
    write(tree, "core/broken.py", "def f(:\n    pass\n")
    code, out = run(checker, tree, "functions", capsys)
    assert code == 1
    assert "core/broken.py:1" in out
