"""Make numba's on-disk cache fail safe: a corrupted cache file is a cache miss, not a crash.

The kernels are compiled with ``@njit(cache=True)``; numba keeps an index (``*.nbi``) and data
files (``*.nbc``) next to the sources (or under ``NUMBA_CACHE_DIR``). numba 0.68 already treats a
*missing* or *stale* entry (other numba version, changed source) as a miss, but a truncated or
overwritten file (a full disk, a killed copy, a broken sync) makes ``pickle`` raise inside the
first call of the kernel, and every later run fails the same way until someone deletes the
folder by hand.

:func:`guard_numba_cache` wraps the two places where numba reads those files:

* ``IndexDataCacheFile._load_index``: an unreadable index reads as empty, so the entry is
  recompiled and :meth:`save` writes a fresh index over the broken one;
* ``Cache.load_overload``: an unreadable (or unloadable) data file is a miss, so the function is
  recompiled and its data file rewritten.

Each recovery emits one :class:`RuntimeWarning`. Writes are untouched: numba already writes to
a temporary file and renames it, so two processes compiling at once cannot tear a file. The
guard is installed once, by importing :mod:`frictiongym.envs.core`, and leaves numba alone if
its cache classes do not have the expected shape (another numba version).

:func:`allow_uncached` covers a read-only install with a read-only HOME and no
``NUMBA_CACHE_DIR``: there numba raises ``RuntimeError: cannot cache function ... no locator
available`` while the package is being imported. The kernels then run uncached (compiled in
every process) after one warning.

:func:`stamp_with_jitted_siblings` closes a hole in numba's invalidation: an entry is stale
when *its own* source file changes, but a kernel inlines the jitted functions of other modules
(``envs/step_kernel.py`` compiles ``envs/core/kernel.py``'s substep into its own machine code),
so after an edit of ``kernel.py`` the cached env step would go on running the old substep
(numba issue #6845; it broke a bit-identity test once in development). The stamp of every
function of this package is therefore the digest of all of the package's modules that hold
jitted code *and of every module they import* (:func:`jitted_closure`, from the import graph:
the kernels also freeze the constants of ``envs/spaces.py``, ``envs/core/layout.py`` and
``envs/info_schema.py``; :func:`jitted_sources_digest`): any edit there recompiles every
kernel of the package once. Functions of other packages keep numba's own stamp.

:func:`fork_safe_threading` picks numba's fork-safe threading layer unless the user chose one
(``NUMBA_THREADING_LAYER``): GNU OpenMP, numba's default where it is installed, kills a forked
child (``SubprocVecEnv``, ``multiprocessing`` with fork) that steps the parallel kernel after the
parent did.
"""

from __future__ import annotations

import functools
import warnings
from typing import Any

_MARK = "_frictiongym_guarded"


def guard_numba_cache() -> bool:
    """Install the guard (idempotent). Returns True if it is in place."""
    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover - numba is a hard dependency
        return False
    index_cls = getattr(caching, "IndexDataCacheFile", None)
    cache_cls = getattr(caching, "Cache", None)
    load_index = getattr(index_cls, "_load_index", None)
    load_overload = getattr(cache_cls, "load_overload", None)
    if not (callable(load_index) and callable(load_overload)):
        return False
    if getattr(load_index, _MARK, False):
        return True
    warned: set[str] = set()  # numba reads an index twice per compile (load, then save): warn once

    def _warn(what: str, exc: Exception) -> None:
        if what not in warned:
            warned.add(what)
            warnings.warn(
                f"numba cache {what} is unreadable ({type(exc).__name__}: {exc}); recompiling",
                RuntimeWarning,
                stacklevel=3,
            )

    @functools.wraps(load_index)
    def _load_index(self: Any) -> dict[Any, Any]:
        try:
            index: dict[Any, Any] = load_index(self)
            return index
        except Exception as exc:  # unpickling garbage can raise almost anything
            _warn(f"index {getattr(self, '_index_path', '?')}", exc)
            return {}

    @functools.wraps(load_overload)
    def _load_overload(self: Any, sig: Any, target_context: Any) -> Any:
        try:
            return load_overload(self, sig, target_context)
        except Exception as exc:
            _warn(f"entry of {getattr(self, '_name', '?')}", exc)
            return None

    setattr(_load_index, _MARK, True)
    setattr(_load_overload, _MARK, True)
    index_cls._load_index = _load_index  # type: ignore[union-attr]
    cache_cls.load_overload = _load_overload  # type: ignore[union-attr]
    return True


