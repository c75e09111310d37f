"""The exported C controller compiled with the system C compiler and called through ctypes: for
the closed-loop check and the benchmark (a rig builds the same two files into its firmware).

:func:`compile_shared` builds ``NAME.c`` into a shared library (``cc -std=c99 -O2 -shared
-fPIC ... -lm``, float32 with ``-DNAME_FLOAT32``); :class:`CPolicy` holds ``batch`` state
structs and steps them as :class:`~.runner.NumpyPolicy` does.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np


def c_compiler() -> str | None:
    """The system C compiler (``$CC``, else ``cc``, ``gcc`` or ``clang`` on PATH), None if none."""
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return name
    return None


def compile_shared(source: str | Path, out: str | Path, float32: bool = False, opt: str = "-O2") -> Path:
    """Compile the exported C file ``source`` into the shared library ``out`` (strict C99,
    warnings as errors); RuntimeError with the compiler's output where it fails."""
    cc = c_compiler()
    if cc is None:
        raise RuntimeError("no C compiler found (set CC or install cc)")
    src = Path(source)
    name = src.stem
    cmd = [cc, "-std=c99", opt, "-Wall", "-Wextra", "-Werror", "-pedantic", "-shared", "-fPIC"]
    if float32:
        cmd.append(f"-D{name.upper()}_FLOAT32")
    cmd += ["-o", str(out), str(src), "-lm"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{done.stdout}{done.stderr}")
    return Path(out)


class CPolicy:
    """``batch`` controllers of a compiled exported C file (one state struct each).

    Args:
        library: the shared library of :func:`compile_shared`.
        name: the C name of the export (``fg_policy``).
        n_obs: readings per step.
        float32: whether the library was built with ``NAME_FLOAT32``.
        batch: number of state structs.
    """

    def __init__(self, library: str | Path, name: str, n_obs: int, float32: bool = False, batch: int = 1) -> None:
        self.lib = ctypes.CDLL(str(library))
        self.real = ctypes.c_float if float32 else ctypes.c_double
        self.dtype = np.dtype(np.float32 if float32 else np.float64)
        self.n_obs = n_obs
        self.batch = batch
        size = int(self._fn(name, "state_size", ctypes.c_ulong, [])())
        self.states = [ctypes.create_string_buffer(size) for _ in range(batch)]
        ptr = ctypes.c_void_p
        self._init = self._fn(name, "init", None, [ptr])
        self._reset = self._fn(name, "reset", None, [ptr])
        self._step = self._fn(name, "step", ctypes.c_int, [ptr, ctypes.POINTER(self.real), ctypes.POINTER(self.real)])
        self._action = self._fn(name, "last_action", self.real, [ptr])
        self._reference = self._fn(name, "set_reference", ctypes.c_int, [ptr, self.real, self.real])
        self._safe = self._fn(name, "set_safe_command", ctypes.c_int, [ptr, self.real])
        for s in self.states:
            self._init(s)
        self._command = self.real()
        self.action = np.zeros(batch, self.dtype)
        self.flags = np.zeros(batch, np.int32)

    def _fn(self, name: str, what: str, restype: Any, argtypes: list[Any]) -> Any:
        f = getattr(self.lib, f"{name}_{what}")
        f.restype = restype
        f.argtypes = argtypes
        return f

    def reset(self, rows: Any = None) -> None:
        for i in range(self.batch) if rows is None else np.flatnonzero(np.asarray(rows)):
            self._reset(self.states[int(i)])

    def set_reference(self, x_ref: float, omega: float) -> int:
        """``NAME_set_reference`` on every state; returns the first non-zero answer (or 0)."""
        codes = [self._reference(s, x_ref, omega) for s in self.states]
        return next((c for c in codes if c), 0)

    def set_safe_command(self, command: float) -> int:
        codes = [self._safe(s, command) for s in self.states]
        return next((c for c in codes if c), 0)

    def step(self, readings: Any) -> tuple[Any, Any]:
        r = np.ascontiguousarray(np.asarray(readings, dtype=self.dtype).reshape(self.batch, self.n_obs))
        single = np.ndim(readings) == 1
        commands = np.zeros(self.batch, self.dtype)
        for i, s in enumerate(self.states):
            row = r[i].ctypes.data_as(ctypes.POINTER(self.real))
            self.flags[i] = self._step(s, row, ctypes.byref(self._command))
            commands[i] = self._command.value
            self.action[i] = self._action(s)
        return (commands[0], int(self.flags[0])) if single else (commands, self.flags.copy())


__all__ = ["CPolicy", "c_compiler", "compile_shared"]
