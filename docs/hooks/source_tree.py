"""MkDocs hook: lay the ``frictiongym`` package out as one folder for mkdocstrings.

The repository root is the package root of ``frictiongym`` (``[tool.setuptools] package-dir``
in pyproject.toml): its folders ``cli/``, ``envs/``, ``agents/``, ``eval/`` and ``train/`` are
the subpackages. griffe, which mkdocstrings uses to read the source without importing it, finds
a package by its folder's name, and the checkout's folder may have any name (and holds tests,
benchmarks and virtual environments beside the package), so this hook builds ``frictiongym/``
in a temporary folder: links to the root package's own modules and to the folder of each
subpackage, found through the import system (so it is right for an editable and a regular
install alike), and points the Python handler of mkdocstrings at it. The folder is removed when the build ends: a build writes
nothing outside its ``site_dir``.

The hook also makes the snippet paths (``--8<-- "README.md:quickstart"``) relative to the
folder of ``mkdocs.yml``, not to the working directory, so ``mkdocs build -f PATH/mkdocs.yml``
works from anywhere.
"""

from __future__ import annotations

import importlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from mkdocs.plugins import event_priority

#: The subpackages of frictiongym: the folders of the repository root, which is the package root.
MAPPED = ("cli", "envs", "agents", "eval", "train")
#: The temporary folder of this build (one per process, reused by ``mkdocs serve``'s rebuilds).
_staging: Path | None = None


def _package_dir(name: str) -> Path:
    module = importlib.import_module(name)
    return Path(str(module.__file__)).resolve().parent


def lay_out(root: Path) -> Path:
    """Create ``root/frictiongym`` (replacing an older one); returns it."""
    target = root / "frictiongym"
    if target.exists() or target.is_symlink():
        shutil.rmtree(target)
    target.mkdir(parents=True)
    top = _package_dir("frictiongym")
    for entry in top.iterdir():  # the root package's own modules, not the whole repository
        if entry.is_file() and entry.suffix in {".py", ".typed"}:
            os.symlink(entry, target / entry.name)
    for name in MAPPED:
        link = target / name
        if link.exists() or link.is_symlink():
            link.unlink()
        os.symlink(_package_dir(f"frictiongym.{name}"), link)
    return target


@event_priority(100)  # before mkdocstrings, whose handler globs its paths in on_config
def on_config(config: Any) -> Any:
    global _staging
    if _staging is None:
        _staging = Path(tempfile.mkdtemp(prefix="frictiongym-docs-src-"))
    lay_out(_staging)
    handlers = config["plugins"]["mkdocstrings"].config["handlers"]
    handlers.setdefault("python", {})["paths"] = [str(_staging)]
    root = Path(config["config_file_path"]).resolve().parent
    config["mdx_configs"].setdefault("pymdownx.snippets", {})["base_path"] = [str(root)]
    return config


def on_shutdown() -> None:
    global _staging
    if _staging is not None:
        shutil.rmtree(_staging, ignore_errors=True)
        _staging = None
