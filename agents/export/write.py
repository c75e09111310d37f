"""Writing the artefacts of one format into a folder: the back end of ``frictiongym export``.

========= ====================================================================================
format    files
========= ====================================================================================
numpy     ``policy.npz`` (arrays and JSON metadata) and ``policy_runner.py`` (the NumPy runner,
          :mod:`.runner`, loads without torch)
c         ``NAME.h`` and ``NAME.c`` (C99, no allocation, libm only; float64, or float32 with
          ``-DNAME_FLOAT32``)
onnx      ``policy.onnx`` (float32) and ``policy_float64.onnx`` (opset 17); where onnxruntime is
          installed both are run once against the NumPy runner before they are kept
========= ====================================================================================

Every format carries the provenance (run, model checksum, scenario, training hyperparameters,
frictiongym version and commit) in its header comments or metadata.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from .policy import PolicySpec
from .runner import NumpyPolicy

FORMATS = ("numpy", "c", "onnx")
NPZ_FILE = "policy.npz"
RUNNER_FILE = "policy_runner.py"
ONNX_FILES = {"float32": "policy.onnx", "float64": "policy_float64.onnx"}


def write_numpy(spec: PolicySpec, out: Path) -> list[Path]:
    npz = out / NPZ_FILE
    arrays: dict[str, Any] = {"meta": np.array(json.dumps(spec.meta(), default=str)), **spec.arrays()}
    np.savez(npz, **arrays)
    runner = out / RUNNER_FILE
    runner.write_text(Path(__file__).with_name("runner.py").read_text())
    return [npz, runner]


def write_c(spec: PolicySpec, out: Path, name: str = "fg_policy") -> list[Path]:
    from .c_source import c_sources

    paths = []
    for file, text in c_sources(spec, name).items():
        path = out / file
        path.write_text(text)
        paths.append(path)
    return paths


def probe_readings(spec: PolicySpec, n: int = 64, seed: int = 0) -> np.ndarray:
    """``n`` reading vectors spread over (and a little beyond) the observation range, for the
    self-checks: scaled values uniform in [-12, 12] times the run's scales, frequencies
    log-uniform over 10-320 Hz."""
    rng = np.random.default_rng(seed)
    y = rng.uniform(-12.0, 12.0, (n, spec.n_obs))
    r = y * spec.scale
    log = spec.log_entry
    r[:, log] = 80.0 * np.exp(rng.uniform(np.log(10 / 80), np.log(320 / 80), (n, int(log.sum()))))
    return r


def write_onnx(spec: PolicySpec, out: Path) -> list[Path]:
    from .onnx_graph import onnx_model

    paths = []
    for dtype, file in ONNX_FILES.items():
        path = out / file
        path.write_bytes(onnx_model(spec, np.dtype(dtype)).SerializeToString())
        paths.append(path)
    try:
        import onnxruntime  # noqa: F401
    except ImportError:
        return paths
    from .onnx_graph import OnnxPolicy

    readings = probe_readings(spec)
    for dtype, path in zip(ONNX_FILES, paths, strict=True):
        ref = NumpyPolicy(spec.arrays(), spec.meta(), dtype=np.float64, batch=len(readings))
        got = OnnxPolicy(path, batch=len(readings))
        u_ref, _ = ref.step(readings)
        u, _ = got.step(readings)
        tol = (1e-4 if dtype == "float32" else 1e-9) * (spec.u_max - spec.u_min)
        err = float(np.max(np.abs(np.asarray(u, np.float64) - u_ref)))
        if not err <= tol:
            raise RuntimeError(f"the exported {path.name} differs from the NumPy runner by {err:g} (> {tol:g})")
    return paths


def write_format(spec: PolicySpec, fmt: str, out: str | Path, name: str = "fg_policy") -> list[Path]:
    """Write ``spec`` in format ``fmt`` (one of :data:`FORMATS`) into the folder ``out``
    (created); returns the files written."""
    if fmt not in FORMATS:
        raise ValueError(f"--format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    if fmt == "numpy":
        return write_numpy(spec, folder)
    if fmt == "c":
        return write_c(spec, folder, name)
    return write_onnx(spec, folder)


def export_run(
    run: str | Path,
    fmt: str,
    out: str | Path,
    name: str = "fg_policy",
    safe_command: float | None = None,
    vecnormalize: str | Path | None = None,
) -> list[Path]:
    """Load the run ``run`` (:func:`.source.load_run`) and write its policy in format ``fmt``
    into ``out``; returns the files written."""
    from .source import load_run, spec_of_run

    if fmt not in FORMATS:
        raise ValueError(f"--format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    spec = spec_of_run(load_run(run, vecnormalize), safe_command=safe_command)
    return write_format(spec, fmt, out, name)


__all__ = ["FORMATS", "export_run", "NPZ_FILE", "ONNX_FILES", "RUNNER_FILE", "probe_readings", "write_format"]
