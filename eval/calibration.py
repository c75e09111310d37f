"""Least-squares calibration of the damper model to a measured constant-voltage table.

Three steps, all for one table (one frequency):

1. **Actuator map.** Eq. (24) is affine, F_N = F0 + k_e/(k_e + k_pzt) G_pzt U_N: a linear
   least-squares fit of the measured mean normal force against U_N gives the preload F0 and the
   slope, and Eq. (23) inverted gives k_e (:func:`fit_actuator_map`).
2. **Start.** The harmonic balance of Section 3.3 with the viscous term c kept
   (:func:`damped_displacement_amplitude`; Eq. 9 at c = 0) is fitted to the table in
   milliseconds from a few starts; it places the excitation amplitude, the friction level, the
   pad-force loss, the damping and the mass in the right basin.
3. **Refinement** with the simulator inside :func:`scipy.optimize.least_squares`: each residual
   evaluation is one parallel :func:`~frictiongym.envs.core.steady_state.steady_state_batch` call
   over all voltages, and each Jacobian one call over all voltages x all free parameters
   (forward differences).

Residuals are ``(simulated - measured) / max|measured|`` per voltage for P_dis and x_rms, and
for P_inj where the table has it: P_inj - P_dis measures the viscous loss, which separates the
damping c from the effective mass (P_dis and x_rms alone only fix the dynamic stiffness
|k - m omega^2 + j c omega|). The simulated normal force is the actuator map (reported, not fitted).

Fit parameters (:data:`FIT_PARAMETERS`): ``amplitude`` F (N), ``mu_c`` (the friction level;
``mu_s`` and ``sigma2`` keep their ratio to it, [CdW95]), ``pad_force_loss`` (N, the part of
the measured normal force that does not act on the pads), ``sigma0`` (contact stiffness per unit
normal force, 1/m), ``damping`` c (N s/m), ``mass`` m (kg), ``v_s`` (Stribeck velocity, m/s;
``v_d`` keeps its ratio to it), ``stiction_ratio`` mu_s/mu_c. A fitted ``sigma0`` or ``mass``
re-derives ``sigma1`` by the preset convention (:func:`~frictiongym.envs.core.params.default_sigma1`).
A pure pad-force *ratio* is not a parameter of its own: it multiplies mu_c, sigma0, sigma1 and
sigma2 alike, so it is absorbed in ``mu_c`` (with ``sigma0``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from ..envs.core.analytic import friction_parameter
from ..envs.core.params import DamperParams
from ..envs.core.steady_state import SteadyState, steady_state_batch
from .paper_data import MeasuredTable

#: Fitting settle time (s) and measured cycles: those of the steady-state defaults
#: (:mod:`frictiongym.envs.core.steady_state`), so that the fit and the ``paper`` analysis agree.
FIT_SETTLE_TIME = 0.5
FIT_MEASURE_CYCLES = 20
#: Forward-difference step of the Jacobian, in the optimizer's variables (log10 units or
#: fractions of the largest measured normal force): 0.23 % relative changes.
JACOBIAN_STEP = 1e-3
#: Contact stiffnesses per unit normal force (1/m) tried as starts of a fitted ``sigma0``
#: (pre-sliding deflections mu_c/sigma0 from 50 um down to 0.05 um at mu_c = 0.5).
SIGMA0_STARTS = (1e4, 1e5, 1e6, 1e7)
#: Factors on the start's Stribeck velocity tried as starts of a fitted ``v_s``.
V_S_START_FACTORS = (1.0, 0.5, 2.0)
#: Residual of every entry for a trial point outside the parameters' admissible region.
INVALID_RESIDUAL = 1.0
#: Quantities a table can be fitted on (``MeasuredRow`` field = ``SteadyState`` field).
TARGETS = ("p_dis", "x_rms", "p_inj", "friction_force_rms")
#: Those fitted by default where the table has them (the friction-force rms is reported, not fitted).
DEFAULT_TARGETS = ("p_dis", "x_rms", "p_inj")
#: The fit reported in ``envs/core/paper_calibration.py``: Table 3 reaches the 15 % target with it;
#: without the mass and the damping the best is about 25 % (see that module). The Stribeck
#: velocity keeps the paper's 0.02 m/s (Section 4.4): freeing it (``v_s``) gives no better fit.
DEFAULT_FIT = ("amplitude", "mu_c", "pad_force_loss", "sigma0", "damping", "mass")
#: Parameters the harmonic-balance start can place (the others keep their base value).
_HB_PARAMETERS = ("amplitude", "mu_c", "pad_force_loss", "damping", "mass")


@dataclass(frozen=True)
class FitParameter:
    """One parameter the calibration can fit: bounds in SI units, fitted in log10 if ``log``."""

    name: str
    unit: str
    lower: float
    upper: float
    log: bool
    doc: str


FIT_PARAMETERS: dict[str, FitParameter] = {
    p.name: p
    for p in (
        FitParameter("amplitude", "N", 0.1, 1e4, True, "excitation amplitude F"),
        FitParameter("mu_c", "-", 0.01, 5.0, True, "Coulomb friction level (mu_s, sigma2 scale with it)"),
        FitParameter("pad_force_loss", "N", 0.0, math.inf, False, "measured normal force not acting on the pads"),
        FitParameter("sigma0", "1/m", 1e3, 1e8, True, "bristle (contact) stiffness per unit normal force"),
        FitParameter("damping", "N s/m", 1e-2, 1e4, True, "viscous damping c"),
        FitParameter("mass", "kg", 1e-2, 1e2, True, "effective moving mass m"),
        FitParameter("v_s", "m/s", 1e-3, 1.0, True, "Stribeck velocity (v_d scales with it)"),
        FitParameter("stiction_ratio", "-", 1.0, 5.0, False, "mu_s / mu_c"),
    )
}


def parse_fit(spec: str | Sequence[str]) -> tuple[str, ...]:
    """Fit parameter names from ``"a,b,c"`` or a sequence; ``ValueError`` for unknown or repeated names."""
    names = [s.strip() for s in (spec.split(",") if isinstance(spec, str) else spec) if s.strip()]
    if not names:
        raise ValueError(f"--fit needs at least one of {', '.join(FIT_PARAMETERS)}")
    for n in names:
        if n not in FIT_PARAMETERS:
            raise ValueError(f"--fit: unknown parameter {n!r} (choose from {', '.join(FIT_PARAMETERS)})")
    if len(set(names)) != len(names):
        raise ValueError("--fit lists a parameter twice")
    return tuple(names)


def parameter_value(params: DamperParams, name: str) -> float:
    """Current value of fit parameter ``name`` in ``params`` (SI)."""
    if name == "stiction_ratio":
        return params.mu_s / params.mu_c
    return float(getattr(params, name))


def apply_values(base: DamperParams, values: dict[str, float]) -> DamperParams:
    """``base`` with the fit parameters ``values`` applied (validated; ``ValueError`` if inadmissible)."""
    kw: dict[str, object] = {}
    mu = values.get("mu_c", base.mu_c)
    ratio = values.get("stiction_ratio", base.mu_s / base.mu_c)
    if "mu_c" in values or "stiction_ratio" in values:
        kw.update(mu_c=mu, mu_s=ratio * mu, sigma2=base.sigma2 / base.mu_c * mu)
    if "v_s" in values:
        kw.update(v_s=values["v_s"], v_d=base.v_d / base.v_s * values["v_s"])
    for name in ("amplitude", "pad_force_loss", "sigma0", "damping", "mass"):
        if name in values:
            kw[name] = values[name]
    if "sigma0" in values or "mass" in values:
        kw["sigma1"] = float("nan")  # re-derived by DamperParams (default_sigma1)
    return base.replace(**kw)


# --------------------------------------------------------------------------- actuator map
@dataclass(frozen=True)
class ActuatorMap:
    """Eq. (24) fitted to a table: F_N = offset + gain U_N."""

    offset: float  # N, the preload F0
    gain: float  # N/V, k_e/(k_e + k_pzt) G_pzt
    k_e: float  # N/m, Eq. (23) inverted
    residual: np.ndarray  # (map - measured) / max measured F_N, per voltage


def contact_stiffness_for_gain(gain: float, g_pzt: float, k_pzt: float) -> float:
    """k_e (N/m) for which Eq. (23) gives the force-per-volt ``gain``: k_e = gain k_pzt/(G_pzt - gain)."""
    if not 0.0 < gain < g_pzt:
        raise ValueError(f"the measured normal force per volt must lie in (0, G_pzt = {g_pzt:g}) N/V, got {gain:g}")
    return gain * k_pzt / (g_pzt - gain)


def fit_actuator_map(table: MeasuredTable, base: DamperParams) -> ActuatorMap:
    """Least-squares affine fit of the table's mean normal force against the voltage (Eq. 24)."""
    u = table.voltages
    fn = table.column("normal_force")
    gain, offset = np.polyfit(u, fn, 1)
    k_e = contact_stiffness_for_gain(float(gain), base.g_pzt, base.k_pzt)
    return ActuatorMap(float(offset), float(gain), k_e, (offset + gain * u - fn) / np.max(np.abs(fn)))


