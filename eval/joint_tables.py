"""Tables 2 and 3 with one parameter set: a joint steady-state fit.

One rig, re-set between the two tables: the mechanics and the contact (``mass``, ``damping``,
``mu_c`` with ``mu_s`` and ``sigma2`` at their ratios to it, ``sigma0``; ``stiffness`` at Table
1's 17.5 kN/m) are shared, and each table has its own excitation amplitude and pad-force loss
(the preload and the gain of Eq. 24 come from each table's measured normal force, by linear
least squares, :func:`~frictiongym.eval.calibration.fit_actuator_map`). The observations are the
steady-state summaries, P_dis and x_rms per voltage (and P_inj where the table has it), each
divided by its table's largest measured value; the simulated sweeps of both tables, and of every
finite-difference row of the Jacobian, run in one parallel ``steady_state_batch`` call.

Table 1's mass and damping (0.228 kg, 7.10 N s/m) can enter as a stated prior (``prior_sd``:
relative standard deviations, residuals ``(log value - log Table 1) / sd``); without one the
fit reports how far it lands from them. Intervals come from the Jacobian with the residual
variance, as in :mod:`.identification`; a leave-one-voltage-out refit per point gives the
prediction error of points the fit has not seen.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.core.params import DAMPING_N_S_PER_M, MASS_KG, STIFFNESS_N_PER_M, DamperParams
from ..envs.core.steady_state import steady_state_batch
from ..envs.io import atomic_write_text
from .calibration import FIT_MEASURE_CYCLES, FIT_SETTLE_TIME, apply_values, fit_actuator_map
from .identify_report import scenario_for
from .paper import write_json
from .paper_data import MeasuredTable

SHARED = ("mass", "damping", "mu_c", "sigma0")
PER_TABLE = ("amplitude", "pad_force_loss")
#: Parameters fitted in log coordinates (the pad-force loss in N/10, linear, >= 0).
_LOG = {"mass", "damping", "mu_c", "sigma0", "amplitude", "v_s"}
TABLE1 = {"mass": MASS_KG, "damping": DAMPING_N_S_PER_M, "stiffness": STIFFNESS_N_PER_M}
#: Table 1's mass and damping as a stated prior: relative standard deviations (the weighed mass
#: is known to about 10 %, the free-vibration damping, as a loss model, to about 20 %).
TABLE1_PRIOR_SD = {"mass": 0.10, "damping": 0.20}
#: Residual of every entry for a trial point outside the admissible parameters.
INVALID = 1.0
JAC_STEP = 1e-3


@dataclass
class JointResult:
    """The joint fit: values (SI) with 95 % intervals, residuals per table and voltage (fraction
    of the table's largest measured value), leave-one-out errors where computed."""

    values: dict[str, float]
    intervals: dict[str, tuple[float, float]]
    residuals: dict[str, dict[str, list[float]]]
    voltages: dict[str, list[float]]
    max_residual_nonneg: dict[str, float]
    max_residual_neg: dict[str, float]
    cost: float
    converged: bool
    message: str
    wall_s: float
    n_obs: int
    loo: dict[str, Any] = field(default_factory=dict)
    best_voltage: dict[str, tuple[float, float]] = field(default_factory=dict)
    prior_sd: dict[str, float] = field(default_factory=dict)


class _Joint:
    def __init__(
        self,
        tables: Sequence[MeasuredTable],
        base: DamperParams,
        shared: Sequence[str],
        per_table: Sequence[str],
        targets: Sequence[str],
        prior_sd: Mapping[str, float] | None,
        exclude: set[tuple[int, int]],
    ):
        self.tables = list(tables)
        self.bases = []
        for t in self.tables:
            p = base.replace(frequency=t.frequency)
            amap = fit_actuator_map(t, p)
            self.bases.append(p.replace(preload=amap.offset, k_e=amap.k_e, stiffness=TABLE1["stiffness"]))
        self.shared = tuple(shared)
        self.per_table = tuple(per_table)
        self.names = list(self.shared) + [f"{n}@{t.name}" for t in self.tables for n in self.per_table]
        self.targets = [tg for tg in targets if all(t.has(tg) for t in self.tables) or tg != "p_inj"]
        self.prior_sd = dict(prior_sd or {})
        self.exclude = exclude
        self.n_calls = 0

    def values(self, q: np.ndarray) -> dict[str, float]:
        out = {}
        for i, n in enumerate(self.names):
            key = n.split("@")[0]
            out[n] = math.exp(min(max(q[i], -700.0), 700.0)) if key in _LOG else 10.0 * q[i]
        return out

    def coords(self, vals: Mapping[str, float]) -> np.ndarray:
        return np.array([math.log(vals[n]) if n.split("@")[0] in _LOG else vals[n] / 10.0 for n in self.names])

    def params_of(self, vals: Mapping[str, float]) -> list[DamperParams | None]:
        out: list[DamperParams | None] = []
        for t, b in zip(self.tables, self.bases, strict=True):
            v = {n: vals[n] for n in self.shared}
            v.update({n: vals[f"{n}@{t.name}"] for n in self.per_table})
            try:
                out.append(apply_values(b, v))
            except ValueError:
                out.append(None)
        return out

    def simulate(self, qs: Sequence[np.ndarray]) -> list[list[dict[str, np.ndarray] | None]]:
        """Figures per (point, table): one steady_state_batch call for all points and voltages."""
        flat_p, flat_u, where = [], [], []
        plist = [self.params_of(self.values(q)) for q in qs]
        for k, ps in enumerate(plist):
            for ti, p in enumerate(ps):
                if p is None:
                    continue
                for u in self.tables[ti].voltages:
                    flat_p.append(p)
                    flat_u.append(u)
                    where.append((k, ti))
        states = steady_state_batch(flat_p, flat_u, FIT_SETTLE_TIME, FIT_MEASURE_CYCLES) if flat_p else []
        self.n_calls += 1
        out: list[list[dict[str, np.ndarray] | None]] = [[None] * len(self.tables) for _ in qs]
        acc: dict[tuple[int, int], list[Any]] = {}
        for (k, ti), s in zip(where, states, strict=True):
            acc.setdefault((k, ti), []).append(s)
        for (k, ti), ss in acc.items():
            out[k][ti] = {
                "p_dis": np.array([s.p_dis for s in ss]),
                "x_rms": np.array([s.x_rms for s in ss]),
                "p_inj": np.array([s.p_inj for s in ss]),
            }
        return out

    def residual_of(self, figs: list[dict[str, np.ndarray] | None], vals: Mapping[str, float]) -> np.ndarray:
        parts = []
        for ti, t in enumerate(self.tables):
            keep = np.array([(ti, i) not in self.exclude for i in range(len(t))])
            for tg in self.targets:
                if not t.has(tg):
                    continue
                meas = t.column(tg)
                f = figs[ti]
                r = np.full(len(t), INVALID) if f is None else (f[tg] - meas) / np.max(np.abs(meas))
                parts.append(r[keep])
        for n, sd in self.prior_sd.items():
            parts.append(np.array([(math.log(vals[n]) - math.log(TABLE1[n])) / sd]))
        return np.concatenate(parts)

    def residuals(self, q: np.ndarray) -> np.ndarray:
        return self.residual_of(self.simulate([q])[0], self.values(q))

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        qs = [q] + [q + JAC_STEP * np.eye(q.size)[i] for i in range(q.size)]
        figs = self.simulate(qs)
        r0 = self.residual_of(figs[0], self.values(q))
        cols = [(self.residual_of(figs[i + 1], self.values(qs[i + 1])) - r0) / JAC_STEP for i in range(q.size)]
        return np.column_stack(cols)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.array([-np.inf if n.split("@")[0] in _LOG else 0.0 for n in self.names])
        hi = np.full(len(self.names), np.inf)
        return lo, hi


def _start(
    tables: Sequence[MeasuredTable], base: DamperParams, shared: Sequence[str], per_table: Sequence[str]
) -> dict[str, float]:
    vals = {n: float(getattr(base, n)) for n in shared}
    for t in tables:
        for n in per_table:
            vals[f"{n}@{t.name}"] = float(getattr(base, n))
    return vals


def joint_fit(
    tables: Sequence[MeasuredTable],
    base: DamperParams,
    shared: Sequence[str] = SHARED,
    per_table: Sequence[str] = PER_TABLE,
    targets: Sequence[str] = ("p_dis", "x_rms", "p_inj"),
    prior_sd: Mapping[str, float] | None = None,
    start: Mapping[str, float] | None = None,
    max_nfev: int = 40,
    exclude: Sequence[tuple[int, int]] = (),
    leave_one_out: bool = False,
) -> JointResult:
    """Fit ``tables`` jointly (module docstring). ``exclude``: (table index, row index) pairs left
    out; ``leave_one_out``: refit without each point in turn and report its prediction error."""
    from scipy.optimize import least_squares

    t0 = time.perf_counter()
    prob = _Joint(tables, base, shared, per_table, targets, prior_sd, set(exclude))
    vals0 = _start(tables, base, shared, per_table)
    if start:
        vals0.update(start)
    lo, hi = prob.bounds()
    res = least_squares(
        prob.residuals, prob.coords(vals0), jac=prob.jacobian, bounds=(lo, hi), method="trf", max_nfev=max_nfev
    )
    q = res.x
    r = res.fun
    vals = prob.values(q)
    intervals = _intervals(prob, q, r)
    full = _Joint(tables, base, shared, per_table, targets, None, set())
    figs = full.simulate([q])[0]
    residuals, voltages, mx_pos, mx_neg, best = _table_residuals(tables, figs)
    out = JointResult(
        values=vals,
        intervals=intervals,
        residuals=residuals,
        voltages=voltages,
        max_residual_nonneg=mx_pos,
        max_residual_neg=mx_neg,
        cost=float(r @ r),
        converged=bool(res.status > 0),
        message=str(res.message),
        wall_s=0.0,
        n_obs=int(r.size),
        best_voltage=best,
        prior_sd=dict(prior_sd or {}),
    )
    if leave_one_out:
        out.loo = _leave_one_out(tables, base, shared, per_table, targets, prior_sd, vals, max_nfev)
    out.wall_s = time.perf_counter() - t0
    return out


def _intervals(prob: _Joint, q: np.ndarray, r: np.ndarray) -> dict[str, tuple[float, float]]:
    """95 % intervals of every fitted value (SI) from the Jacobian at ``q`` and the residuals
    ``r`` (Student t, singular directions dropped)."""
    from scipy.stats import t as student_t

    jac = prob.jacobian(q)
    dof = max(1, r.size - q.size)
    s2 = float(r @ r) / dof
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    keep = sv > sv[0] * 1e-12
    cov = s2 * (vt.T * np.where(keep, 1.0 / np.where(keep, sv, 1.0) ** 2, 0.0)) @ vt
    z = float(student_t.ppf(0.975, dof))
    intervals = {}
    for i, n in enumerate(prob.names):
        se = math.sqrt(max(cov[i, i], 0.0))
        if n.split("@")[0] in _LOG:
            intervals[n] = (math.exp(min(q[i] - z * se, 700.0)), math.exp(min(q[i] + z * se, 700.0)))
        else:
            intervals[n] = (10.0 * (q[i] - z * se), 10.0 * (q[i] + z * se))
    return intervals


def _table_residuals(
    tables: Sequence[MeasuredTable], figs: Sequence[Any]
) -> tuple[
    dict[str, dict[str, list[float]]],
    dict[str, list[float]],
    dict[str, float],
    dict[str, float],
    dict[str, tuple[float, float]],
]:
    """Per table: the residuals (fraction of the column's peak), the voltages (V), the largest
    residual at U_N >= 0 and < 0, and the (simulated, measured) best voltage (V)."""
    residuals: dict[str, dict[str, list[float]]] = {}
    voltages: dict[str, list[float]] = {}
    mx_pos: dict[str, float] = {}
    mx_neg: dict[str, float] = {}
    best: dict[str, tuple[float, float]] = {}
    for ti, t in enumerate(tables):
        u = t.voltages
        voltages[t.name] = u.tolist()
        residuals[t.name] = {}
        f = figs[ti]
        for tg in ("p_dis", "x_rms", "p_inj"):
            if not t.has(tg) or f is None:
                continue
            rr = (f[tg] - t.column(tg)) / np.max(np.abs(t.column(tg)))
            residuals[t.name][tg] = rr.tolist()
            if tg in ("p_dis", "x_rms"):
                mx_pos[f"{t.name}:{tg}"] = float(np.max(np.abs(rr[u >= 0])))
                if np.any(u < 0):
                    mx_neg[f"{t.name}:{tg}"] = float(np.max(np.abs(rr[u < 0])))
        if f is not None:
            best[t.name] = (float(u[int(np.argmax(f["p_dis"]))]), t.optimum_voltage)
    return residuals, voltages, mx_pos, mx_neg, best


def _leave_one_out(
    tables: Sequence[MeasuredTable],
    base: DamperParams,
    shared: Sequence[str],
    per_table: Sequence[str],
    targets: Sequence[str],
    prior_sd: Mapping[str, float] | None,
    vals: dict[str, float],
    max_nfev: int,
) -> dict[str, Any]:
    """Refit without each point in turn (from ``vals``, a third of the budget): each point's
    prediction error, their largest magnitude and rms at U_N >= 0."""
    errs: list[dict[str, Any]] = []
    for ti, t in enumerate(tables):
        for i in range(len(t)):
            sub = joint_fit(tables, base, shared, per_table, targets, prior_sd, vals, max(5, max_nfev // 3), [(ti, i)])
            rr: dict[str, float] = {
                tg: sub.residuals[t.name][tg][i] for tg in ("p_dis", "x_rms") if tg in sub.residuals[t.name]
            }
            errs.append({"table": t.name, "voltage": float(t.voltages[i]), **rr})
    return {
        "points": errs,
        "max_abs_nonneg": {
            tg: float(max(abs(e[tg]) for e in errs if e["voltage"] >= 0 and tg in e)) for tg in ("p_dis", "x_rms")
        },
        "rms_nonneg": {
            tg: float(np.sqrt(np.mean([e[tg] ** 2 for e in errs if e["voltage"] >= 0 and tg in e])))
            for tg in ("p_dis", "x_rms")
        },
    }


def format_joint(res: JointResult) -> str:
    """The residual table per voltage (% of each table's peak; the leave-one-voltage-out
    prediction errors beside them where computed), the fitted values and the best voltages."""
    prior = f"; Table 1 prior (relative sd) {res.prior_sd}" if res.prior_sd else ""
    lines = [
        "joint fit of " + " + ".join(res.voltages) + f": cost {res.cost:.4g}, {res.n_obs} residuals, "
        f"{'converged' if res.converged else 'NOT CONVERGED'} ({res.message}), wall {res.wall_s:.0f} s{prior}",
        "  fitted values (SI) and 95 % intervals (Jacobian, Student t):",
    ]
    for name, (lo, hi) in res.intervals.items():
        lines.append(f"  {name:28s} {res.values[name]:12.5g}  [{lo:.5g}, {hi:.5g}]")
    for n, v in TABLE1.items():
        fit = f"{res.values[n]:.4g}" if n in res.values else "not fitted"
        lines.append(f"  Table 1 {n}: {v:.4g}, the fit: {fit}")
    loo = {(e["table"], e["voltage"]): e for e in res.loo.get("points", [])}
    for t, u in res.voltages.items():
        head = "U_N V: P_dis / x_rms" + ("; left out: P_dis / x_rms" if loo else "")
        lines.append(f"  table {t}: residual % of peak ({head})")
        for i, v in enumerate(u):
            pd = res.residuals[t].get("p_dis", [math.nan] * len(u))[i] * 100
            xr = res.residuals[t].get("x_rms", [math.nan] * len(u))[i] * 100
            row = f"    {v:+7.0f}  {pd:+6.1f}  {xr:+6.1f}"
            if (t, float(v)) in loo:
                e = loo[(t, float(v))]
                row += f"   {100 * e.get('p_dis', math.nan):+6.1f}  {100 * e.get('x_rms', math.nan):+6.1f}"
            lines.append(row)
        if t in res.best_voltage:
            sim, meas = res.best_voltage[t]
            lines.append(f"    best voltage: simulated {sim:+.0f} V, measured {meas:+.0f} V")
    lines.append(
        "  largest |residual| at U_N >= 0: "
        + ", ".join(f"{k} {100 * v:.1f} %" for k, v in res.max_residual_nonneg.items())
    )
    if res.loo:
        lines.append(
            "  leave one voltage out, at U_N >= 0: largest "
            + ", ".join(f"{k} {100 * v:.1f} %" for k, v in res.loo["max_abs_nonneg"].items())
            + "; rms "
            + ", ".join(f"{k} {100 * v:.1f} %" for k, v in res.loo["rms_nonneg"].items())
        )
    return "\n".join(lines)


def table_physics(res: JointResult, tables: Sequence[MeasuredTable], base: DamperParams) -> list[DamperParams]:
    """The fitted physics of each table (its actuator map, amplitude and pad-force loss, the
    shared rig): what each table's scenario runs."""
    shared = [n for n in res.values if "@" not in n]
    per_table = list(dict.fromkeys(n.split("@")[0] for n in res.values if "@" in n))
    out = _Joint(tables, base, shared, per_table, ("p_dis",), None, set()).params_of(res.values)
    for t, p in zip(tables, out, strict=True):
        if p is None:
            raise ValueError(f"the joint fit's values for table {t.name} are not admissible DamperParams")
    return [p for p in out if p is not None]


def write_joint(
    res: JointResult, tables: Sequence[MeasuredTable], base: DamperParams, out: Path, command: str
) -> list[Path]:
    """``out/scenario_table<NAME>.yml`` per table (the scenario of that table's operating point
    with the joint fit's values, their intervals, the residuals and the leave-one-out errors as
    comments; ``--scenario FILE`` of train, eval, compare and optimum), ``out/report.txt``
    (:func:`format_joint`) and ``out/joint.json`` (the result as data)."""
    import yaml

    out.mkdir(parents=True, exist_ok=True)
    report = format_joint(res)
    written = []
    for t, p in zip(tables, table_physics(res, tables, base), strict=True):
        sc = scenario_for(p, t.frequency, p.amplitude, f"joint-table{t.name}")
        head = [
            f"# Scenario of table {t.name} ({t.frequency:g} Hz) from the joint steady-state fit of tables "
            + " + ".join(x.name for x in tables)
            + " (frictiongym.eval.joint_tables.joint_fit): one rig, per table only the amplitude and the "
            "pad-force loss, Eq. 24 from the table's normal force.",
            f"# command: {command}",
            *[f"# {line}" for line in report.splitlines()],
        ]
        path = out / f"scenario_table{t.name}.yml"
        atomic_write_text(path, "\n".join(head) + "\n" + yaml.safe_dump(sc.to_dict(), sort_keys=False))
        written.append(path)
    atomic_write_text(out / "report.txt", report + "\n")
    written.append(out / "report.txt")
    written.append(write_json(out / "joint.json", {"command": command, **dataclasses.asdict(res)}))
    return written
