"""Identification of the damper model from measured time series, with intervals.

Method
------
Output error (simulation error), not equation error: the model is *simulated* from the
recorded inputs (the sampled excitation force ``F_exc``, the measured normal force ``F_N``
or, without it, the commanded voltage ``U_N`` through the scenario's actuator map) on the
batched kernel (:func:`~frictiongym.envs.core.record.record_batch`), and the sampled
displacement ``x`` (and/or acceleration ``a``) is compared with the recorded one, each channel
weighted by its noise std. Noisy derivatives therefore enter nowhere but the starting values.
``scipy.optimize.least_squares`` (trust-region reflective) minimizes the weighted sum of
squares; its Jacobian is a central finite difference whose 2P + 1 parameter rows run in one
kernel call per recording.

Stages:

1. *Actuator map* (recordings with both ``U_N`` and ``F_N``): ``F_N = F0 + G U_N`` (Eq. 24) by
   linear least squares, with intervals; ``G`` gives ``k_e`` (Eq. 23) at the scenario's stack
   constants. The amplifier's lag and slew rate are kept from the base scenario unless freed
   (:data:`AMPLIFIER`, from finite starts; the load cells' response to the command fits them).
2. *Starting values*: equation error ``F_exc = m a + c v + k x + mu_c F_pad sgn(v)`` on
   Savitzky-Golay derivatives of ``x`` (a linear regression), kept only where positive.
3. *Linear structure with friction modelled*: output error over ``m, k, c, mu_c`` (and the
   initial state of each recording), the other friction parameters at their base values.
4. *All free parameters* (default: ``m, k, c, mu_c, mu_s, v_s, sigma0, sigma2`` and the
   pad-force loss where ``F_N`` is measured), several recordings jointly (shared physics,
   the excitation of each recording its own measured input). Where the residual variance still
   ends above :data:`S2_RETRY` times the stated noise, stages 3 and 4 rerun from the other
   start of stage 2 (:func:`_multistart`), the lower cost kept.

Uncertainty: the covariance ``s^2 (J^T J)^-1`` at the optimum, ``J`` the Jacobian of the
weighted residuals in the fit coordinates (logarithms of the positive parameters), ``s^2`` the
residual variance per degree of freedom (1 when the stated noise levels are right); 95 %
intervals with Student's t, mapped back to SI (asymmetric for the logarithmic coordinates).
A parameter whose interval spans more than a factor 2 (relative half-width above 50 %), or that
dominates a near-singular direction of ``J`` (singular value below 1e-6 of the largest), is
reported as not determined by the data. A fit that stops on its evaluation budget, or whose
Newton iterations failed, says so.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..envs.core.kernel import new_state
from ..envs.core.layout import (
    P_AMP_BANDWIDTH,
    P_AMP_SLEW,
    P_AMPLITUDE,
    P_DAMPING,
    P_DT,
    P_FN_GAIN,
    P_FN_OFFSET,
    P_MASS,
    P_MU_C,
    P_MU_S,
    P_SIGMA0,
    P_SIGMA1,
    P_SIGMA2,
    P_STIFFNESS,
    P_U_MAX,
    P_U_MIN,
    P_V_D,
    P_V_S,
)
from ..envs.core.params import DamperParams
from ..envs.core.record import N_REC, R_ACC, R_D_FRIC, R_FF, R_FN, R_X, record_batch
from .recording import Recording

#: Parameters the fit can free, their coordinate (``log``: log of the value; ``excess``: log of
#: mu_s - mu_c; ``lin``: value / scale) and the scale of ``lin`` coordinates (SI).
FITTABLE: dict[str, tuple[str, float]] = {
    "mass": ("log", 1.0),
    "stiffness": ("log", 1.0),
    "damping": ("log", 1.0),
    "mu_c": ("log", 1.0),
    "mu_s": ("excess", 1.0),
    "v_s": ("log", 1.0),
    "sigma0": ("log", 1.0),
    "sigma1": ("log", 1.0),
    "sigma2": ("log", 1.0),
    "pad_force_loss": ("lin", 10.0),
    "preload": ("lin", 10.0),
    "actuator_gain": ("log", 1.0),
    "amp_bandwidth": ("log", 1.0),
    "amp_slew_rate": ("log", 1.0),
}
UNITS = {
    "mass": "kg",
    "stiffness": "N/m",
    "damping": "N s/m",
    "mu_c": "-",
    "mu_s": "-",
    "v_s": "m/s",
    "sigma0": "1/m",
    "sigma1": "s/m",
    "sigma2": "s/m",
    "pad_force_loss": "N",
    "preload": "N",
    "actuator_gain": "N/V",
    "amp_bandwidth": "Hz",
    "amp_slew_rate": "V/s",
}
#: The amplifier's parameters (kernel: a first-order lag, then a rate limit): fitted only from
#: recordings with both U_N and F_N, from a finite start (the presets' amplifier is ideal, inf).
AMPLIFIER = ("amp_bandwidth", "amp_slew_rate")
LINEAR = ("mass", "stiffness", "damping", "mu_c")
DEFAULT_FREE = ("mass", "stiffness", "damping", "mu_c", "mu_s", "v_s", "sigma0", "sigma2")
#: Scales of the per-recording initial state (fit coordinates x0 / 1e-4 m, v0 / 1e-2 m/s).
X0_SCALE = 1e-4
V0_SCALE = 1e-2
#: Relative half-width of the 95 % interval above which a parameter is "not determined".
UNDETERMINED_HALF_WIDTH = 0.5
#: Singular values below this share of the largest mark a near-singular direction.
SINGULAR_SHARE = 1e-6
#: Samples of the running median that smooths a measured normal force driving the model.
MEDIAN_WINDOW = 21
#: Bound of the logarithmic fit coordinates (a value within e^+-40 of 1 in SI: a parameter that
#: runs there is not determined by the data).
LOG_BOUND = 40.0
#: Factors of the coarse grid of starting values over sigma0, v_s and the stiction excess.
GRID_FACTORS = (0.5, 1.0, 2.0)
#: Residual variance (per dof, stated noise) above which the last stage is restarted.
S2_RETRY = 1.5
#: Restarts of least squares from its own result while they lower the cost.
RESTARTS = 3
#: Monte Carlo draws of the recorded inputs' noise for its share of the covariance.
INPUT_NOISE_DRAWS = 64
#: Central-difference step in the fit coordinates.
FD_STEP = 1e-5


@dataclass
class _RecordingModel:
    """One recording's inputs and targets, ready for the kernel."""

    rec: Recording
    n_sub: int
    p0: np.ndarray  # base parameter row with this recording's dt and input mode
    f_ext: np.ndarray  # (1, K + 1)
    u: np.ndarray  # (1, K)
    force_input: bool
    targets: list[tuple[int, np.ndarray, float, str]]  # (channel, measured[1:], std, column)


