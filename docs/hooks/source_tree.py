"""MkDocs hook: lay the ``frictiongym`` package out as one folder for mkdocstrings.

The repository maps its top-level folders ``envs/``, ``agents/``, ``eval/`` and ``train/``
into ``frictiongym.*`` (``[tool.setuptools] package-dir`` in pyproject.toml). griffe, which
mkdocstrings uses to read the source without importing it, follows that mapping only for the
top-level package, so this hook builds ``build/docs-src/frictiongym/``: links to the files of
``frictiongym/`` and to the folder of each mapped subpackage, found through the import system
(so it is right for an editable and a regular install alike). ``mkdocs.yml`` points the
Python handler at ``build/docs-src``.
"""

from __future__ import annotations

import importlib
import os
import shutil
from pathlib import Path
from typing import Any

from mkdocs.plugins import event_priority

#: Subpackages of frictiongym whose source does not live under ``frictiongym/``.
MAPPED = ("envs", "agents", "eval", "train")
STAGING = Path("build") / "docs-src"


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
    for entry in top.iterdir():
        if entry.name != "__pycache__":
            os.symlink(entry, target / entry.name)
    for name in MAPPED:
        link = target / name
        if link.exists() or link.is_symlink():
            link.unlink()
        os.symlink(_package_dir(f"frictiongym.{name}"), link)
    return target


@event_priority(100)  # before mkdocstrings, whose handler globs its paths in on_config
def on_config(config: Any) -> Any:
    lay_out(Path(config["config_file_path"]).resolve().parent / STAGING)
    return config