# --------------------------------------------------------------------------- harmonic balance start
def damped_displacement_amplitude(
    force_amplitude: float, a: float, omega: float, mass: float, stiffness: float, damping: float
) -> float:
    """X (m) of the first-harmonic balance with the viscous term kept (Section 3.3.1 without
    neglecting c): F^2 = ((k - m omega^2) X)^2 + (c omega X + a)^2. Equals Eq. (9) at c = 0;
    0 when a >= F (sticking)."""
    if force_amplitude <= 0.0 or a >= force_amplitude:
        return 0.0
    re = stiffness - mass * omega * omega
    cw = damping * omega
    qa = re * re + cw * cw
    qb = 2.0 * cw * a
    qc = a * a - force_amplitude * force_amplitude
    return (-qb + math.sqrt(qb * qb - 4.0 * qa * qc)) / (2.0 * qa)


def harmonic_balance_figures(params: DamperParams, voltages: np.ndarray) -> dict[str, np.ndarray]:
    """P_dis, x_rms, P_inj (SI) and the friction-force rms of the damped harmonic balance at each
    constant voltage: the Coulomb force is a square wave of rms mu F_N while sliding, and carries
    the whole excitation (rms F/sqrt 2) while stuck."""
    p_dis, x_rms, p_inj, ffr = [], [], [], []
    w = params.omega
    for u in voltages:
        fn = max(float(params.normal_force(u)), 0.0)
        a = friction_parameter(params.mu_c, fn)
        x = damped_displacement_amplitude(params.amplitude, a, w, params.mass, params.stiffness, params.damping)
        p_dis.append(0.5 * a * w * x)  # Eq. (12)
        x_rms.append(x / math.sqrt(2.0))
        p_inj.append(0.5 * (a + params.damping * w * x) * w * x)
        ffr.append(params.mu_c * fn if x > 0.0 else params.amplitude / math.sqrt(2.0))
    return {
        "p_dis": np.array(p_dis),
        "x_rms": np.array(x_rms),
        "p_inj": np.array(p_inj),
        "friction_force_rms": np.array(ffr),
    }


