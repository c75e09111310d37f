"""A trained policy as a pure-NumPy controller: the ``--format numpy`` runner (no torch, no SB3).

This file imports nothing but NumPy and the standard library; ``frictiongym export --format
numpy`` copies it next to ``policy.npz`` as ``policy_runner.py``, so a rig computer without
frictiongym can run the policy::

    from policy_runner import NumpyPolicy
    pol = NumpyPolicy.load("policy.npz")          # float64; dtype=np.float32 for the float32 variant
    pol.reset()                                   # at the start of each run (frame stack zeroed)
    command, flags = pol.step(readings)           # once per control step (2 kHz)

One step maps the rig's readings (SI units, :attr:`NumpyPolicy.names`) to the actuator command:

1. ``y_i = r_i / scale_i`` (``y_i = ln(r_i / f_ref) / scale_i`` for the frequency entry, ``r_i``
   in Hz); every ``y_i`` must be finite, else the step is a **fault** (below);
2. ``y_i`` clipped to ``[-obs_bound, obs_bound]`` (``FLAG_CLIPPED`` where any was outside), as
   the env clips its observation;
3. the run's VecNormalize statistics: ``z = clip((y - mean) / std, -clip_obs, clip_obs)`` with
   ``std = sqrt(var + epsilon)`` (skipped for a run without observation normalization);
4. the frame stack (``n_stack`` frames of ``z`` side by side, oldest first, zeros before the
   first step after :meth:`reset`), as ``VecFrameStack``;
5. for a recurrent policy (RecurrentPPO), the one-layer LSTM of torch (gates i, f, g, o;
   ``c = f c + i g``, ``h = o tanh(c)``) whose ``(h, c)`` the runner keeps (zeros at reset), its
   ``h`` the input of the MLP;
6. the actor MLP (dense layers with the run's activation; the last layer is SB3's ``action_net``
   without activation for PPO/A2C/RecurrentPPO, ``tanh`` for SAC's ``mu`` and TD3's last
   layer), giving the deterministic action;
7. the action clipped to ``[-1, 1]`` as SB3's ``predict`` does for a Box space
   (``FLAG_SATURATED`` where it was outside);
8. the map of the env, ``u = u_min + (a + 1)/2 (u_max - u_min)`` (volts for the piezo
   preset, newtons for the ideal one), saturated to ``[u_min, u_max]``.

Fault (``FLAG_FAULT``): a reading that is NaN or infinite, a frequency reading <= 0, or a
non-finite action. The command is then ``safe_command`` (stored in the file, by default the
middle of the command range, the env's command at reset), the frame stack and the LSTM state
are left as they were (the bad sample never enters them) and :attr:`NumpyPolicy.action` is the safe command's action.

The flags are a bit set: ``FLAG_FAULT`` 1, ``FLAG_CLIPPED`` 2, ``FLAG_SATURATED`` 4.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

#: A reading was NaN or infinite (or a frequency <= 0): the command is the safe command.
FLAG_FAULT = 1
#: A scaled reading was outside the observation bound and was clipped.
FLAG_CLIPPED = 2
#: The network's action was outside [-1, 1] and was clipped.
FLAG_SATURATED = 4

#: Activations the runner knows (the names of :data:`frictiongym.agents.export.policy.ACTIVATIONS`).
ACTIVATIONS = ("tanh", "relu", "elu", "leaky_relu", "sigmoid", "identity")


def activate(x: np.ndarray, name: str, alpha: float) -> np.ndarray:
    """``x`` through the activation ``name`` (``alpha``: the slope of leaky_relu, the scale of elu)."""
    if name == "tanh":
        return np.tanh(x)
    if name == "relu":
        return np.maximum(x, 0.0)
    if name == "elu":
        return np.where(x > 0.0, x, alpha * np.expm1(np.minimum(x, 0.0)))
    if name == "leaky_relu":
        return np.where(x >= 0.0, x, alpha * x)
    if name == "sigmoid":
        return 1.0 / (1.0 + np.exp(-x))
    if name == "identity":
        return x
    raise ValueError(f"unknown activation {name!r} (known: {', '.join(ACTIVATIONS)})")


class NumpyPolicy:
    """The exported deterministic policy with its state (frame stack, scales, last flags).

    Args:
        arrays: the arrays of ``policy.npz`` (see :meth:`load`).
        meta: the metadata (``meta`` entry of the file: layers, names, provenance).
        dtype: ``np.float64`` (default) or ``np.float32``: the arithmetic of every step.
        batch: number of independent controllers stepped together (each row its own state).
    """

    def __init__(self, arrays: dict[str, np.ndarray], meta: dict[str, Any], dtype: Any = np.float64, batch: int = 1):
        self.dtype = np.dtype(dtype)
        if self.dtype not in (np.dtype(np.float32), np.dtype(np.float64)):
            raise ValueError(f"dtype must be float32 or float64, got {self.dtype}")
        if not isinstance(batch, int) or batch < 1:
            raise ValueError(f"batch must be an integer >= 1, got {batch!r}")
        self.meta = meta
        t = self.dtype.type
        #: the reading of each entry (name, SI unit)
        self.names: tuple[str, ...] = tuple(meta["obs_names"])
        self.units: tuple[str, ...] = tuple(meta["obs_units"])
        self.n_obs = len(self.names)
        self.n_stack = int(meta["frame_stack"])
        #: the divisor of each reading: the run's scales (see :meth:`set_reference`)
        self.default_scale = np.asarray(arrays["scale"], dtype=np.float64)
        self.log_entry = np.asarray(arrays["log_entry"], dtype=bool)
        self.log_ref = t(meta["log_ref"])
        self.obs_bound = t(meta["obs_bound"])
        self.mean = np.asarray(arrays["obs_mean"], dtype=self.dtype)
        self.std = np.asarray(arrays["obs_std"], dtype=self.dtype)
        clip = meta.get("obs_clip")
        self.obs_clip = None if clip is None else t(clip)
        self.layers = [
            (
                np.asarray(arrays[f"w{i}"], dtype=self.dtype),
                np.asarray(arrays[f"b{i}"], dtype=self.dtype),
                str(layer["activation"]),
                t(layer.get("alpha", 0.0)),
            )
            for i, layer in enumerate(meta["layers"])
        ]
        self.hidden = int(meta.get("lstm_hidden") or 0)
        if self.hidden:
            self.lstm = tuple(
                np.asarray(arrays[k], dtype=self.dtype) for k in ("lstm_wih", "lstm_whh", "lstm_bih", "lstm_bhh")
            )
        self.u_min = t(meta["u_min"])
        self.u_max = t(meta["u_max"])
        #: the command of a faulty step (V or N)
        self.safe_command = t(meta["safe_command"])
        self.batch = batch
        self.scale = np.tile(self.default_scale.astype(self.dtype), (batch, 1))
        self.stack = np.zeros((batch, self.n_stack * self.n_obs), dtype=self.dtype)
        #: the LSTM state (h, c) per row (recurrent policies; width 0 otherwise)
        self.h = np.zeros((batch, self.hidden), dtype=self.dtype)
        self.c = np.zeros((batch, self.hidden), dtype=self.dtype)
        #: the last step's normalized action in [-1, 1] per row
        self.action = np.zeros(batch, dtype=self.dtype)
        #: the last step's flags per row (FLAG_* bits)
        self.flags = np.zeros(batch, dtype=np.int32)

    # ------------------------------------------------------------------ files
    @classmethod
    def load(cls, path: str | Path, dtype: Any = np.float64, batch: int = 1) -> NumpyPolicy:
        """The policy in the ``.npz`` file ``path`` (written by ``frictiongym export --format numpy``)."""
        with np.load(Path(path), allow_pickle=False) as data:
            arrays = {k: np.array(data[k]) for k in data.files}
        meta = json.loads(str(arrays.pop("meta")))
        return cls(arrays, meta, dtype=dtype, batch=batch)

    # ------------------------------------------------------------------ state
    def reset(self, rows: Any = None) -> None:
        """Zero the frame stack (all rows, or the boolean mask / indices ``rows``)."""
        sel = slice(None) if rows is None else rows
        self.stack[sel] = 0.0
        self.h[sel] = 0.0
        self.c[sel] = 0.0
        self.action[sel] = 0.0
        self.flags[sel] = 0

    def set_reference(self, x_ref: float, omega: float, rows: Any = None) -> None:
        """The scales of ``obs_range="adaptive"``: x, v and a divided by ``x_ref`` (m),
        ``omega x_ref`` (m/s) and ``omega^2 x_ref`` (m/s^2) for the tone of angular frequency
        ``omega`` (rad/s); ``x_ref`` is the response amplitude with the best constant viscous
        damper (:func:`frictiongym.envs.spaces.reference_displacement`)."""
        if self.meta.get("obs_range") != "adaptive":
            raise ValueError("this policy was trained with obs_range='fixed': its scales are constants")
        sel = slice(None) if rows is None else rows
        self.scale[sel, 0] = x_ref
        self.scale[sel, 1] = omega * x_ref
        self.scale[sel, 2] = omega * omega * x_ref

    # ------------------------------------------------------------------ step
    def _lstm_step(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The LSTM's new ``(h, c)`` for the input ``x`` from the kept state (torch's equations)."""
        w_ih, w_hh, b_ih, b_hh = self.lstm
        gates = x @ w_ih.T + b_ih + self.h @ w_hh.T + b_hh
        i, f, g, o = np.split(gates, 4, axis=1)
        sig = lambda v: 1.0 / (1.0 + np.exp(-v))  # noqa: E731
        c = sig(f) * self.c + sig(i) * np.tanh(g)
        return sig(o) * np.tanh(c), c

    def step(self, readings: Any) -> tuple[Any, Any]:
        """One control step: ``(command, flags)`` for the readings (shape ``(n_obs,)`` for a
        one-row policy, or ``(batch, n_obs)``); scalars for a single reading vector."""
        r = np.asarray(readings, dtype=self.dtype)
        single = r.ndim == 1
        r = r.reshape(-1, self.n_obs)
        if r.shape[0] != self.batch:
            raise ValueError(f"readings must have shape ({self.n_obs},) or ({self.batch}, {self.n_obs}), got {r.shape}")
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            y = np.where(self.log_entry, np.log(r / self.log_ref), r) / self.scale
            fault = ~np.isfinite(y).all(axis=1)
            clipped = (np.abs(y) > self.obs_bound).any(axis=1)
            y = np.minimum(np.maximum(y, -self.obs_bound), self.obs_bound)  # np.clip costs 5x more per call
            z = (y - self.mean) / self.std
            if self.obs_clip is not None:
                z = np.minimum(np.maximum(z, -self.obs_clip), self.obs_clip)
            n = self.n_obs
            stack = np.concatenate([self.stack[:, n:], z], axis=1) if self.n_stack > 1 else z
            h = stack
            if self.hidden:
                h, c = self._lstm_step(stack)
                h_new = h
            for w, b, act, alpha in self.layers:
                h = activate(h @ w.T + b, act, alpha)
            a = h[:, 0]
            fault |= ~np.isfinite(a)
        saturated = (a < -1.0) | (a > 1.0)
        a = np.minimum(np.maximum(a, -1.0), 1.0)
        u = self.u_min + (self.dtype.type(0.5) * (a + 1.0)) * (self.u_max - self.u_min)
        u = np.minimum(np.maximum(u, self.u_min), self.u_max)
        safe_action = 2.0 * (self.safe_command - self.u_min) / (self.u_max - self.u_min) - 1.0
        u = np.where(fault, self.safe_command, u).astype(self.dtype)
        self.action = np.where(fault, safe_action, a).astype(self.dtype)
        self.stack = np.where(fault[:, None], self.stack, stack).astype(self.dtype)
        if self.hidden:
            self.h = np.where(fault[:, None], self.h, h_new).astype(self.dtype)
            self.c = np.where(fault[:, None], self.c, c).astype(self.dtype)
        flags = np.where(fault, FLAG_FAULT, FLAG_CLIPPED * clipped + FLAG_SATURATED * saturated).astype(np.int32)
        self.flags = flags
        if single:
            return u[0], int(flags[0])
        return u, flags


__all__ = ["FLAG_CLIPPED", "FLAG_FAULT", "FLAG_SATURATED", "NumpyPolicy", "activate"]
