"""A corrupted or stale numba cache does not break the simulator; concurrent compiles do not crash (issue 6).

Each case runs a fresh Python process with ``NUMBA_CACHE_DIR`` pointing at its own folder, imports
the package and advances the kernel once. A folder is first filled by one clean run, then copied
and damaged, each cached function with another kind of damage (random bytes, truncated files,
empty data files, a stale and a foreign-version index: one process meets every kind, which keeps
the file at a few compile times on 2 cores); the damaged run must succeed with the same bits,
without a traceback, and leave a repaired cache that the next run loads without compiling. Two
processes compiling into one empty folder at the same time must both succeed.
"""

from __future__ import annotations

import os
import pickle
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # fresh processes compiling into empty numba caches (a cold cache is the point)

#: Import the package (registration included), advance the scalar kernel, print the bits.
STEP = """
import numpy as np
import frictiongym
from frictiongym.envs.core.kernel import advance, new_state
from frictiongym.envs.core.layout import N_OUT
from frictiongym.envs.core.params import paper_params
p = paper_params().to_array()
s = new_state(p)
out = np.zeros(N_OUT)
advance(p, s, 100.0, 50, out)
print(s.tobytes().hex() + out.tobytes().hex())
"""


def _start(cache_dir: Path, debug: bool = False) -> subprocess.Popen[str]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    env.pop("NUMBA_DISABLE_JIT", None)
    if debug:
        env["NUMBA_DEBUG_CACHE"] = "1"  # prints "[cache] data loaded/saved" lines on stdout
    return subprocess.Popen(
        [sys.executable, "-c", STEP], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _finish(proc: subprocess.Popen[str]) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=600)
    return proc.returncode, out, err


def _cache_files(cache_dir: Path) -> list[Path]:
    return sorted(p for p in cache_dir.rglob("*") if p.suffix in (".nbi", ".nbc"))


def _random_bytes(files: list[Path]) -> None:
    rng = np.random.default_rng(0)
    for f in files:
        f.write_bytes(rng.bytes(max(16, f.stat().st_size)))