# --------------------------------------------------------------------------- the fit
@dataclass
class _Problem:
    """Maps optimizer variables y to parameters and residuals."""

    table: MeasuredTable
    base: DamperParams
    fit: tuple[str, ...]
    targets: tuple[str, ...]
    settle_time: float
    measure_cycles: int
    fn_scale: float = field(init=False)
    measured: dict[str, np.ndarray] = field(init=False)
    scales: dict[str, float] = field(init=False)
    lower: np.ndarray = field(init=False)
    upper: np.ndarray = field(init=False)
    n_eval: int = 0

    def __post_init__(self) -> None:
        fn = self.table.column("normal_force")
        self.fn_scale = float(np.max(np.abs(fn)))
        self.measured = {t: self.table.column(t) for t in self.targets}
        self.scales = {t: float(np.max(np.abs(v))) for t, v in self.measured.items()}
        for t, s in self.scales.items():
            if s <= 0.0:
                raise ValueError(f"the table's {t} column needs a nonzero largest value")
        pad_max = float(np.min(self.base.measured_normal_force(self.table.voltages)))
        lo, hi = [], []
        for n in self.fit:
            fp = FIT_PARAMETERS[n]
            upper = min(fp.upper, pad_max, self.base.preload) if n == "pad_force_loss" else fp.upper
            lo.append(self.to_y(n, fp.lower))
            hi.append(self.to_y(n, upper))
        self.lower, self.upper = np.array(lo), np.array(hi)

    def to_y(self, name: str, value: float) -> float:
        return math.log10(value) if FIT_PARAMETERS[name].log else value / self.fn_scale

    def from_y(self, name: str, y: float) -> float:
        return 10.0**y if FIT_PARAMETERS[name].log else y * self.fn_scale

    def values(self, y: np.ndarray) -> dict[str, float]:
        return {n: self.from_y(n, float(v)) for n, v in zip(self.fit, y, strict=True)}

    def params(self, y: np.ndarray) -> DamperParams | None:
        try:
            return apply_values(self.base, self.values(y))
        except ValueError:
            return None

    def residual_of(self, figures: dict[str, np.ndarray]) -> np.ndarray:
        return np.concatenate([(figures[t] - self.measured[t]) / self.scales[t] for t in self.targets])

    @property
    def n_residuals(self) -> int:
        return len(self.targets) * len(self.table)

    def simulate(self, ys: Sequence[np.ndarray]) -> list[np.ndarray]:
        """Residual vectors for each y, all voltages of all valid points in one parallel call."""
        plist = [self.params(y) for y in ys]
        valid = [p for p in plist if p is not None]
        res: list[np.ndarray] = []
        sweeps = (
            iter(simulate_sweeps(valid, self.table.voltages, self.settle_time, self.measure_cycles))
            if valid
            else iter(())
        )
        for p in plist:
            if p is None:
                res.append(np.full(self.n_residuals, INVALID_RESIDUAL))
            else:
                res.append(self.residual_of(figures_of(next(sweeps))))
        self.n_eval += len(ys)
        return res