@dataclass(frozen=True)
class ParameterEstimate:
    """One fitted parameter: estimate and 95 % interval (SI), with its standard error in the fit
    coordinate and whether the data determine it."""

    name: str
    value: float
    low: float
    high: float
    unit: str
    determined: bool
    free: bool = True

    @property
    def relative_half_width(self) -> float:
        return (self.high - self.low) / (2.0 * abs(self.value)) if self.value != 0 else math.inf

    def covers(self, truth: float) -> bool:
        return self.low <= truth <= self.high


@dataclass
class IdentificationResult:
    """The outcome of :func:`identify` (SI units throughout).

    Attributes:
        params: the identified :class:`DamperParams` (fixed fields from the base).
        estimates: the free parameters with their intervals, then the actuator map's.
        correlation: correlation matrix of the free physical parameters (order of ``free``).
        free: names of the free physical parameters.
        converged: whether least squares met a tolerance (not its evaluation budget).
        message: the optimizer's message and any warning (one line each).
        undetermined: a plain statement per parameter the data do not determine.
        residual_variance: s^2, weighted residual sum of squares per degree of freedom.
        noise_std: the std used per (recording, column) (stated, else estimated), SI.
        n_obs: residuals fitted; n_eval: kernel calls; wall_s: wall time of the fit (s).
        initial_states: (x0, v0) per recording.
        stages: cost after each stage.
    """

    params: DamperParams
    estimates: list[ParameterEstimate]
    correlation: np.ndarray
    free: tuple[str, ...]
    converged: bool
    message: list[str]
    undetermined: list[str]
    residual_variance: float
    noise_std: dict[str, float]
    n_obs: int
    n_eval: int
    wall_s: float
    initial_states: list[tuple[float, float]]
    stages: list[tuple[str, float]] = field(default_factory=list)

    def estimate(self, name: str) -> ParameterEstimate:
        for e in self.estimates:
            if e.name == name:
                return e
        raise KeyError(name)


# ---------------------------------------------------------------------------- helpers
def param_value(params: DamperParams, name: str) -> float:
    return float(getattr(params, name))


def _to_coord(name: str, value: float, mu_c: float) -> float:
    kind, scale = FITTABLE[name]
    if kind == "log":
        return math.log(value)
    if kind == "excess":
        return math.log(max(value - mu_c, 1e-9 * mu_c))
    return value / scale


def _from_coord(name: str, q: float, mu_c: float) -> float:
    kind, scale = FITTABLE[name]
    if kind == "log":
        return math.exp(min(max(q, -700.0), 700.0))
    if kind == "excess":
        return mu_c + math.exp(min(max(q, -700.0), 700.0))
    return q * scale