def allow_uncached() -> bool:
    """Let ``@njit(cache=True)`` fall back to no cache when numba finds no writable cache
    location (idempotent; one warning per process). Returns True if the fallback is in place."""
    try:
        from numba.core import caching, dispatcher
    except ImportError:  # pragma: no cover
        return False
    cls = getattr(dispatcher, "Dispatcher", None)
    enable = getattr(cls, "enable_caching", None)
    null = getattr(caching, "NullCache", None)
    if not (callable(enable) and null is not None):
        return False
    if getattr(enable, _MARK, False):
        return True
    warned: list[bool] = []

    @functools.wraps(enable)
    def _enable_caching(self: Any) -> None:
        try:
            enable(self)
        except RuntimeError as exc:
            if "no locator available" not in str(exc):
                raise
            if not warned:
                warned.append(True)
                warnings.warn(
                    "frictiongym: no writable numba cache location (read-only install and HOME; set "
                    "NUMBA_CACHE_DIR to a writable folder to cache): the kernels compile in every process",
                    RuntimeWarning,
                    stacklevel=2,
                )
            self._cache = null()

    setattr(_enable_caching, _MARK, True)
    cls.enable_caching = _enable_caching  # type: ignore[union-attr]
    return True


#: The package's root: the folder above ``envs/`` (``frictiongym`` when installed, the
#: repository root in a checkout; only ``envs/`` holds jitted code).
PACKAGE_ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


def _imports_numba(tree: Any) -> bool:
    import ast

    for node in ast.walk(tree):
        if isinstance(node, ast.Import) and any(a.name.split(".")[0] == "numba" for a in node.names):
            return True
        if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").split(".")[0] == "numba":
            return True
    return False