def simulate_sweeps(
    param_sets: Sequence[DamperParams], voltages: np.ndarray, settle_time: float, measure_cycles: int
) -> list[list[SteadyState]]:
    """The constant-voltage sweep of every parameter set, in one parallel ``steady_state_batch`` call."""
    v = np.asarray(voltages, dtype=np.float64)
    flat = [p for p in param_sets for _ in v]
    out = steady_state_batch(flat, np.tile(v, len(param_sets)), settle_time, measure_cycles)
    return [out[i * v.size : (i + 1) * v.size] for i in range(len(param_sets))]


def figures_of(states: Sequence[SteadyState]) -> dict[str, np.ndarray]:
    """P_dis, x_rms, P_inj (SI) and the mean pad normal force of a simulated sweep."""
    return {
        "p_dis": np.array([s.p_dis for s in states]),
        "x_rms": np.array([s.x_rms for s in states]),
        "p_inj": np.array([s.p_inj for s in states]),
        "normal_force": np.array([s.normal_force_mean for s in states]),
        "friction_force_rms": np.array([s.friction_force_rms for s in states]),
    }


def _harmonic_balance_start(prob: _Problem) -> dict[str, float]:
    """Best damped-harmonic-balance fit over a few starts, for the parameters it can place."""
    free = tuple(n for n in prob.fit if n in _HB_PARAMETERS)
    if not free:
        return {}
    u = prob.table.voltages
    idx = [prob.fit.index(n) for n in free]

    def resid(y: np.ndarray) -> np.ndarray:
        p = prob.params(_embed(prob, dict(zip(free, y, strict=True))))
        if p is None:
            return np.full(prob.n_residuals, INVALID_RESIDUAL)
        return prob.residual_of(harmonic_balance_figures(p, u))

    fn_min = float(np.min(prob.base.measured_normal_force(u)))
    fn_max = float(np.max(prob.base.measured_normal_force(u)))
    best: tuple[float, np.ndarray] | None = None
    losses = (0.0, 0.3, 0.6) if "pad_force_loss" in free else (prob.base.pad_force_loss / fn_min,)
    masses = (1.0, 2.0, 4.0) if "mass" in free else (1.0,)
    for lf in losses:
        for mf in masses:
            start = {"pad_force_loss": lf * fn_min, "mass": mf * prob.base.mass, "mu_c": prob.base.mu_c}
            # an amplitude just above the largest friction level keeps every row sliding (nonzero gradient)
            start["amplitude"] = 1.1 * friction_parameter(prob.base.mu_c, fn_max - start["pad_force_loss"])
            start["damping"] = prob.base.damping
            y0 = np.array(
                [np.clip(prob.to_y(n, start[n]), prob.lower[i], prob.upper[i]) for n, i in zip(free, idx, strict=True)]
            )
            r = least_squares(resid, y0, bounds=(prob.lower[idx], prob.upper[idx]), method="trf")
            if best is None or r.cost < best[0]:
                best = (float(r.cost), r.x)
    assert best is not None
    return {n: prob.from_y(n, float(v)) for n, v in zip(free, best[1], strict=True)}


