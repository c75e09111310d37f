"""Atomic file writes: a reader never sees a half-written result or cache file.

Each file is written to a temporary file in the same folder and moved into place with
:func:`os.replace`, which is atomic on POSIX and Windows for paths on one file system.
"""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any


def atomic_write(path: str | os.PathLike[str], writer: Callable[[Path], Any]) -> Path:
    """Call ``writer(tmp_path)`` on a temporary file next to ``path``, then move it into place.

    Parent folders are created. The temporary name keeps ``path``'s suffix (stable-baselines3's
    ``save`` appends ``.zip`` otherwise); the file is flushed to disk before the rename and gets
    ordinary permissions (``mkstemp`` would leave 0600). On any failure the old file stays."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=f".tmp{target.suffix}", dir=target.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    umask = os.umask(0)
    os.umask(umask)
    try:
        writer(tmp)
        os.chmod(tmp, 0o666 & ~umask)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()
    return target


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_write`); returns the path."""
    return atomic_write(path, lambda p: p.write_bytes(data))


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> Path:
    """Write ``obj`` as indented, strict JSON (no NaN/inf: use None) atomically."""
    return atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False, allow_nan=False) + "\n")


def git_commit(folder: str | os.PathLike[str], pathspec: tuple[str, ...] = (), untracked: bool = False) -> str | None:
    """HEAD of the git checkout holding ``folder``, with ``+dirty`` when its files (only those
    under ``pathspec``, when given; new untracked ones too with ``untracked``) differ from it;
    None outside a git checkout. The provenance stamp of result files and exported artefacts."""
    where = str(Path(folder).resolve())
    try:
        sha = subprocess.run(
            ["git", "-C", where, "rev-parse", "HEAD"], capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()
        dirty = subprocess.run(
            [
                "git",
                "-C",
                where,
                "status",
                "--porcelain",
                f"--untracked-files={'all' if untracked else 'no'}",
                "--",
                *pathspec,
            ],
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return sha + ("+dirty" if dirty else "")
