"""pytest plugin (``-p checkout_layout`` in pyproject.toml): collect the repository root as a plain
folder, not as a package.

The repository root is the package root of ``frictiongym`` (its ``__init__.py``), so pytest would
make it a ``Package`` node and import that ``__init__.py`` under the name of the checkout's folder
(a second copy of the package, ``main`` for ``/work/main``; and no test at all runs from a folder
whose name is not a Python identifier, such as ``frictiongym-0.3``). The tests import the
installed ``frictiongym`` as users do, so the root needs no import of its own.
"""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.hookimpl(tryfirst=True)
def pytest_collect_directory(path: Path, parent: pytest.Collector) -> pytest.Collector | None:
    if path == ROOT:
        return pytest.Dir.from_parent(parent, path=path)
    return None