def _simulator_starts(prob: _Problem, y0: np.ndarray) -> list[np.ndarray]:
    """Starts for the simulator fit: for each ``v_s`` start (``y0``'s scaled by
    :data:`V_S_START_FACTORS`, where fitted) the best ``sigma0`` of ``y0``'s and
    :data:`SIGMA0_STARTS` (where fitted), all tried in one parallel call.

    The harmonic balance sees neither the contact stiffness nor the Stribeck velocity, and the
    simulated fit has a basin per friction regime (soft contact: elastic pre-sliding; stiff
    contact or a low Stribeck velocity: stick-slip). Which ``v_s`` basin holds the best fit does
    not show in the starting cost, so each is refined; a poor ``sigma0`` does show."""
    vs_starts = [y0[prob.fit.index("v_s")] + math.log10(f) for f in V_S_START_FACTORS] if "v_s" in prob.fit else [None]
    s0_starts = (
        [y0[prob.fit.index("sigma0")]] + [math.log10(s) for s in SIGMA0_STARTS] if "sigma0" in prob.fit else [None]
    )
    groups: list[list[np.ndarray]] = []
    for vs in vs_starts:
        group = []
        for s0 in s0_starts:
            y = y0.copy()
            for name, v in (("v_s", vs), ("sigma0", s0)):
                if v is not None:
                    i = prob.fit.index(name)
                    y[i] = np.clip(v, prob.lower[i], prob.upper[i])
            group.append(y)
        groups.append(group)
    costs = iter(float(r @ r) for r in prob.simulate([y for g in groups for y in g]))
    best = []
    for g in groups:
        c = [next(costs) for _ in g]
        best.append(g[int(np.argmin(c))])
    return best


def _embed(prob: _Problem, partial_y: dict[str, float]) -> np.ndarray:
    """A full y vector: ``partial_y`` where given, the base values elsewhere."""
    return np.array([partial_y.get(n, prob.to_y(n, parameter_value(prob.base, n))) for n in prob.fit])


@dataclass(frozen=True)
class CalibrationResult:
    """Fitted parameters, residuals per voltage and the optimum voltages (SI units)."""

    table: MeasuredTable
    fit: tuple[str, ...]
    targets: tuple[str, ...]
    params: DamperParams
    values: dict[str, float]
    start: dict[str, float]  # the simulator fit's start (harmonic balance, sigma0 grid, base)
    actuator: ActuatorMap
    measured: dict[str, np.ndarray]
    simulated: dict[str, np.ndarray]
    residuals: dict[str, np.ndarray]  # (sim - measured)/max|measured| per voltage, fraction
    measured_optimum_voltage: float
    simulated_optimum_voltage: float
    cost: float
    n_evaluations: int
    wall_time: float
    success: bool
    message: str
    settle_time: float
    measure_cycles: int

    def max_residual(self, target: str) -> float:
        """Largest |residual| of ``target`` over the voltages, as a fraction of its largest measured value."""
        return float(np.max(np.abs(self.residuals[target])))

    @property
    def optimum_matches(self) -> bool:
        return self.measured_optimum_voltage == self.simulated_optimum_voltage

    def as_dict(self) -> dict[str, object]:
        """JSON-able summary: parameters, residuals in percent per voltage, optimum, timings."""
        return {
            "table": self.table.name,
            "source": self.table.source,
            "frequency_hz": self.table.frequency,
            "fit": list(self.fit),
            "targets": list(self.targets),
            "values": dict(self.values),
            "start": dict(self.start),
            "actuator": {
                "preload_n": self.actuator.offset,
                "gain_n_per_v": self.actuator.gain,
                "k_e_n_per_m": self.actuator.k_e,
                "fn_residual_percent": (100.0 * self.actuator.residual).tolist(),
            },
            "params": {f: getattr(self.params, f) for f in self.params.__dataclass_fields__},
            "voltages_v": self.table.voltages.tolist(),
            "measured": {k: v.tolist() for k, v in self.measured.items()},
            "simulated": {k: v.tolist() for k, v in self.simulated.items()},
            "residuals_percent": {k: (100.0 * v).tolist() for k, v in self.residuals.items()},
            "max_residual_percent": {k: 100.0 * self.max_residual(k) for k in self.residuals},
            "measured_optimum_voltage_v": self.measured_optimum_voltage,
            "simulated_optimum_voltage_v": self.simulated_optimum_voltage,
            "optimum_matches": self.optimum_matches,
            "cost": self.cost,
            "n_evaluations": self.n_evaluations,
            "wall_time_s": self.wall_time,
            "success": self.success,
            "message": self.message,
            "settle_s": self.settle_time,
            "cycles": self.measure_cycles,
        }


