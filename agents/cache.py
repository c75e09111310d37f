"""Cache of tuning results (best constants, tuned gains, open-loop schedules) per scenario.

Results live in memory for the process and, when a folder is given, on disk as one small JSON
file per result, written atomically (temporary file + ``os.replace``) so that concurrent
processes never read half a file. The key hashes everything the result depends on: the kind
of result, the scenario (:attr:`~frictiongym.envs.scenario.Scenario.key`: physics, control
rate, observation options; its provenance ``env_id``/``name`` left out), the settings of the
search, and the fingerprint of the code that produced it (:func:`code_fingerprint`: the source
of the simulator, the envs and the agents), so a result from other code is never reused.

The default cache of the API (:func:`default_cache`) keeps results in memory only, or also
under the folder named by the environment variable ``FRICTIONGYM_CACHE_DIR``. The commands
(``frictiongym eval``, ``compare``) keep them on disk by default, in :func:`user_cache_dir`, so
that every run of the same user shares them.

An entry on disk is validated before use: it must be a JSON object with its key, a ``result``
object of finite JSON values, and the SHA-256 of that result (:func:`result_digest`) as written.
A damaged or edited entry is a miss: the result is computed again and the file rewritten, after
one warning naming the file. A cache folder that cannot be written (read-only, full) is a
warning too: the result is kept in memory and the evaluation goes on.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import warnings
from pathlib import Path
from typing import Any

from ..envs.io import atomic_write_json
from ..envs.scenario import Scenario

#: Environment variable naming the default on-disk cache folder.
CACHE_DIR_ENV = "FRICTIONGYM_CACHE_DIR"
#: The tuning results' folder inside the per-user cache folder of frictiongym.
USER_CACHE_SUBDIR = "tuning"
#: Packages whose source decides every cached result (simulator, envs, rollout, agents).
FINGERPRINTED_PACKAGES = ("envs", "agents")


def user_cache_dir() -> Path:
    """The commands' default cache folder: ``$FRICTIONGYM_CACHE_DIR`` where set, else the
    per-user cache folder of the platform (platformdirs; on Linux
    ``~/.cache/frictiongym/tuning``, or under ``$XDG_CACHE_HOME``)."""
    configured = os.environ.get(CACHE_DIR_ENV)
    if configured:
        return Path(configured)
    import platformdirs

    return Path(platformdirs.user_cache_dir("frictiongym", appauthor=False)) / USER_CACHE_SUBDIR


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """A hex digest of the source of :data:`FINGERPRINTED_PACKAGES` (every ``.py`` file, by path
    and content), computed once per process."""
    import importlib

    h = hashlib.sha256()
    for pkg in FINGERPRINTED_PACKAGES:
        module = importlib.import_module(f"frictiongym.{pkg}")
        base = Path(str(module.__file__)).resolve().parent
        for path in sorted(base.rglob("*.py")):
            h.update(f"{pkg}/{path.relative_to(base).as_posix()}".encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def cache_key(kind: str, scenario: Scenario, settings: dict[str, Any], fingerprint: str | None = None) -> str:
    """A hex digest of ``kind``, the scenario, ``settings`` and the code fingerprint."""
    blob = json.dumps(
        {
            "kind": kind,
            "scenario": scenario.physics_dict(),
            "settings": settings,
            "code": fingerprint if fingerprint is not None else code_fingerprint(),
        },
        sort_keys=True,
        default=repr,
    )
    return hashlib.sha256(blob.encode()).hexdigest()


def result_digest(result: dict[str, Any]) -> str:
    """SHA-256 of a result's canonical JSON (sorted keys, no NaN): what an entry on disk carries."""
    return hashlib.sha256(json.dumps(result, sort_keys=True, allow_nan=False).encode()).hexdigest()


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a finite number")


class TuningCache:
    """In-memory (and optionally on-disk) store of JSON-able tuning results."""

    def __init__(self, directory: str | os.PathLike[str] | None = None, announce: str | None = None) -> None:
        """``announce``: a line printed on stderr the first time the folder is used (a command's
        "tuning cache in DIR"), so that nothing is said when the run fails before any tuning."""
        self.directory = Path(directory) if directory is not None else None
        self._memory: dict[str, dict[str, Any]] = {}
        self._announce = announce if directory is not None else None

    def _path(self, kind: str, key: str) -> Path | None:
        if self.directory is None:
            return None
        if self._announce is not None:
            _say(self._announce)
            self._announce = None
        return self.directory / f"{kind}-{key[:20]}.json"

    def get(self, kind: str, key: str) -> dict[str, Any] | None:
        """The stored result, or None. An unreadable file on disk counts as a miss."""
        if key in self._memory:
            return dict(self._memory[key])
        path = self._path(kind, key)
        if path is None or not path.is_file():
            return None
        try:
            stored = json.loads(path.read_text(encoding="utf-8"), parse_constant=_no_constant)
        except (OSError, ValueError) as exc:  # unreadable, not UTF-8, not JSON, NaN/inf
            return self._miss(path, f"it is not a readable JSON file ({type(exc).__name__})")
        if not isinstance(stored, dict) or stored.get("key") != key:
            return self._miss(path, "it is not an entry of this key")
        result = stored.get("result")
        if not isinstance(result, dict):
            return self._miss(path, "its result is not a JSON object")
        if "digest" not in stored:  # written before entries carried a digest: recompute quietly
            return None
        if stored["digest"] != result_digest(result):
            return self._miss(path, "its result does not match its digest (damaged or edited)")
        self._memory[key] = result
        return dict(result)

    @staticmethod
    def _miss(path: Path, why: str) -> None:
        warnings.warn(
            f"tuning cache entry {str(path)!r} ignored: {why}; computing it again", RuntimeWarning, stacklevel=3
        )
        return None

    def put(self, kind: str, key: str, result: dict[str, Any]) -> None:
        """Store ``result`` (JSON-able, finite floats) in memory and, if configured, on disk; a
        folder that cannot be written is a warning (the result stays in memory)."""
        self._memory[key] = dict(result)
        path = self._path(kind, key)
        if path is not None:
            entry = {"kind": kind, "key": key, "code": code_fingerprint(), "digest": result_digest(result)}
            try:
                atomic_write_json(path, {**entry, "result": result})
            except OSError as exc:
                warnings.warn(
                    f"tuning cache folder {str(path.parent)!r} cannot be written ({type(exc).__name__}: "
                    f"{exc.strerror or exc}); the result is kept in memory only",
                    RuntimeWarning,
                    stacklevel=2,
                )

    def clear(self) -> None:
        """Forget the in-memory results (files on disk stay)."""
        self._memory.clear()


def _say(line: str) -> None:
    """``line`` on stderr, above a running progress bar where there is one (tqdm.write)."""
    import sys

    try:
        from tqdm import tqdm
    except ImportError:  # the core install: no progress bars either
        print(line, file=sys.stderr)
    else:
        tqdm.write(line, file=sys.stderr)


_DEFAULT_CACHE: TuningCache | None = None


def default_cache() -> TuningCache:
    """The process-wide cache (on disk under ``$FRICTIONGYM_CACHE_DIR`` if that is set)."""
    global _DEFAULT_CACHE
    if _DEFAULT_CACHE is None:
        _DEFAULT_CACHE = TuningCache(os.environ.get(CACHE_DIR_ENV) or None)
    return _DEFAULT_CACHE