def _module_file(base: Any, parts: list[str]) -> Any:
    """The file of module ``parts`` (relative to ``base``, the folder above ``envs/``): a
    ``.py`` file or a package's ``__init__.py``; None outside ``envs/`` or where none exists."""
    if not parts or parts[0] != "envs":
        return None
    path = base.joinpath(*parts)
    for candidate in (path.with_suffix(".py"), path / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imported_files(base: Any, path: Any, tree: Any) -> set[Any]:
    """The files of ``envs/`` that module ``path`` imports (relative imports, and absolute ones
    through ``frictiongym.envs``), with the ``__init__.py`` of every package on the way."""
    import ast

    own = list(path.relative_to(base).with_suffix("").parts)
    package = own[:-1] if own[-1] != "__init__" else own[:-1]
    targets: list[list[str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                names = alias.name.split(".")
                if names[0] == "frictiongym":
                    targets.append(names[1:])
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = package[: len(package) - (node.level - 1)] if node.level > 1 else package
                mod = anchor + (node.module.split(".") if node.module else [])
            elif (node.module or "").split(".")[0] == "frictiongym":
                mod = (node.module or "").split(".")[1:]
            else:
                continue
            targets.append(mod)
            targets += [mod + [alias.name] for alias in node.names]  # ``from . import spaces``
    found = set()
    for target in targets:
        for k in range(1, len(target) + 1):  # the packages on the way are imported too
            f = _module_file(base, target[:k])
            if f is not None:
                found.add(f)
    return found


def jitted_closure(root: Any = None) -> list[Any]:
    """The ``.py`` files under ``root/envs`` (default: :data:`PACKAGE_ROOT`) whose values the
    jitted kernels may capture: every module that imports numba, and, transitively, every module
    of ``envs/`` it imports (from the import graph, parsed with :mod:`ast`), in path order.

    A kernel freezes the module-level constants it reads (``OBS_BOUND`` of ``envs/spaces.py``,
    the row layout of ``envs/core/layout.py``, the info columns of ``envs/info_schema.py``) into
    its machine code, so an edit of any of them must invalidate the cache."""
    import ast
    from pathlib import Path

    base = Path(root) if root is not None else PACKAGE_ROOT
    trees = {}
    for path in sorted((base / "envs").rglob("*.py")):
        try:
            trees[path] = ast.parse(path.read_bytes(), filename=str(path))
        except SyntaxError:  # a module that does not parse cannot be imported either: hash it
            trees[path] = None
    todo = [p for p, t in trees.items() if t is None or _imports_numba(t)]
    seen = set(todo)
    while todo:
        path = todo.pop()
        tree = trees.get(path)
        if tree is None:
            continue
        for dep in _imported_files(base, path, tree):
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return sorted(seen)


def jitted_sources_digest(root: Any = None) -> bytes:
    """SHA-256 over the paths and contents of :func:`jitted_closure`'s files, in path order."""
    import hashlib
    from pathlib import Path

    base = Path(root) if root is not None else PACKAGE_ROOT
    h = hashlib.sha256()
    for path in jitted_closure(base):
        h.update(str(path.relative_to(base)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.digest()


def stamp_with_jitted_siblings() -> bool:
    """Make the cache stamp of this package's jitted functions cover every module with jitted
    code (see the module docstring; idempotent). Returns True if it is in place."""
    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover
        return False
    mixin = getattr(caching, "_SourceFileBackedLocatorMixin", None)
    own = getattr(mixin, "get_source_stamp", None)
    if not callable(own):
        return False
    if getattr(own, _MARK, False):
        return True
    root = str(PACKAGE_ROOT / "envs") + __import__("os").sep  # the package's jitted code, not a venv's
    digests: dict[tuple[tuple[str, int, int], ...], bytes] = {}

    @functools.wraps(own)
    def get_source_stamp(self: Any) -> Any:
        stamp = own(self)
        if not str(getattr(self, "_py_file", "")).startswith(root):
            return stamp
        # one digest per process and state of the files (a changed file changes the key)

        files = sorted((PACKAGE_ROOT / "envs").rglob("*.py"))
        key = tuple((str(f), f.stat().st_mtime_ns, f.stat().st_size) for f in files)
        if key not in digests:
            digests[key] = jitted_sources_digest()
        return (stamp, digests[key])

    setattr(get_source_stamp, _MARK, True)
    mixin.get_source_stamp = get_source_stamp  # type: ignore[union-attr]
    return True


#: The threading layer chosen when the user set none: fork-safe (TBB, Intel OpenMP or numba's
#: own workqueue), never GNU OpenMP.
DEFAULT_THREADING_LAYER = "forksafe"


def fork_safe_threading() -> str:
    """Select :data:`DEFAULT_THREADING_LAYER` unless ``NUMBA_THREADING_LAYER`` is set; returns
    the layer setting in force. Must run before the first parallel kernel call."""
    import os

    import numba

    config: Any = numba.config  # its settings are module attributes set from the environment
    if os.environ.get("NUMBA_THREADING_LAYER"):
        return str(config.THREADING_LAYER)
    config.THREADING_LAYER = DEFAULT_THREADING_LAYER
    return DEFAULT_THREADING_LAYER


__all__ = [
    "DEFAULT_THREADING_LAYER",
    "allow_uncached",
    "fork_safe_threading",
    "guard_numba_cache",
    "jitted_closure",
    "jitted_sources_digest",
    "stamp_with_jitted_siblings",
]