def _truncated(files: list[Path]) -> None:
    for f in files:
        f.write_bytes(f.read_bytes()[: f.stat().st_size // 2])


def _empty_data(files: list[Path]) -> None:
    for f in files:
        if f.suffix == ".nbc":
            f.write_bytes(b"")


def _stale_index(files: list[Path]) -> None:
    """One index from an older source (stamp changed), the others from another numba version."""
    indexes = [f for f in files if f.suffix == ".nbi"]
    for i, f in enumerate(indexes):
        with f.open("rb") as fh:
            version = pickle.load(fh)
            stamp, overloads = pickle.loads(fh.read())
        if i == 0:
            stamp = ("an older source", stamp)  # any other stamp is stale
        else:
            version = "0.1.0"
        f.write_bytes(pickle.dumps(version, protocol=-1) + pickle.dumps((stamp, overloads), protocol=-1))


CORRUPTIONS: dict[str, Callable[[list[Path]], None]] = {
    "random_bytes": _random_bytes,
    "truncated": _truncated,
    "empty_data_files": _empty_data,
    "stale_or_foreign_index": _stale_index,
}


def _by_function(files: list[Path]) -> dict[str, list[Path]]:
    """The cache files grouped by the function they hold (index and data share the stem)."""
    groups: dict[str, list[Path]] = {}
    for f in files:
        groups.setdefault(f.with_suffix("").name, []).append(f)
    return groups


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    """Every subprocess of this file, run in two waves of concurrent processes."""
    base = tmp_path_factory.mktemp("numba_cache")
    clean = base / "clean"
    code, reference, err = _finish(_start(clean))
    assert code == 0, err
    files = _cache_files(clean)
    assert {f.suffix for f in files} == {".nbi", ".nbc"}, files

    damaged = base / "damaged"
    shutil.copytree(clean, damaged)
    functions = sorted(_by_function(_cache_files(damaged)).items())
    assert len(functions) > len(CORRUPTIONS), [name for name, _ in functions]
    # two functions get the index damage (one stale stamp, one foreign numba version), the others
    # one kind each, round robin: every kind of damage meets at least one function
    kinds = ["stale_or_foreign_index", *sorted(CORRUPTIONS)]
    assigned: dict[str, list[tuple[str, list[Path]]]] = {name: [] for name in CORRUPTIONS}
    for k, item in enumerate(functions):
        assigned[kinds[k % len(kinds)]].append(item)
    for kind, items in assigned.items():
        CORRUPTIONS[kind]([f for _, group in items for f in group])
    applied = {kind: [function for function, _ in items] for kind, items in assigned.items()}
    shared = base / "concurrent"
    shared.mkdir()
    wave1 = {"damaged": _start(damaged), "concurrent_a": _start(shared), "concurrent_b": _start(shared)}
    first = {name: _finish(proc) for name, proc in wave1.items()}
    wave2 = {name: _start(folder, debug=True) for name, folder in (("damaged", damaged), ("concurrent", shared))}
    second = {name: _finish(proc) for name, proc in wave2.items()}
    return {"reference": reference, "first": first, "second": second, "applied": applied}


def _assert_clean_run(result: tuple[int, str, str], reference: str) -> None:
    code, out, err = result
    assert code == 0, err
    assert "Traceback" not in err, err
    assert out.strip().splitlines()[-1] == reference.strip()


def test_damaged_cache_recompiles_and_is_repaired(runs: dict) -> None:
    assert all(runs["applied"].values()), runs["applied"]  # every kind of damage was there
    _assert_clean_run(runs["first"]["damaged"], runs["reference"])
    # the next run loads every function from the repaired cache and compiles nothing
    code, out, err = runs["second"]["damaged"]
    _assert_clean_run((code, out, err), runs["reference"])
    assert "data loaded" in out and "data saved" not in out, out
    assert "RuntimeWarning" not in err, err


def test_damaged_cache_is_reported_once_per_file(runs: dict) -> None:
    _, _, err = runs["first"]["damaged"]
    warnings = [line for line in err.splitlines() if "RuntimeWarning: numba cache" in line]
    assert warnings, err
    assert len(warnings) == len(set(warnings))


def test_two_processes_compiling_into_one_empty_cache_at_once(runs: dict) -> None:
    for name in ("concurrent_a", "concurrent_b"):
        _assert_clean_run(runs["first"][name], runs["reference"])
    code, out, err = runs["second"]["concurrent"]
    _assert_clean_run((code, out, err), runs["reference"])
    assert "data loaded" in out and "data saved" not in out, out


def test_guard_is_installed_and_idempotent() -> None:
    from numba.core import caching

    from frictiongym.envs.core.numba_cache import guard_numba_cache

    before = caching.IndexDataCacheFile._load_index
    assert guard_numba_cache() is True
    assert caching.IndexDataCacheFile._load_index is before  # not wrapped twice


def test_jitted_sources_digest_follows_every_jitted_module(tmp_path: Path) -> None:
    """The digest changes with any module that holds jitted code, not with the others."""
    from frictiongym.envs.core.numba_cache import jitted_sources_digest

    core = tmp_path / "envs" / "core"
    core.mkdir(parents=True)
    (core / "kernel.py").write_text("from numba import njit\n@njit\ndef f(x): return x\n")
    (tmp_path / "envs" / "step.py").write_text("from numba import njit\n")
    (tmp_path / "envs" / "plain.py").write_text("x = 1\n")
    first = jitted_sources_digest(tmp_path)
    (tmp_path / "envs" / "plain.py").write_text("x = 2\n")
    assert jitted_sources_digest(tmp_path) == first
    (core / "kernel.py").write_text("from numba import njit\n@njit\ndef f(x): return x + 1\n")
    assert jitted_sources_digest(tmp_path) != first


def test_digest_covers_the_modules_whose_constants_the_kernels_capture(tmp_path: Path) -> None:
    """From the import graph (issue 24): a change of OBS_BOUND in a copy of envs/spaces.py (no
    njit there, imported by envs/step_kernel.py) changes the digest; an unimported module not."""
    import shutil

    from frictiongym.envs.core.numba_cache import PACKAGE_ROOT, jitted_closure, jitted_sources_digest

    shutil.copytree(PACKAGE_ROOT / "envs", tmp_path / "envs", ignore=shutil.ignore_patterns("__pycache__"))
    names = {p.relative_to(tmp_path).as_posix() for p in jitted_closure(tmp_path)}
    assert {"envs/spaces.py", "envs/core/layout.py", "envs/info_schema.py", "envs/step_kernel.py"} <= names
    assert "envs/rendering.py" not in names and "envs/scenario.py" not in names
    first = jitted_sources_digest(tmp_path)
    spaces = tmp_path / "envs" / "spaces.py"
    text = spaces.read_text()
    assert "OBS_BOUND = 10.0" in text
    spaces.write_text(text.replace("OBS_BOUND = 10.0", "OBS_BOUND = 20.0"))
    assert jitted_sources_digest(tmp_path) != first
    spaces.write_text(text)
    assert jitted_sources_digest(tmp_path) == first
    rendering = tmp_path / "envs" / "rendering.py"
    rendering.write_text(rendering.read_text() + "\nUNUSED = 1\n")
    assert jitted_sources_digest(tmp_path) == first
    layout = tmp_path / "envs" / "core" / "layout.py"
    layout.write_text(layout.read_text() + "\nEXTRA = 1\n")
    assert jitted_sources_digest(tmp_path) != first


def test_a_kernel_stamp_covers_the_modules_it_inlines(tmp_path: Path) -> None:
    """The env step (envs/step_kernel.py) inlines envs/core/kernel.py: its cache stamp holds the
    digest of every jitted module, so an edit of kernel.py recompiles it (numba issue #6845)."""
    from numba import njit

    from frictiongym.envs import step_kernel
    from frictiongym.envs.core.numba_cache import jitted_sources_digest, stamp_with_jitted_siblings

    assert stamp_with_jitted_siblings() is True  # installed at import, not twice
    stamp = step_kernel.env_step._cache._impl.locator.get_source_stamp()
    assert isinstance(stamp, tuple) and stamp[1] == jitted_sources_digest()
    # a jitted function of another package keeps numba's own stamp
    module = tmp_path / "other_package_module.py"
    module.write_text("def f(x):\n    return x\n")
    sys.path.insert(0, str(tmp_path))
    try:
        import other_package_module

        other = njit(cache=True)(other_package_module.f)
        assert not isinstance(other._cache._impl.locator.get_source_stamp(), tuple)
    finally:
        sys.path.remove(str(tmp_path))