def default_targets(table: MeasuredTable) -> tuple[str, ...]:
    """P_dis and x_rms, plus P_inj where the table has it (:data:`DEFAULT_TARGETS`)."""
    return tuple(t for t in DEFAULT_TARGETS if table.has(t))


def default_fit(table: MeasuredTable) -> tuple[str, ...]:
    """:data:`DEFAULT_FIT`, without ``damping`` when the table has no P_inj (it would trade off with the mass)."""
    return DEFAULT_FIT if table.has("p_inj") else tuple(n for n in DEFAULT_FIT if n != "damping")


def calibrate(
    table: MeasuredTable,
    base: DamperParams | None = None,
    fit: Sequence[str] | None = None,
    targets: Sequence[str] | None = None,
    settle_time: float = FIT_SETTLE_TIME,
    measure_cycles: int = FIT_MEASURE_CYCLES,
    max_evaluations: int = 40,
    fit_actuator: bool = True,
) -> CalibrationResult:
    """Fit ``fit`` (names of :data:`FIT_PARAMETERS`) of ``base`` to ``table`` by least squares.

    ``base`` defaults to the uncalibrated device, ``DamperParams()`` (Table 1, Section 4.3-4.4,
    [CdW95]), at the table's frequency. With ``fit_actuator`` the preload and k_e come from the
    table's normal forces first (Eq. 24). ``max_evaluations`` bounds the simulator-in-the-loop
    iterations of each start (each one parallel call). Raises ``ValueError`` for a bad table or
    parameter name.

    The fit is local: from the harmonic-balance start it recovers parameters some tens of percent
    away exactly (``tests/test_calibration.py``); a contact stiffness or Stribeck velocity far from
    the start can end in a local minimum, which the returned residuals show.
    """
    t0 = time.perf_counter()
    fit = default_fit(table) if fit is None else parse_fit(fit)
    targets = default_targets(table) if targets is None else tuple(targets)
    _check_request(table, fit, targets, max_evaluations)
    base, actuator = _calibration_base(table, base, fit_actuator)
    u = table.voltages
    prob = _Problem(table, base, fit, targets, settle_time, measure_cycles)
    hb = _harmonic_balance_start(prob)
    starts = _simulator_starts(
        prob, np.clip(_embed(prob, {n: prob.to_y(n, v) for n, v in hb.items()}), prob.lower, prob.upper)
    )
    r, y0 = _least_squares(prob, starts, max_evaluations)
    start = prob.values(y0)
    values = prob.values(r.x)
    params = apply_values(base, values)
    measured, sim, residuals = _fitted_figures(table, params, settle_time, measure_cycles)
    return CalibrationResult(
        table=table,
        fit=fit,
        targets=targets,
        params=params,
        values=values,
        start=start,
        actuator=actuator,
        measured=measured,
        simulated=sim,
        residuals=residuals,
        measured_optimum_voltage=table.optimum_voltage,
        simulated_optimum_voltage=float(u[int(np.argmax(sim["p_dis"]))]),
        cost=float(r.cost),
        n_evaluations=prob.n_eval,
        wall_time=time.perf_counter() - t0,
        success=bool(r.success),
        message=str(r.message),
        settle_time=settle_time,
        measure_cycles=measure_cycles,
    )


