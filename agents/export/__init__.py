"""Exporting a trained policy for a real-time target: NumPy, C99 and ONNX.

The layers of the package, one concept each:

* :mod:`.policy`: :class:`PolicySpec`, every number between the rig's readings and the command,
  extracted from an SB3 model and its VecNormalize statistics (:func:`spec_from_sb3`);
* :mod:`.runner`: the NumPy runner, the reference semantics of one step (no torch);
* :mod:`.c_source`, :mod:`.onnx_graph`: the C99 source and the ONNX graph of a spec;
* :mod:`.source`: a run folder to a spec, with its provenance; :mod:`.write`: the files;
* :mod:`.c_runtime`, :mod:`.check`: the C file compiled and called through ctypes, and the
  checks against the SB3 policy (recorded observations, closed loop).

``frictiongym export RUN --format numpy|c|onnx --out DIR`` is the command line; the docs page
"Deploying a policy" (``docs/deploying.md``) describes the C API and the checks.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "PolicySpec": "policy",
    "spec_from_sb3": "policy",
    "sb3_reference_actions": "policy",
    "NumpyPolicy": "runner",
    "c_sources": "c_source",
    "onnx_model": "onnx_graph",
    "OnnxPolicy": "onnx_graph",
    "load_run": "source",
    "spec_of_run": "source",
    "FORMATS": "write",
    "export_run": "write",
    "write_format": "write",
    "CPolicy": "c_runtime",
    "compile_shared": "c_runtime",
    "ExportedAgent": "check",
    "closed_loop": "check",
    "readings_from_obs": "check",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