def _smooth_derivatives(x: np.ndarray, ts: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x, v, a smoothed by a cubic Savitzky-Golay filter over about 1.5 ms (odd, >= 7 samples)."""
    from scipy.signal import savgol_filter

    win = max(7, int(round(1.5e-3 / ts)) | 1)
    win = min(win, (x.size - 1) | 1 if x.size % 2 == 0 else x.size)
    xs = savgol_filter(x, win, 3)
    v = savgol_filter(x, win, 3, deriv=1, delta=ts)
    a = savgol_filter(x, win, 3, deriv=2, delta=ts)
    return xs, v, a


def fit_actuator_map(recs: Sequence[Recording]) -> tuple[float, float, np.ndarray, float] | None:
    """``F_N = F0 + G U_N`` by least squares over the recordings with both columns: (F0 N, G N/V,
    covariance 2x2, residual std N), or None if none has both or U_N does not vary."""
    us, fs = [], []
    for r in recs:
        if r.u_n is not None and r.f_n is not None:
            us.append(r.u_n[:-1])  # the command held over interval k ...
            fs.append(r.f_n[1:])  # ... is seen by the load cells at its end
    if not us:
        return None
    u = np.concatenate(us)
    f = np.concatenate(fs)
    if np.ptp(u) <= 1e-9 * max(1.0, float(np.abs(u).max())):
        return None
    a = np.column_stack([np.ones_like(u), u])
    coef, *_ = np.linalg.lstsq(a, f, rcond=None)
    res = f - a @ coef
    dof = max(1, u.size - 2)
    s2 = float(res @ res) / dof
    cov = s2 * np.linalg.inv(a.T @ a)
    return float(coef[0]), float(coef[1]), cov, math.sqrt(s2)


def contact_stiffness_for_gain(gain: float, g_pzt: float, k_pzt: float) -> float:
    """k_e (N/m) for which Eq. 23 gives ``gain`` = k_e/(k_e + k_pzt) G_pzt (N/V)."""
    ratio = gain / g_pzt
    if not 0.0 < ratio < 1.0:
        raise ValueError(
            f"the fitted actuator gain {gain:g} N/V must lie in (0, {g_pzt:g}) N/V (below the stack's G_pzt, Eq. 23)"
        )
    return ratio / (1.0 - ratio) * k_pzt


# ---------------------------------------------------------------------------- the problem
class _Problem:
    """Recordings, base physics and free parameters: residuals and Jacobian in fit coordinates."""

    def __init__(
        self,
        recs: Sequence[Recording],
        base: DamperParams,
        free: Sequence[str],
        fit_x0: bool = True,
        fixed_states: Sequence[tuple[float, float]] | None = None,
    ):
        self.base = base
        self.fixed_states = list(fixed_states) if fixed_states is not None else [(0.0, 0.0)] * len(recs)
        self.free = tuple(free)
        self.fit_x0 = fit_x0
        self.tie_vd = base.v_d == base.v_s
        self.models = [self._prepare(r) for r in recs]
        self.n_eval = 0
        self.newton_fails = 0.0
        self.fixed = {n: param_value(base, n) for n in FITTABLE}
        self.command_models = [m for m in self.models if not m.force_input and base.actuator == "piezo"]

    def _prepare(self, rec: Recording) -> _RecordingModel:
        from scipy.signal import medfilt

        ts = rec.sample_period
        n_sub = max(1, int(math.ceil(ts / self.base.dt - 1e-9)))
        p0 = self.base.to_array()
        p0[P_DT] = ts / n_sub
        p0[P_AMPLITUDE] = 0.0
        # the command drives the model where it is recorded (noise-free, through Eq. 24); the
        # measured normal force only where it is not (ideal actuator or no voltage column)
        force_input = rec.f_n is not None and (rec.u_n is None or self.base.actuator != "piezo")
        if force_input:
            assert rec.f_n is not None
            # a running median: less noise, steps kept (a polynomial smoother would ring at them)
            fn = medfilt(rec.f_n, MEDIAN_WINDOW) if rec.f_n.size > MEDIAN_WINDOW else rec.f_n
            u = fn[1:].copy()  # held over interval k: the force sampled at its end
            p0[P_FN_GAIN] = 1.0
            p0[P_U_MIN] = -1e12
            p0[P_U_MAX] = 1e12
            p0[P_AMP_BANDWIDTH] = math.inf
            p0[P_AMP_SLEW] = math.inf
        else:
            assert rec.u_n is not None
            u = rec.u_n[:-1].copy()
        targets = []
        cols: tuple[tuple[str, int], ...] = (("x", R_X), ("a", R_ACC))
        if not force_input and self.base.actuator == "piezo":
            cols += (("F_N", R_FN),)  # the load cells: Eq. 24's preload and gain are fitted with the rest
        for col, ch in cols:
            meas = rec.column(col)
            if meas is None:
                continue
            std = rec.stated_std(col)
            if std is None or std <= 0:
                std = {"x": 1e-6, "a": 0.5, "F_N": 0.1}[col]
            targets.append((ch, meas[1:].copy(), float(std), col))
        return _RecordingModel(rec, n_sub, p0, rec.f_exc[None, :].copy(), u[None, :], force_input, targets)

    # ---- coordinates
    @property
    def n_global(self) -> int:
        return len(self.free)

    @property
    def n_coords(self) -> int:
        return self.n_global + (2 * len(self.models) if self.fit_x0 else 0)

    def values_of(self, q: np.ndarray) -> dict[str, float]:
        vals = dict(self.fixed)
        for i, name in enumerate(self.free):
            if name != "mu_s":
                vals[name] = _from_coord(name, float(q[i]), 0.0)
        if "mu_s" in self.free:
            vals["mu_s"] = _from_coord("mu_s", float(q[self.free.index("mu_s")]), vals["mu_c"])
        elif vals["mu_s"] < vals["mu_c"]:
            vals["mu_s"] = vals["mu_c"]
        return vals

    def coords_of(self, vals: Mapping[str, float], states: Sequence[tuple[float, float]] | None = None) -> np.ndarray:
        q = [_to_coord(n, float(vals[n]), float(vals["mu_c"])) for n in self.free]
        if self.fit_x0:
            for i in range(len(self.models)):
                x0, v0 = states[i] if states else (0.0, 0.0)
                q += [x0 / X0_SCALE, v0 / V0_SCALE]
        return np.asarray(q, dtype=np.float64)

    def initial_state(self, q: np.ndarray, i: int) -> tuple[float, float]:
        if not self.fit_x0:
            return self.fixed_states[i]
        j = self.n_global + 2 * i
        return float(q[j]) * X0_SCALE, float(q[j + 1]) * V0_SCALE

    def lower_bounds(self) -> np.ndarray:
        lo = np.full(self.n_coords, -np.inf)
        for i, name in enumerate(self.free):
            lo[i] = 0.0 if FITTABLE[name][0] == "lin" else -LOG_BOUND
        return lo

    def upper_bounds(self) -> np.ndarray:
        hi = np.full(self.n_coords, np.inf)
        for i, name in enumerate(self.free):
            if name == "pad_force_loss":
                hi[i] = self.base.preload / FITTABLE[name][1]
            elif FITTABLE[name][0] != "lin":
                hi[i] = LOG_BOUND
        return hi

    def row(self, m: _RecordingModel, vals: Mapping[str, float]) -> np.ndarray:
        """The kernel's parameter row of ``vals`` for recording ``m`` (its dt and input mode)."""
        a = m.p0.copy()
        a[P_MASS] = vals["mass"]
        a[P_STIFFNESS] = vals["stiffness"]
        a[P_DAMPING] = vals["damping"]
        a[P_MU_C] = vals["mu_c"]
        a[P_MU_S] = max(vals["mu_s"], vals["mu_c"])
        a[P_V_S] = vals["v_s"]
        a[P_V_D] = vals["v_s"] if self.tie_vd else self.base.v_d
        a[P_SIGMA0] = vals["sigma0"]
        a[P_SIGMA1] = vals["sigma1"]
        a[P_SIGMA2] = vals["sigma2"]
        if m.force_input:
            a[P_FN_OFFSET] = -vals["pad_force_loss"]
        elif self.base.actuator == "piezo":
            a[P_FN_OFFSET] = vals["preload"] - vals["pad_force_loss"]
            a[P_FN_GAIN] = vals["actuator_gain"]
            a[P_AMP_BANDWIDTH] = vals["amp_bandwidth"]
            a[P_AMP_SLEW] = vals["amp_slew_rate"]
        return a

    # ---- simulation
    def simulate_rows(self, m: _RecordingModel, rows: np.ndarray, states: Sequence[tuple[float, float]]) -> np.ndarray:
        """Trajectories (L, K, N_REC) of the parameter rows ``rows`` from the initial states."""
        n = rows.shape[0]
        s = np.stack([new_state(rows[i], x0=x0, v0=v0, u0=float(m.u[0, 0])) for i, (x0, v0) in enumerate(states)])
        traj = np.empty((n, m.u.shape[1], N_REC))
        fails = np.zeros(n)
        record_batch(np.ascontiguousarray(rows), s, m.u, m.f_ext, m.n_sub, traj, fails)
        self.n_eval += 1
        self.newton_fails = max(self.newton_fails, float(fails[0]))
        return traj

    def simulate(self, q: np.ndarray) -> list[np.ndarray]:
        vals = self.values_of(q)
        return [
            self.simulate_rows(m, self.row(m, vals)[None, :], [self.initial_state(q, i)])[0]
            for i, m in enumerate(self.models)
        ]

    def _weighted(self, m: _RecordingModel, traj: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Weighted residuals of trajectories (L, K, N_REC): (L, n_obs of this recording); the
        load cells read the pad force plus the pad-force loss (preload - offset of the row)."""
        parts = []
        for ch, meas, std, col in m.targets:
            sim = traj[:, :, ch]
            if col == "F_N":
                sim = sim + (self._preloads(rows) - rows[:, P_FN_OFFSET])[:, None]
            parts.append((sim - meas[None, :]) / std)
        return np.concatenate(parts, axis=1)

    def _preloads(self, rows: np.ndarray) -> np.ndarray:
        return self._row_preload[: rows.shape[0]]

    def residuals(self, q: np.ndarray) -> np.ndarray:
        vals = self.values_of(q)
        out = []
        for i, m in enumerate(self.models):
            self._row_preload = np.array([vals["preload"]])
            row = self.row(m, vals)[None, :]
            traj = self.simulate_rows(m, row, [self.initial_state(q, i)])
            out.append(self._weighted(m, traj, row)[0])
        return np.concatenate(out)

    def jacobian(self, q: np.ndarray, step: float = FD_STEP) -> np.ndarray:
        """Central differences; per recording one kernel call of 2 (P + 2) rows."""
        blocks = []
        for i, m in enumerate(self.models):
            cols = list(range(self.n_global))
            if self.fit_x0:
                cols += [self.n_global + 2 * i, self.n_global + 2 * i + 1]
            rows, states, preloads = [], [], []
            for c in cols:
                for sgn in (1.0, -1.0):
                    qq = q.copy()
                    qq[c] += sgn * step
                    vv = self.values_of(qq)
                    rows.append(self.row(m, vv))
                    preloads.append(vv["preload"])
                    states.append(self.initial_state(qq, i))
            self._row_preload = np.asarray(preloads)
            arr = np.stack(rows)
            traj = self.simulate_rows(m, arr, states)
            w = self._weighted(m, traj, arr)
            jac = np.zeros((w.shape[1], self.n_coords))
            for k, c in enumerate(cols):
                jac[:, c] = (w[2 * k] - w[2 * k + 1]) / (2.0 * step)
            blocks.append(jac)
        return np.concatenate(blocks, axis=0)

    def input_noise_effect(self, q: np.ndarray, n_draws: int = INPUT_NOISE_DRAWS, seed: int = 0) -> np.ndarray | None:
        """Residual perturbations (n_draws, n_obs) caused by the stated noise of the recorded
        inputs (``F_exc``, and ``F_N`` where it drives the model): the model runs on the
        measured inputs, so their noise acts as (colored) process noise that the residual
        variance alone does not describe. None where no input noise is stated."""
        rng = np.random.default_rng(seed)
        vals = self.values_of(q)
        blocks = []
        any_noise = False
        for i, m in enumerate(self.models):
            sf = m.rec.stated_std("F_exc") or 0.0
            sn = (m.rec.stated_std("F_N") or 0.0) if m.force_input else 0.0
            if m.force_input and m.rec.time.size > MEDIAN_WINDOW:
                sn *= math.sqrt(math.pi / (2.0 * MEDIAN_WINDOW))  # the running median's noise (large-n)
            row = self.row(m, vals)
            state = self.initial_state(q, i)
            self._row_preload = np.full(n_draws + 1, vals["preload"])
            rows = np.repeat(row[None, :], n_draws + 1, axis=0)
            f_ext = np.repeat(m.f_ext, n_draws + 1, axis=0)
            f_ext[1:] += rng.normal(0.0, sf, size=f_ext[1:].shape) if sf > 0 else 0.0
            u = np.repeat(m.u, n_draws + 1, axis=0)
            if sn > 0:
                u[1:] += rng.normal(0.0, sn, size=u[1:].shape)
            any_noise = any_noise or sf > 0 or sn > 0
            s0 = np.stack([new_state(rows[j], x0=state[0], v0=state[1], u0=float(u[j, 0])) for j in range(n_draws + 1)])
            traj = np.empty((n_draws + 1, m.u.shape[1], N_REC))
            fails = np.zeros(n_draws + 1)
            record_batch(rows, s0, u, f_ext, m.n_sub, traj, fails)
            self.n_eval += 1
            w = self._weighted(m, traj, rows)
            blocks.append(w[1:] - w[:1])
        return np.concatenate(blocks, axis=1) if any_noise else None

    def n_obs(self) -> int:
        return sum(len(m.targets) * m.u.shape[1] for m in self.models)


# ---------------------------------------------------------------------------- starting values
def equation_error_start(recs: Sequence[Recording], base: DamperParams) -> dict[str, float]:
    """m, c, k, mu_c from ``F_exc = m a + c v + k x + mu_c F_pad sgn(v)`` on smoothed derivatives
    (the linear regression that gives the output-error fit its start), with ``F_pad = F_N - loss``
    and the pad-force loss as one more unknown where every recording measures ``F_N``; the base
    value wherever the regression gives an inadmissible one."""
    rows, rhs = [], []
    with_loss = base.actuator == "piezo" and all(r.f_n is not None for r in recs if r.x is not None)
    for r in recs:
        if r.x is None:
            continue
        ts = r.sample_period
        x, v, a = _smooth_derivatives(r.x, ts)
        if r.a is not None:
            a = r.a
        if with_loss:
            assert r.f_n is not None
            fpad = r.f_n  # the loss is one more regressor: mu_c (F_N - loss) sgn(v)
        elif r.f_n is not None:
            fpad = r.f_n - base.pad_force_loss
        else:
            assert r.u_n is not None
            fpad = np.asarray(base.normal_force(r.u_n))
        vscale = max(1e-6, 0.05 * float(np.std(v)))
        sl = slice(20, -20)
        sgn = np.tanh(v / vscale)
        cols = [a, v, x, fpad * sgn] + ([-sgn] if with_loss else [])
        rows.append(np.column_stack(cols)[sl])
        rhs.append(r.f_exc[sl])
    start = {n: param_value(base, n) for n in LINEAR}
    if not rows:
        return start
    coef, *_ = np.linalg.lstsq(np.concatenate(rows), np.concatenate(rhs), rcond=None)
    for name, c in zip(("mass", "damping", "stiffness", "mu_c"), coef[:4], strict=True):
        if c > 0 and math.isfinite(c):
            start[name] = float(c)
    if with_loss and coef[3] > 0:
        loss = float(coef[4] / coef[3])
        if 0.0 <= loss < base.preload:
            start["pad_force_loss"] = loss
    return start


# ---------------------------------------------------------------------------- the fit
def _least_squares(prob: _Problem, q0: np.ndarray, max_nfev: int) -> Any:
    from scipy.optimize import least_squares

    lo, hi = prob.lower_bounds(), prob.upper_bounds()
    q0 = np.clip(q0, lo + 1e-12, hi - 1e-12)
    # restarted while a restart still lowers the cost: trust-region reflective can stop on ftol
    # in a narrow curved valley (LuGre's sigma0-v_s-mu_s coupling) well above the noise level
    res = None
    nfev = 0
    for _ in range(RESTARTS + 1):
        new = least_squares(
            prob.residuals,
            q0,
            jac=lambda q: prob.jacobian(q),
            bounds=(lo, hi),
            method="trf",
            x_scale="jac",
            ftol=1e-10,
            xtol=1e-10,
            max_nfev=max(1, max_nfev - nfev),
        )
        nfev += new.nfev
        improved = res is None or new.cost < res.cost * (1.0 - 1e-6)
        if res is None or new.cost < res.cost:
            res = new
        if not improved or nfev >= max_nfev or res.status == 0:
            break
        q0 = np.clip(res.x, lo + 1e-12, hi - 1e-12)
    assert res is not None
    res.nfev = nfev
    return res


def data_states(recs: Sequence[Recording]) -> list[tuple[float, float]]:
    """Initial displacement and velocity of each recording from its smoothed first samples."""
    out = []
    for r in recs:
        if r.x is None:
            out.append((0.0, 0.0))
            continue
        xs, v, _ = _smooth_derivatives(r.x, r.sample_period)
        out.append((float(xs[0]), float(v[0])))
    return out


def _costs(
    recs: Sequence[Recording],
    base: DamperParams,
    points: Sequence[Mapping[str, float]],
    states: Sequence[tuple[float, float]],
) -> np.ndarray:
    """Weighted sums of squares of ``points`` (value mappings), every point one kernel row."""
    prob = _Problem(recs, _params_with(base, points[0], check=False), (), fit_x0=False, fixed_states=states)
    costs = np.zeros(len(points))
    for i, m in enumerate(prob.models):
        rows = np.stack([prob.row(m, v) for v in points])
        prob._row_preload = np.array([v["preload"] for v in points])
        traj = prob.simulate_rows(m, rows, [states[i]] * len(points))
        w = prob._weighted(m, traj, rows)
        costs += np.sum(w * w, axis=1)
    return np.where(np.isfinite(costs), costs, np.inf)


def _grid_start(
    recs: Sequence[Recording],
    base: DamperParams,
    vals: Mapping[str, float],
    states: Sequence[tuple[float, float]],
    names: Sequence[str],
) -> tuple[dict[str, float], float, float]:
    """The best of the grid ``vals[n] * GRID_FACTORS`` over ``names`` (for mu_s: its excess over
    mu_c), every point one kernel row: (values, cost at ``vals``, best cost)."""
    import itertools

    points = []
    for combo in itertools.product(GRID_FACTORS, repeat=len(names)):
        v = dict(vals)
        for n, f in zip(names, combo, strict=True):
            if n == "mu_s":
                v["mu_s"] = vals["mu_c"] + f * max(vals["mu_s"] - vals["mu_c"], 1e-3 * vals["mu_c"])
            else:
                v[n] = vals[n] * f
        points.append(v)
    costs = _costs(recs, base, points, states)
    centre = int(
        np.argmin([sum(abs(math.log(f)) for f in c) for c in itertools.product(GRID_FACTORS, repeat=len(names))])
    )
    best = int(np.argmin(costs))
    return dict(points[best]), float(costs[centre]), float(costs[best])


def _stage(
    recs: Sequence[Recording],
    base: DamperParams,
    free: Sequence[str],
    vals: Mapping[str, float],
    states: Sequence[tuple[float, float]] | None,
    max_nfev: int,
    fit_x0: bool,
) -> tuple[_Problem, Any]:
    b = _params_with(base, vals, check=False)
    prob = _Problem(recs, b, free, fit_x0=fit_x0, fixed_states=states)
    res = _least_squares(prob, prob.coords_of(vals, states), max_nfev)
    return prob, res


def _params_with(base: DamperParams, vals: Mapping[str, float], check: bool = True) -> DamperParams:
    """``base`` with the fittable fields of ``vals`` (unvalidated copy when ``check`` is False)."""
    changes = {n: float(vals[n]) for n in FITTABLE if n in vals and n != "actuator_gain"}
    if "actuator_gain" in vals and base.actuator == "piezo" and vals["actuator_gain"] != base.actuator_gain:
        changes["k_e"] = contact_stiffness_for_gain(float(vals["actuator_gain"]), base.g_pzt, base.k_pzt)
    if changes.get("mu_s", base.mu_s) < changes.get("mu_c", base.mu_c):
        changes["mu_s"] = changes.get("mu_c", base.mu_c)
    if base.v_d == base.v_s and "v_s" in changes:
        changes["v_d"] = changes["v_s"]
    if check:
        return base.replace(**changes)
    obj = object.__new__(DamperParams)
    for f in dataclasses.fields(DamperParams):
        object.__setattr__(obj, f.name, changes.get(f.name, getattr(base, f.name)))
    return obj


def identify(
    recs: Sequence[Recording],
    base: DamperParams,
    free: Sequence[str] | None = None,
    start: Mapping[str, float] | None = None,
    max_nfev: int = 60,
    fit_x0: bool = True,
    fit_actuator: bool = True,
    level: float = 0.95,
) -> IdentificationResult:
    """Fit the damper model to ``recs`` by output error (module docstring).

    Args:
        recs: one or more recordings (shared physics).
        base: starting values and the fixed parameters (the scenario's physics).
        free: the parameters to fit (names of :data:`FITTABLE`); default :data:`DEFAULT_FREE`,
            plus ``pad_force_loss`` when every recording measures ``F_N`` and it varies.
        start: starting values overriding the equation-error ones (SI).
        max_nfev: evaluation budget of each output-error stage.
        fit_x0: fit each recording's initial displacement and velocity (else from rest).
        fit_actuator: fit Eq. 24's preload and gain from ``U_N`` and ``F_N`` where both are recorded.
        level: confidence level of the intervals, in (0, 1).
    """
    if not (isinstance(level, float) and 0.0 < level < 1.0):
        raise ValueError(f"level must lie in (0, 1), got {level!r}")
    t_start = time.perf_counter()
    free = _free_parameters(recs, base, free, start)
    log = _FitLog()
    # stage 1: the actuator map, by linear least squares; its preload and gain are then fitted
    # with the rest (the load cells are one more output), so their uncertainty propagates
    free = list(free)
    if fit_actuator and base.actuator == "piezo":
        base = _with_actuator_map(recs, base, free, log)
    starts, states = _starting_values(recs, base, free, start, log)
    prob, res, stated = _multistart(recs, base, free, starts, states, max_nfev, fit_x0, log)
    converged = _convergence_messages(prob, res, max_nfev, log)
    q = res.x
    before = prob.n_eval
    estimates, corr, undetermined, s2, n_obs = _uncertainty(prob, q, stated, level, log)
    log.n_eval += prob.n_eval - before
    vals = prob.values_of(q)
    try:
        params = _params_with(base, vals, check=True)
    except ValueError as exc:
        log.messages.append(f"the fitted values do not validate as DamperParams: {exc}")
        params = _params_with(base, vals, check=False)
        converged = False
    noise = {f"{m.rec.name}:{col}": std for m in prob.models for _, _, std, col in m.targets}
    return IdentificationResult(
        params=params,
        estimates=estimates,
        correlation=corr,
        free=prob.free,
        converged=converged,
        message=log.messages,
        undetermined=undetermined,
        residual_variance=s2,
        noise_std=noise,
        n_obs=n_obs,
        n_eval=log.n_eval,
        wall_s=time.perf_counter() - t_start,
        initial_states=[prob.initial_state(q, i) for i in range(len(recs))],
        stages=log.stages,
    )


@dataclass
class _FitLog:
    """What :func:`identify` reports as it goes: messages, each stage's cost, the evaluations."""

    messages: list[str] = field(default_factory=list)
    stages: list[tuple[str, float]] = field(default_factory=list)
    n_eval: int = 0


def _free_parameters(
    recs: Sequence[Recording], base: DamperParams, free: Sequence[str] | None, start: Mapping[str, float] | None
) -> Sequence[str]:
    """The parameters to fit (default :data:`DEFAULT_FREE`, plus ``pad_force_loss`` where every
    recording has a varying ``F_N``), checked; raises ``ValueError`` for what cannot be fitted."""
    if not recs:
        raise ValueError("identify needs at least one recording")
    if free is None:
        free = list(DEFAULT_FREE)
        if all(r.f_n is not None for r in recs) and base.actuator == "piezo":
            spread = max(float(np.ptp(r.f_n)) for r in recs if r.f_n is not None)
            if spread > 0.1 * max(1.0, base.preload):
                free.append("pad_force_loss")
    for name in free:
        if name not in FITTABLE:
            raise ValueError(f"cannot fit {name!r}; the fittable parameters are {', '.join(FITTABLE)}")
    for name in AMPLIFIER:
        if name not in free:
            continue
        value = float((start or {}).get(name, getattr(base, name)))
        if base.actuator != "piezo" or not all(r.u_n is not None and r.f_n is not None for r in recs):
            raise ValueError(f"{name} can be fitted only from recordings with both U_N and F_N (piezo actuator)")
        if not (math.isfinite(value) and value > 0):
            raise ValueError(
                f"{name} needs a finite starting value in (0, inf) {UNITS[name]} (start={{'{name}': ...}} or "
                f"--start {name}=...), got {value!r}"
            )
    if base.friction_model != "lugre":
        raise ValueError("identify fits the LuGre model (friction_model='lugre'); the Coulomb law has no bristle state")
    return free


def _with_actuator_map(recs: Sequence[Recording], base: DamperParams, free: list[str], log: _FitLog) -> DamperParams:
    """Stage 1: ``base`` with Eq. 24's preload (N) and gain (N/V) from the recordings where they
    have both U_N and F_N (unchanged otherwise); those two join ``free`` (in place)."""
    amap = fit_actuator_map(recs)
    if amap is None:
        return base
    f0, gain, _, s_fn = amap
    base = _params_with(base, {"preload": f0, "actuator_gain": gain}, check=False)
    free += [n for n in ("preload", "actuator_gain") if n not in free]
    log.messages.append(
        f"actuator map (Eq. 24) by linear least squares: F0 = {f0:.3f} N, gain = {gain:.5f} N/V "
        f"(residual {s_fn:.3g} N), refined with the rest"
        + "".join(f"; {n} kept from the base" for n in AMPLIFIER if n not in free)
    )
    return base


def _starting_values(
    recs: Sequence[Recording],
    base: DamperParams,
    free: Sequence[str],
    start: Mapping[str, float] | None,
    log: _FitLog,
) -> tuple[list[tuple[str, dict[str, float]]], list[tuple[float, float]]]:
    """Stage 2: the starting values, labelled, the one that simulates closer first (the base's
    or the equation-error ones; the other is :func:`_multistart`'s second start), and each
    recording's initial state (m, m/s) from its data."""
    vals = {n: param_value(base, n) for n in FITTABLE}
    eq_vals = dict(vals)
    eq = equation_error_start(recs, base)
    eq_vals.update({k: v for k, v in eq.items() if k in free or k in LINEAR})
    ratio = param_value(base, "mu_s") / param_value(base, "mu_c")
    for v in (vals, eq_vals):
        if start:
            v.update({k: float(x) for k, x in start.items()})
        if v["mu_s"] <= v["mu_c"] or "mu_s" not in (start or {}):
            v["mu_s"] = v["mu_c"] * ratio
    # the equation-error values start the fit only where their simulation error is lower than
    # the base's (a Coulomb regression misjudges soft bristles); one kernel call for both
    states = data_states(recs)
    costs = _costs(recs, base, [vals, eq_vals], states)
    log.n_eval += len(recs)
    log.stages.append(("start: base / equation error", float(min(costs))))
    starts = [("the base values", vals), ("the equation-error values", eq_vals)]
    if costs[1] <= costs[0]:
        starts.reverse()
    else:
        log.messages.append(
            f"the equation-error start (cost {costs[1]:.4g}) is worse than the base values ({costs[0]:.4g}): "
            "the fit starts from the base"
        )
    if eq_vals == vals:
        starts = starts[:1]
    return starts, states


def _multistart(
    recs: Sequence[Recording],
    base: DamperParams,
    free: Sequence[str],
    starts: Sequence[tuple[str, dict[str, float]]],
    states: list[tuple[float, float]],
    max_nfev: int,
    fit_x0: bool,
    log: _FitLog,
) -> tuple[_Problem, Any, bool]:
    """Stages 3 to 5 from each start in turn while the residual variance stays above
    :data:`S2_RETRY` times the stated noise (a local minimum: the closer-simulating start can
    lie in the wrong basin, e.g. an equation-error start on soft bristles); the lowest cost kept."""
    best: tuple[_Problem, Any, bool] | None = None
    for k, (label, vals) in enumerate(starts):
        if k > 0:
            assert best is not None
            log.messages.append(
                f"the staged fit ended at s^2 = {_s2(best[0], best[1]):.3g} (stated noise: 1): rerun from {label}"
            )
        vals_k, vals_linear = _structured_stages(recs, base, free, dict(vals), states, max_nfev, log)
        prob, res, stated = _final_stage(recs, base, free, vals_k, vals_linear, states, max_nfev, fit_x0, log)
        if best is None or res.cost < best[1].cost:
            best = (prob, res, stated)
        if not stated or _s2(*best[:2]) <= S2_RETRY:
            break
    assert best is not None
    if len(starts) > 1 and k > 0:
        log.messages.append(f"kept the fit with s^2 = {_s2(best[0], best[1]):.3g}")
    return best


def _s2(prob: _Problem, res: Any) -> float:
    """Weighted residual sum of squares per degree of freedom of a least-squares result."""
    return 2.0 * float(res.cost) / max(1, prob.n_obs() - res.x.size)


def _structured_stages(
    recs: Sequence[Recording],
    base: DamperParams,
    free: Sequence[str],
    vals: dict[str, float],
    states: list[tuple[float, float]],
    max_nfev: int,
    log: _FitLog,
) -> tuple[dict[str, float], dict[str, float]]:
    """Stages 3 and 4: the linear structure with friction modelled, then the friction
    parameters from a grid start; returns the values after them and after the linear stage."""
    lin_free = [n for n in free if n in LINEAR or n in ("preload", "actuator_gain", "pad_force_loss")]
    # the initial states from the data, held in the linear stage (where they would absorb the
    # friction parameters' errors), fitted with the rest in the last one
    vals_linear = dict(vals)
    if lin_free and len(lin_free) < len(free):
        prob, res = _stage(recs, base, lin_free, vals, states, max_nfev, False)
        vals = prob.values_of(res.x)
        vals_linear = dict(vals)
        log.stages.append(("linear m, k, c, mu_c", float(2.0 * res.cost)))
        log.n_eval += prob.n_eval
    # stage 4: the friction parameters at the linear stage's m, k, c, from the best point of a
    # coarse grid over the bristle stiffness, the Stribeck velocity and the stiction excess (one
    # kernel call of all grid rows per recording)
    grid_free = [n for n in ("sigma0", "v_s", "mu_s") if n in free]
    if grid_free:
        vals, cost0, cost1 = _grid_start(recs, base, vals, states, grid_free)
        log.n_eval += len(recs)
        log.stages.append(("grid start", cost1))
        if cost1 < cost0:
            log.messages.append(
                f"grid start over {', '.join(grid_free)} (x{', x'.join(f'{f:g}' for f in GRID_FACTORS)}): "
                f"cost {cost0:.4g} -> {cost1:.4g}"
            )
    fric_free = [n for n in free if n not in LINEAR or n == "mu_c"]
    if len(fric_free) < len(free):
        prob, res = _stage(recs, base, fric_free, vals, states, max_nfev, False)
        vals = prob.values_of(res.x)
        log.stages.append(("friction", float(2.0 * res.cost)))
        log.n_eval += prob.n_eval
    return vals, vals_linear


def _final_stage(
    recs: Sequence[Recording],
    base: DamperParams,
    free: Sequence[str],
    vals: dict[str, float],
    vals_linear: dict[str, float],
    states: list[tuple[float, float]],
    max_nfev: int,
    fit_x0: bool,
    log: _FitLog,
) -> tuple[_Problem, Any, bool]:
    """Stage 5: all free parameters, restarted twice when the residual variance is well above
    the stated noise, reweighted once when no noise was stated: ``(problem, result, stated)``."""
    prob, res = _stage(recs, base, free, vals, states, max_nfev, fit_x0)
    log.n_eval += prob.n_eval
    log.stages.append(("all free", float(2.0 * res.cost)))
    stated = all(m.rec.stated_std(col) is not None for m in prob.models for _, _, _, col in m.targets)
    if stated and _s2(prob, res) > S2_RETRY:
        # well above the stated noise: a local minimum is likely; restart from the linear stage's
        # values and from the result, each with the initial states of the data, keep the best
        fitted = prob.values_of(res.x)
        for label, start_vals in (("linear-stage values", vals_linear), ("the result", fitted)):
            p2, r2 = _stage(recs, base, free, start_vals, states, max_nfev, fit_x0)
            log.n_eval += p2.n_eval
            log.stages.append((f"restart from {label}", float(2.0 * r2.cost)))
            if r2.cost < res.cost:
                prob, res = p2, r2
        log.messages.append(
            f"the first fit ended at s^2 = {log.stages[-3][1] / max(1, prob.n_obs() - res.x.size):.3g} "
            "(stated noise: 1); restarted twice, the best kept"
        )
    if not stated:
        r = res.fun
        off = 0
        for m in prob.models:
            for t_i, (ch, meas, std, col) in enumerate(m.targets):
                k = meas.size
                rms = float(np.sqrt(np.mean(r[off : off + k] ** 2))) * std
                m.targets[t_i] = (ch, meas, max(rms, 1e-15), col)
                off += k
        log.messages.append("noise std not stated: estimated from the residuals")
        res = _least_squares(prob, res.x, max_nfev)
        log.stages.append(("reweighted", float(2.0 * res.cost)))
    return prob, res, stated


def _convergence_messages(prob: _Problem, res: Any, max_nfev: int, log: _FitLog) -> bool:
    """The least-squares outcome in ``log``; whether it converged."""
    converged = bool(res.status > 0)
    log.messages.append(f"least squares: {res.message} ({res.nfev} evaluations)")
    if not converged:
        log.messages.append(
            f"NOT CONVERGED: the evaluation budget ({max_nfev}) ran out before a tolerance was met; "
            "the intervals below describe the last iterate, not an optimum"
        )
    if prob.newton_fails > 0:
        log.messages.append(f"{prob.newton_fails:g} substeps hit the Newton iteration cap at the last evaluation")
    return converged


def _uncertainty(
    prob: _Problem, q: np.ndarray, stated: bool, level: float, log: _FitLog
) -> tuple[list[ParameterEstimate], np.ndarray, list[str], float, int]:
    """The intervals at ``q``: ``(estimates, correlation, undetermined, s2, n_obs)``, the residual
    variance scaled by what the stated noise of sensors and inputs explains."""
    jac = prob.jacobian(q)
    r = prob.residuals(q)
    n_obs = r.size
    dof = max(1, n_obs - q.size)
    s2 = float(r @ r) / dof
    # the residual variance the stated noise explains: the sensors' (1) plus what the inputs'
    # noise adds through the model (colored, from the Monte Carlo draws)
    input_effect = prob.input_noise_effect(q)
    s2_expected = 1.0
    if input_effect is not None:
        s2_expected += float(np.mean(np.sum(input_effect**2, axis=1))) / dof
        log.messages.append(f"the recorded inputs' stated noise explains s^2 = {s2_expected:.3g} (sensors alone: 1)")
    if stated and s2 > S2_RETRY * s2_expected:
        log.messages.append(
            f"POOR FIT: the residual variance is {s2:.3g} times the stated sensor noise, {s2_expected:.3g} expected "
            "(a local minimum, a wrong noise statement or physics the model lacks); the intervals are scaled by it"
        )
    # the sensors' share scaled by the residual variance beyond the inputs' share (which the
    # input term of the covariance carries): no double counting of the inputs' noise
    s2_sensor = s2 / s2_expected if stated else s2
    estimates, corr, undetermined = _intervals(prob, q, jac, s2_sensor, dof, input_effect, level)
    lo, hi = prob.lower_bounds(), prob.upper_bounds()
    for i, name in enumerate(prob.free):
        if q[i] <= lo[i] + 1e-9 or q[i] >= hi[i] - 1e-9:
            log.messages.append(f"{name} ended at a bound of its admissible range; its interval is not reliable")
    return estimates, corr, undetermined, s2, n_obs


def _intervals(
    prob: _Problem,
    q: np.ndarray,
    jac: np.ndarray,
    s2: float,
    dof: int,
    input_effect: np.ndarray | None = None,
    level: float = 0.95,
) -> tuple[list[ParameterEstimate], np.ndarray, list[str]]:
    """95 % intervals, correlation and the undetermined parameters from the Jacobian.

    The covariance is ``s^2 (J^T J)^-1`` plus, where the inputs' noise is stated, the
    linearized spread of the estimate under that noise: each draw's residual perturbation
    ``dr`` moves the optimum by ``-J^+ dr``, and the draws' mean outer product is added."""
    from scipy.stats import t as student_t

    z = float(student_t.ppf(0.5 + 0.5 * level, dof))
    u, sv, vt = np.linalg.svd(jac, full_matrices=False)
    keep = sv > sv[0] * 1e-12
    inv_s2 = np.where(keep, 1.0 / np.where(keep, sv, 1.0) ** 2, 0.0)
    cov = s2 * (vt.T * inv_s2) @ vt
    if input_effect is not None:
        pinv = (vt.T * np.where(keep, 1.0 / np.where(keep, sv, 1.0), 0.0)) @ u.T
        dq = input_effect @ pinv.T  # (draws, n_coords)
        cov = cov + dq.T @ dq / dq.shape[0]
    singular = sv < sv[0] * SINGULAR_SHARE
    weak: set[int] = set()
    for k in np.flatnonzero(singular):
        weak.add(int(np.argmax(np.abs(vt[k]))))
    ng = prob.n_global
    vals = prob.values_of(q)
    estimates = []
    undetermined = []
    for i, name in enumerate(prob.free):
        se = math.sqrt(max(cov[i, i], 0.0))
        kind, scale = FITTABLE[name]
        value = vals[name]
        if kind == "log":
            low, high = math.exp(min(q[i] - z * se, 700.0)), math.exp(min(q[i] + z * se, 700.0))
        elif kind == "lin":
            low, high = (q[i] - z * se) * scale, (q[i] + z * se) * scale
        else:  # mu_s = mu_c + exp(q): delta method over (log mu_c, q) where mu_c is free
            grad = np.zeros(q.size)
            grad[i] = math.exp(min(q[i], 700.0))
            if "mu_c" in prob.free:
                grad[prob.free.index("mu_c")] = vals["mu_c"]
            sd = math.sqrt(max(float(grad @ cov @ grad), 0.0))
            low, high = value - z * sd, value + z * sd
        est = ParameterEstimate(name, value, low, high, UNITS[name], True)
        determined = est.relative_half_width <= UNDETERMINED_HALF_WIDTH and i not in weak
        est = dataclasses.replace(est, determined=determined)
        estimates.append(est)
        if not determined:
            why = (
                f"its {level:.0%} interval [{low:.4g}, {high:.4g}] {UNITS[name]} spans more than "
                f"+-{UNDETERMINED_HALF_WIDTH:.0%}"
                if est.relative_half_width > UNDETERMINED_HALF_WIDTH
                else "it dominates a near-singular direction of the Jacobian"
            )
            undetermined.append(f"{name} is not determined by these data: {why}")
    sds = np.sqrt(np.maximum(np.diag(cov)[:ng], 1e-300))
    corr = cov[:ng, :ng] / np.outer(sds, sds)
    return estimates, corr, undetermined


# ---------------------------------------------------------------------------- validation
@dataclass(frozen=True)
class RecordingValidation:
    """Measured versus simulated figures of one recording (SI)."""

    name: str
    fitted: bool
    x_rms_measured: float
    x_rms_simulated: float
    p_dis_simulated: float  # W, contact dissipation of the simulation
    p_dis_measured: float  # W, mean of F_f,est v with F_f,est from Eq. 1 and the fitted m, k, c
    nrmse_x: float  # rms of x residual / rms of measured x
    time: np.ndarray
    x_measured: np.ndarray
    x_simulated: np.ndarray
    ff_simulated: np.ndarray
    ff_measured: np.ndarray


def validate(
    params: DamperParams, recs: Sequence[Recording], fitted: Sequence[bool], states: Sequence[tuple[float, float]]
) -> list[RecordingValidation]:
    """Simulate ``params`` on each recording and compare with the measurement."""
    free: tuple[str, ...] = ()
    prob = _Problem(recs, params, free, fit_x0=False)
    vals = {n: param_value(params, n) for n in FITTABLE}
    out = []
    for i, m in enumerate(prob.models):
        traj = prob.simulate_rows(m, prob.row(m, vals)[None, :], [states[i] if i < len(states) else (0.0, 0.0)])[0]
        r = m.rec
        ts = r.sample_period
        dur = r.n_intervals * ts
        x_sim = traj[:, R_X]
        if r.x is not None:
            xs, v, a = _smooth_derivatives(r.x, ts)
            if r.a is not None:
                a = r.a
            ff_meas = r.f_exc - params.mass * a - params.damping * v - params.stiffness * xs
            p_meas = float(np.mean(ff_meas[1:] * v[1:]))
            x_meas = r.x[1:]
            nrmse = float(np.sqrt(np.mean((x_sim - x_meas) ** 2)) / max(np.sqrt(np.mean(x_meas**2)), 1e-300))
            x_rms_m = float(np.sqrt(np.mean(x_meas**2)))
        else:
            ff_meas = np.full(r.time.size, np.nan)
            p_meas, nrmse, x_rms_m = math.nan, math.nan, math.nan
            x_meas = np.full(x_sim.size, np.nan)
        out.append(
            RecordingValidation(
                name=r.name,
                fitted=bool(fitted[i]),
                x_rms_measured=x_rms_m,
                x_rms_simulated=float(np.sqrt(np.mean(x_sim**2))),
                p_dis_simulated=float(traj[:, R_D_FRIC].sum() / dur),
                p_dis_measured=p_meas,
                nrmse_x=nrmse,
                time=r.time[1:],
                x_measured=x_meas,
                x_simulated=x_sim,
                ff_simulated=traj[:, R_FF],
                ff_measured=ff_meas[1:],
            )
        )
    return out


# ---------------------------------------------------------------------------- bootstrap
def segments(rec: Recording, n: int) -> list[Recording]:
    """``rec`` cut into ``n`` consecutive segments of equal length (each its own initial state)."""
    if not (isinstance(n, int) and n >= 1) or rec.time.size // n < 200:
        raise ValueError(f"segments must lie in [1, {max(1, rec.time.size // 200)}] for {rec.name!r}, got {n!r}")
    edges = np.linspace(0, rec.time.size - 1, n + 1).astype(int)
    out = []
    for k in range(n):
        sl = slice(int(edges[k]), int(edges[k + 1]) + 1)

        def cut(a: np.ndarray | None, sl: slice = sl) -> np.ndarray | None:
            return None if a is None else a[sl].copy()

        t = rec.time[sl]
        out.append(
            dataclasses.replace(
                rec,
                name=f"{rec.name}#{k}",
                time=t - t[0],
                f_exc=rec.f_exc[sl].copy(),
                x=cut(rec.x),
                a=cut(rec.a),
                u_n=cut(rec.u_n),
                f_n=cut(rec.f_n),
            )
        )
    return out


def bootstrap(
    recs: Sequence[Recording],
    result: IdentificationResult,
    n_resamples: int = 20,
    n_segments: int = 4,
    seed: int = 0,
    level: float = 0.95,
    max_nfev: int = 20,
) -> dict[str, tuple[float, float]]:
    """Percentile intervals of the free parameters from a bootstrap over segments: each
    recording cut into ``n_segments``, the segments drawn with replacement and refitted jointly
    from ``result`` (each segment its own initial state). Returns ``{name: (low, high)}``."""
    if not (isinstance(n_resamples, int) and n_resamples >= 2):
        raise ValueError(f"n_resamples must be an integer >= 2, got {n_resamples!r}")
    pool = [s for r in recs for s in segments(r, n_segments)]
    rng = np.random.default_rng(seed)
    free = list(result.free)
    start = _actuator_vals(result.params)
    draws: dict[str, list[float]] = {n: [] for n in free}
    for _ in range(n_resamples):
        pick = [pool[i] for i in rng.integers(0, len(pool), size=len(pool))]
        pick = [dataclasses.replace(s, name=f"{s.name}.{j}") for j, s in enumerate(pick)]
        prob, res = _stage(pick, result.params, free, start, data_states(pick), max_nfev, True)
        vals = prob.values_of(res.x)
        for n in free:
            draws[n].append(vals[n])
    a = 0.5 * (1.0 - level)
    return {n: (float(np.quantile(v, a)), float(np.quantile(v, 1.0 - a))) for n, v in draws.items()}


def _actuator_vals(p: DamperParams) -> dict[str, float]:
    return {n: param_value(p, n) for n in FITTABLE}
