"""The one writer of ``benchmarks/results/<name>.json``: every benchmark's figures with the machine
that measured them and how.

A benchmark calls :func:`start` before it measures (the 1-, 5- and 15-minute load averages, the
date and the exact command line are taken then) and :func:`write` with its figures afterwards::

    run = start("bench_env")
    figures = measure()
    write(run, figures)  # benchmarks/results/bench_env.json

The file holds one record (or, with ``section=``, one record per section, e.g. the two modes of
``bench_sweep.py``)::

    {"name", "command", "date", "git_commit", "machine": {cpu_model, cpu_count, sched_affinity,
     platform, python_version, numpy_version, numba_version, llvmlite_version, numba_threads,
     ... versions of torch / ray / gymnasium where loaded}, "load_average_before",
     "load_average_after", "wall_s", "result": {...}}

``benchmarks/readme_tables.py`` renders the README's tables from these files.
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from frictiongym.envs.io import git_commit as checkout_commit

#: Folder of the committed results.
RESULTS_DIR = Path(__file__).resolve().parent / "results"
#: Modules whose versions are recorded when the benchmark has imported them.
_OPTIONAL_VERSIONS = ("gymnasium", "scipy", "torch", "stable_baselines3", "ray", "optuna")


def result_path(name: str) -> Path:
    """``benchmarks/results/<name>.json``."""
    if not name or "/" in name or name.startswith("."):
        raise ValueError(f"name must be a plain file stem, got {name!r}")
    return RESULTS_DIR / f"{name}.json"


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo (``platform.processor()`` where that is missing)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or ""


def git_commit() -> str | None:
    """HEAD of the repository holding this file, ``+dirty`` when the code (benchmarks and the package's
    folders, untracked files included) differs from it; None outside git."""
    pathspec = ("benchmarks", ":!benchmarks/results", "envs", "agents", "eval", "train")
    return checkout_commit(Path(__file__).resolve().parent.parent, pathspec, untracked=True)


def machine_facts() -> dict[str, Any]:
    """CPU model and count, the cores this process may use, platform, and the versions of Python,
    numpy, numba (with its thread count) and of the optional libraries already imported."""
    facts: dict[str, Any] = {
        "cpu_model": cpu_model(),
        "cpu_count": os.cpu_count(),
        "sched_affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "platform": platform.platform(),
        "python_version": platform.python_version(),
    }
    import numpy

    facts["numpy_version"] = numpy.__version__
    try:
        import llvmlite
        import numba

        facts["numba_version"] = numba.__version__
        facts["llvmlite_version"] = llvmlite.__version__
        facts["numba_threads"] = numba.config.NUMBA_NUM_THREADS
        facts["numba_threading_layer_env"] = os.environ.get("NUMBA_THREADING_LAYER")
    except ImportError:
        facts["numba_version"] = None
    for mod in _OPTIONAL_VERSIONS:
        if mod in sys.modules:
            facts[f"{mod}_version"] = getattr(sys.modules[mod], "__version__", None)
    return facts


def command_line(argv: list[str] | None = None) -> str:
    """The command as typed from the repository root: ``python benchmarks/x.py --flag ...``."""
    args = sys.argv if argv is None else argv
    script = Path(args[0]) if args else Path("?")
    try:
        shown = str(script.resolve().relative_to(Path(__file__).resolve().parent.parent))
    except ValueError:
        shown = str(script)
    return shlex.join(["python", shown, *args[1:]])


@dataclass
class Run:
    """A benchmark run in progress: what :func:`start` recorded."""

    name: str
    command: str
    date: str
    load_average_before: list[float]
    git_commit: str | None
    t0: float = field(default_factory=time.perf_counter)


def start(name: str, argv: list[str] | None = None) -> Run:
    """Record the load average, date (UTC, ISO 8601), git commit and command line before measuring.

    Args:
        name: the result file's stem, ``benchmarks/results/<name>.json``.
        argv: the script's full argv (default ``sys.argv``).
    """
    result_path(name)
    return Run(
        name=name,
        command=command_line(argv),
        date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        load_average_before=list(os.getloadavg()),
        git_commit=git_commit(),
    )


def record(run: Run, result: Any) -> dict[str, Any]:
    """The record of a finished run: the facts of :func:`start`, the machine, the load after, ``result``."""
    return {
        "name": run.name,
        "command": run.command,
        "date": run.date,
        "git_commit": run.git_commit,
        "machine": machine_facts(),
        "load_average_before": run.load_average_before,
        "load_average_after": list(os.getloadavg()),
        "wall_s": time.perf_counter() - run.t0,
        "result": result,
    }


def write(run: Run, result: Any, *, section: str | None = None, path: Path | None = None) -> Path:
    """Write ``result`` with the run's facts to ``benchmarks/results/<name>.json`` (or ``path``).

    With ``section``, the file holds ``{"sections": {section: record, ...}}`` and the other
    sections already in it are kept. Returns the path written.
    """
    out = path or result_path(run.name)
    rec = record(run, result)
    if section is not None:
        data = json.loads(out.read_text()) if out.is_file() else {}
        sections = data.get("sections", {}) if isinstance(data, dict) else {}
        sections[section] = rec
        payload: dict[str, Any] = {"name": run.name, "sections": sections}
    else:
        payload = rec
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(payload, indent=1, default=_jsonable) + "\n")
    return out


def _jsonable(obj: Any) -> Any:
    """numpy scalars and arrays, paths and tuples as plain JSON values."""
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    return str(obj)


def load(name: str) -> dict[str, Any]:
    """The record in ``benchmarks/results/<name>.json``."""
    return json.loads(result_path(name).read_text())