def _check_request(table: MeasuredTable, fit: Sequence[str], targets: Sequence[str], max_evaluations: int) -> None:
    """Raise ``ValueError`` for targets the table lacks, fewer residuals than parameters or no evaluation."""
    for t in targets:
        if t not in TARGETS:
            raise ValueError(f"targets must be among {', '.join(TARGETS)}, got {t!r}")
        if not table.has(t):
            raise ValueError(f"table {table.name} has no {t} column to fit")
    if len(targets) * len(table) < len(fit):
        raise ValueError(
            f"{len(fit)} fit parameters need at least as many residuals, the table gives {len(targets) * len(table)}"
        )
    if max_evaluations < 1:
        raise ValueError(f"max_evaluations must be >= 1, got {max_evaluations!r}")


def _calibration_base(
    table: MeasuredTable, base: DamperParams | None, fit_actuator: bool
) -> tuple[DamperParams, ActuatorMap]:
    """The parameters the fit starts from, at the table's frequency (Hz), and the actuator map
    of the table's normal forces (Eq. 24; applied to the preload, N, and k_e, N/m, with
    ``fit_actuator``)."""
    base = DamperParams(frequency=table.frequency) if base is None else base.replace(frequency=table.frequency)
    if base.actuator != "piezo":
        raise ValueError("calibration needs the piezo actuator (voltage command)")
    u = table.voltages
    if np.min(u) < base.u_min or np.max(u) > base.u_max:
        raise ValueError(f"table voltages must lie in [{base.u_min:g}, {base.u_max:g}] V")
    actuator = fit_actuator_map(table, base)
    if fit_actuator:
        base = base.replace(
            preload=actuator.offset, k_e=actuator.k_e, pad_force_loss=min(base.pad_force_loss, actuator.offset)
        )
    return base, actuator


def _least_squares(prob: _Problem, starts: Sequence[np.ndarray], max_evaluations: int) -> tuple[Any, np.ndarray]:
    """SciPy's trust-region least squares from each start (a forward-difference Jacobian, one
    parallel simulator call per evaluation): the best result and its start."""
    cache: dict[bytes, np.ndarray] = {}

    def fun(y: np.ndarray) -> np.ndarray:
        key = y.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = prob.simulate([y])[0]
        return cache[key]

    def jac(y: np.ndarray) -> np.ndarray:
        f0 = fun(y)
        steps = []
        for i in range(y.size):
            h = JACOBIAN_STEP if y[i] + JACOBIAN_STEP <= prob.upper[i] else -JACOBIAN_STEP
            yi = y.copy()
            yi[i] += h
            steps.append((yi, h))
        cols = prob.simulate([s for s, _ in steps])
        return np.column_stack([(c - f0) / h for c, (_, h) in zip(cols, steps, strict=True)])

    r, y0 = None, starts[0]
    for y in starts:
        ry = least_squares(
            fun,
            y,
            jac=jac,
            bounds=(prob.lower, prob.upper),
            method="trf",
            x_scale=1.0,
            ftol=1e-3,
            xtol=1e-4,
            max_nfev=max_evaluations,
        )
        if r is None or ry.cost < r.cost:
            r, y0 = ry, y
    assert r is not None
    return r, y0


def _fitted_figures(
    table: MeasuredTable, params: DamperParams, settle_time: float, measure_cycles: int
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], dict[str, np.ndarray]]:
    """``(measured, simulated, residuals)`` of the fitted parameters over the table's voltages
    (residuals relative to each column's largest magnitude)."""
    states = simulate_sweeps([params], table.voltages, settle_time, measure_cycles)[0]
    sim = figures_of(states)
    measured = {t: table.column(t) for t in TARGETS if table.has(t)}
    residuals = {t: (sim[t] - v) / np.max(np.abs(v)) for t, v in measured.items()}
    fn_meas = table.column("normal_force")
    measured["normal_force"] = fn_meas
    sim["measured_normal_force"] = sim["normal_force"] + params.pad_force_loss
    residuals["normal_force"] = (sim["measured_normal_force"] - fn_meas) / np.max(np.abs(fn_meas))
    return measured, sim, residuals
