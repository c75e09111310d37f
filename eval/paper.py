"""The paper's analysis regenerated: Eq. (13)-(16), the constant-voltage sweeps of Tables 2-3, and
the measured tables side by side with the simulation (``frictiongym paper``).

* :func:`analytic_curve`: P_dis against a/F (Eq. 13) with its optimum a/F = 1/sqrt 2 (Eq. 14-16)
  and the optimal normal force and voltage (Eq. 14, 24) of the scenario.
* :func:`simulated_sweep`: the steady state at the paper's nine voltages (Section 4.5), all in one
  parallel :func:`~frictiongym.envs.core.steady_state.steady_state_batch` call, with the columns of
  Tables 2 and 3 (F_N mean as the sensors read it, F_fr rms, x_rms, E_dis, P_dis, P_inj).
* :func:`compare_table`: measured against simulated per voltage, residuals as a fraction of the
  largest measured value of each column (the calibration's measure).
* Figures like Fig. 13 (P_dis against the normalized normal force, a/F = 0.707 marked) and
  Fig. 14 (x_rms and F_fr rms against it): the normal force is divided by the "estimated normal
  force which causes the blocking of motion" (Section 4.5.1.2), here the force where a straight
  line through the measured x_rms(F_N) reaches zero (:func:`blocking_normal_force`); the
  simulated points of a scenario share its measured scale, so that equal forces align.

Scenarios: Table 3 is simulated with the given parameters (the ``paper`` preset, calibrated on it);
Table 2 (preload 90 N) with the same parameters and its own actuator map (Eq. 24 fitted to its
F_N column), an out-of-sample check of the calibration.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.core.analytic import (
    analytic_optimum,
    displacement_amplitude,
    dissipated_power,
    max_dissipated_power,
    optimal_friction_parameter,
)
from ..envs.core.params import DamperParams
from ..envs.io import atomic_write_bytes, atomic_write_json, atomic_write_text
from .calibration import fit_actuator_map, simulate_sweeps
from .paper_data import MeasuredTable

#: The paper's constant voltages (V), -200 to +200 V by 50 V (Section 4.5).
PAPER_VOLTAGES = tuple(float(u) for u in range(-200, 201, 50))
#: Points with x_rms below this fraction of the largest take no part in the blocking-force line
#: (near blocking the motion is stick-slip, not the sliding regime the line extrapolates).
BLOCKING_FIT_FRACTION = 0.1
#: The line must fall by at least this fraction of the largest x_rms over the fitted points.
BLOCKING_MIN_DROP = 0.01
#: Which paper tables get their own actuator map (Table 2's preload, 90 N, is not the preset's).
REMAP_TABLES = {"2": True, "3": False}


# --------------------------------------------------------------------------- analytic
def analytic_curve(params: DamperParams, n_points: int = 201) -> dict[str, Any]:
    """P_dis(a) of Eq. (13) on a/F in [0, 1], its optimum (Eq. 14-16) and F_N,opt (Eq. 14, 24)."""
    if n_points < 2:
        raise ValueError(f"n_points must be >= 2, got {n_points!r}")
    f, w, m, k = params.amplitude, params.omega, params.mass, params.stiffness
    ratio = np.linspace(0.0, 1.0, n_points)
    p = np.array([dissipated_power(f, r * f, w, m, k) for r in ratio])
    x = np.array([displacement_amplitude(f, r * f, w, m, k) for r in ratio])
    opt = analytic_optimum(params)
    return {
        "a_over_f": ratio,
        "p_dis_w": p,
        "x_amplitude_m": x,
        "a_opt_over_f": optimal_friction_parameter(f) / f,
        "p_dis_max_w": max_dissipated_power(f, w, m, k),
        "normal_force_opt_pads_n": opt.normal_force,
        "normal_force_opt_measured_n": opt.normal_force + params.pad_force_loss,
        "voltage_opt_v": opt.command,
        "voltage_opt_unclipped_v": opt.command_unclipped,
        "voltage_opt_clipped": opt.clipped,
        "sticking_normal_force_pads_n": opt.sticking_normal_force,
    }


# --------------------------------------------------------------------------- simulation
@dataclass(frozen=True)
class SweepRow:
    """One simulated constant voltage, in the columns of Tables 2 and 3 (SI units)."""

    voltage: float  # V
    normal_force: float  # N, mean as the sensors read it (pads + pad_force_loss)
    normal_force_pads: float  # N, mean on the pads
    friction_force_rms: float  # N
    x_rms: float  # m
    energy_per_cycle: float  # J
    p_dis: float  # W
    p_inj: float  # W


def simulated_sweep(
    params: DamperParams, voltages: Sequence[float] = PAPER_VOLTAGES, settle_time: float = 0.5, measure_cycles: int = 20
) -> list[SweepRow]:
    """Steady state at each constant voltage, all in one parallel call."""
    states = simulate_sweeps([params], np.asarray(voltages, dtype=np.float64), settle_time, measure_cycles)[0]
    return [
        SweepRow(
            voltage=s.command,
            normal_force=s.normal_force_mean + params.pad_force_loss,
            normal_force_pads=s.normal_force_mean,
            friction_force_rms=s.friction_force_rms,
            x_rms=s.x_rms,
            energy_per_cycle=s.energy_per_cycle,
            p_dis=s.p_dis,
            p_inj=s.p_inj,
        )
        for s in states
    ]


def params_for_table(params: DamperParams, table: MeasuredTable, remap: bool) -> DamperParams:
    """``params`` at the table's frequency; with ``remap`` also its preload and k_e from the table's F_N (Eq. 24)."""
    p = params.replace(frequency=table.frequency)
    if remap:
        amap = fit_actuator_map(table, p)
        p = p.replace(preload=amap.offset, k_e=amap.k_e)
    return p


#: Table columns compared: (MeasuredRow field, SweepRow field, label, unit scale for printing, unit).
COMPARED = (
    ("normal_force", "normal_force", "F_N mean", 1.0, "N"),
    ("friction_force_rms", "friction_force_rms", "F_fr rms", 1.0, "N"),
    ("x_rms", "x_rms", "x_rms", 1e6, "um"),
    ("energy_per_cycle", "energy_per_cycle", "E_dis", 1e3, "mJ"),
    ("p_dis", "p_dis", "P_dis", 1.0, "W"),
    ("p_inj", "p_inj", "P_inj", 1.0, "W"),
)


def compare_table(table: MeasuredTable, sweep: Sequence[SweepRow]) -> dict[str, Any]:
    """Measured and simulated values at the table's voltages (SI), with residuals
    ``(sim - measured) / max|measured|`` for every column the table has, and the optimum voltages."""
    by_u = {r.voltage: r for r in sweep}
    missing = [u for u in table.voltages if float(u) not in by_u]
    if missing:
        raise ValueError(f"the sweep lacks the table's voltage {missing[0]:g} V")
    rows = [by_u[float(u)] for u in table.voltages]
    columns: dict[str, dict[str, list[float]]] = {}
    for mf, sf, _, _, _ in COMPARED:
        if not table.has(mf):
            continue
        meas = table.column(mf)
        sim = np.array([getattr(r, sf) for r in rows])
        columns[mf] = {
            "measured": meas.tolist(),
            "simulated": sim.tolist(),
            "residual": ((sim - meas) / np.max(np.abs(meas))).tolist(),
        }
    p_sim = np.array([r.p_dis for r in rows])
    return {
        "table": table.name,
        "voltages_v": table.voltages.tolist(),
        "columns": columns,
        "max_residual": {k: float(np.max(np.abs(v["residual"]))) for k, v in columns.items()},
        "measured_optimum_voltage_v": table.optimum_voltage,
        "simulated_optimum_voltage_v": float(table.voltages[int(np.argmax(p_sim))]),
    }


def blocking_normal_force(normal_force: np.ndarray, x_rms: np.ndarray) -> float | None:
    """Normal force (N) at which a least-squares line through x_rms(F_N) reaches zero, using the
    points with x_rms >= :data:`BLOCKING_FIT_FRACTION` of the largest; ``None`` if x_rms does not
    fall with F_N (by :data:`BLOCKING_MIN_DROP` at least): no blocking force shows in the data."""
    fn = np.asarray(normal_force, dtype=np.float64)
    x = np.asarray(x_rms, dtype=np.float64)
    keep = x >= BLOCKING_FIT_FRACTION * np.max(x)
    if np.count_nonzero(keep) < 2 or np.ptp(fn[keep]) == 0.0:
        return None
    slope, intercept = np.polyfit(fn[keep], x[keep], 1)
    if -slope * np.ptp(fn[keep]) < BLOCKING_MIN_DROP * np.max(x):
        return None
    return float(-intercept / slope)


def normalizer(normal_force: np.ndarray, x_rms: np.ndarray, params: DamperParams) -> tuple[float, str]:
    """The blocking normal force (measured-force terms, N) and how it was found: from the data
    (:func:`blocking_normal_force`) or, failing that, the harmonic-balance sticking force
    pi F/(4 mu) on the pads plus ``pad_force_loss``."""
    fb = blocking_normal_force(normal_force, x_rms)
    if fb is not None and fb > 0.0:
        return fb, "x_rms line"
    return math.pi * params.amplitude / (4.0 * params.mu_c) + params.pad_force_loss, "harmonic balance"


# --------------------------------------------------------------------------- the whole analysis
@dataclass(frozen=True)
class TableAnalysis:
    """One measured table and its simulated sweep."""

    table: MeasuredTable
    params: DamperParams
    sweep: list[SweepRow]
    comparison: dict[str, Any]
    blocking_measured: tuple[float, str]
    blocking_simulated: tuple[float, str]


def run_scenario(
    params: DamperParams, table: MeasuredTable, remap: bool, settle_time: float, measure_cycles: int
) -> TableAnalysis:
    """Simulate the nine paper voltages (and the table's) for ``table``'s scenario and compare."""
    p = params_for_table(params, table, remap)
    voltages = sorted(set(PAPER_VOLTAGES) | {float(u) for u in table.voltages})
    sweep = simulated_sweep(p, voltages, settle_time, measure_cycles)
    comp = compare_table(table, sweep)
    bm = normalizer(table.column("normal_force"), table.column("x_rms"), p)
    bs = normalizer(np.array([r.normal_force for r in sweep]), np.array([r.x_rms for r in sweep]), p)
    return TableAnalysis(table, p, sweep, comp, bm, bs)


def jsonable(obj: object) -> object:
    """Plain JSON types; non-finite floats become the strings "inf", "-inf", "nan"."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else str(v)
    return obj


def params_dict(params: DamperParams) -> dict[str, object]:
    return {k: jsonable(v) for k, v in asdict(params).items()}


def write_json(path: Path, obj: object) -> Path:
    """Atomic strict JSON (non-finite floats as strings)."""
    return atomic_write_json(path, jsonable(obj))


def write_csv(path: Path, header: Sequence[str], rows: Sequence[Sequence[object]]) -> Path:
    """Atomic CSV file."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in r])
    return atomic_write_text(path, buf.getvalue())


def save_figure(fig: object, path: Path) -> Path:
    """Atomic PNG of a matplotlib figure."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120, bbox_inches="tight", pad_inches=0.08)  # type: ignore[attr-defined]
    return atomic_write_bytes(path, buf.getvalue())


SWEEP_HEADER = ("voltage_v", "fn_mean_n", "fn_pads_mean_n", "ffr_rms_n", "x_rms_um", "e_dis_mj", "p_dis_w", "p_inj_w")


def sweep_rows(sweep: Sequence[SweepRow]) -> list[list[float]]:
    """Rows of :data:`SWEEP_HEADER` (the paper's units)."""
    return [
        [
            r.voltage,
            r.normal_force,
            r.normal_force_pads,
            r.friction_force_rms,
            r.x_rms * 1e6,
            r.energy_per_cycle * 1e3,
            r.p_dis,
            r.p_inj,
        ]
        for r in sweep
    ]


def comparison_rows(comp: dict[str, Any]) -> tuple[list[str], list[list[float]]]:
    """Header and rows of a comparison CSV: per column measured, simulated and residual (%), paper units."""
    cols = comp["columns"]
    assert isinstance(cols, dict)
    header = ["voltage_v"]
    scale = {mf: s for mf, _, _, s, _ in COMPARED}
    unit = {mf: u for mf, _, _, _, u in COMPARED}
    for mf in cols:
        header += [f"{mf}_measured_{unit[mf]}", f"{mf}_simulated_{unit[mf]}", f"{mf}_residual_percent"]
    rows = []
    for i, u in enumerate(comp["voltages_v"]):
        row = [float(u)]
        for mf, c in cols.items():
            row += [c["measured"][i] * scale[mf], c["simulated"][i] * scale[mf], 100.0 * c["residual"][i]]
        rows.append(row)
    return header, rows


def format_comparison(comp: dict[str, Any]) -> str:
    """A printable table: per voltage, measured / simulated / residual % for each column."""
    cols = comp["columns"]
    assert isinstance(cols, dict)
    labels = {mf: (lab, s, u) for mf, _, lab, s, u in COMPARED}
    head = f"{'U_N (V)':>8}" + "".join(f"  {labels[mf][0] + ' (' + labels[mf][2] + ')':>26}" for mf in cols)
    sub = f"{'':>8}" + "".join(f"  {'meas':>8} {'sim':>8} {'res%':>7} " for _ in cols)
    lines = [head, sub]
    for i, u in enumerate(comp["voltages_v"]):
        cells = []
        for mf, c in cols.items():
            s = labels[mf][1]
            cells.append(f"  {c['measured'][i] * s:8.3g} {c['simulated'][i] * s:8.3g} {100 * c['residual'][i]:+7.1f} ")
        lines.append(f"{u:8.0f}" + "".join(cells))
    mx = comp["max_residual"]
    assert isinstance(mx, dict)
    lines.append(
        "max |res| (% of largest measured): " + ", ".join(f"{labels[k][0]} {100 * v:.1f}" for k, v in mx.items())
    )
    lines.append(
        f"optimum voltage: measured {comp['measured_optimum_voltage_v']:+.0f} V, simulated {comp['simulated_optimum_voltage_v']:+.0f} V"
    )
    return "\n".join(lines)


def format_sweep(sweep: Sequence[SweepRow]) -> str:
    """The simulated sweep laid out like Tables 2 and 3."""
    lines = [
        f"{'U_N (V)':>8} {'F_N mean (N)':>13} {'F_fr rms (N)':>13} {'x_rms (um)':>11} {'E_dis (mJ)':>11} {'P_dis (W)':>10} {'P_inj (W)':>10}"
    ]
    for r in sweep:
        lines.append(
            f"{r.voltage:8.0f} {r.normal_force:13.2f} {r.friction_force_rms:13.2f} {r.x_rms * 1e6:11.1f} "
            f"{r.energy_per_cycle * 1e3:11.2f} {r.p_dis:10.3f} {r.p_inj:10.3f}"
        )
    return "\n".join(lines)


#: Series colours, one per table.
_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


def _outside_legend() -> dict[str, Any]:
    """Legend keywords: outside the axes, to the right."""
    return {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0), "borderaxespad": 0.0, "fontsize": 8, "frameon": False}


def plot_figures(curve: dict[str, Any], scenarios: Sequence[TableAnalysis], out: Path) -> list[Path]:
    """Fig. 13 (P_dis vs normalized normal force), Fig. 14 (x_rms and F_fr rms vs it) and the
    tables against the voltage, as PNG files in ``out``. Axis names are those of
    :mod:`frictiongym.eval.figures` (``F_N / F_N,block``, ``P_dis``, µm); legends sit outside the axes."""
    block = "; ".join(f"Table {sc.table.name}: {sc.blocking_measured[0]:.0f} N" for sc in scenarios)
    block_note = f"$F_\\mathrm{{N,block}}$ from the measured $x_\\mathrm{{rms}}$ line at zero ({block})"
    return [
        _plot_fig13(curve, scenarios, out, block_note),
        _plot_fig14(scenarios, out, block_note),
        _plot_tables_vs_voltage(scenarios, out),
    ]


def _plot_fig13(curve: dict[str, Any], scenarios: Sequence[TableAnalysis], out: Path, block_note: str) -> Path:
    """Fig. 13: P_dis (W) against the normal force over the blocking force, Eq. 13 beside the tables."""
    from matplotlib.figure import Figure

    from .figures import NORMALIZED_FORCE, P_DIS

    colors, legend = _COLORS, _outside_legend()
    fig = Figure(figsize=(7.6, 4.4), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(curve["a_over_f"], curve["p_dis_w"], "k-", label="Eq. 13, calibrated F, m, k")
    ax.axvline(
        float(curve["a_opt_over_f"]), color="k", ls=":", label=f"a/F = {float(curve['a_opt_over_f']):.3f}, Eq. 15"
    )
    for sc, col in zip(scenarios, colors, strict=False):
        fbm = fbs = sc.blocking_measured[0]  # one scale per scenario: points of equal F_N align
        ax.plot(
            sc.table.column("normal_force") / fbm,
            sc.table.column("p_dis"),
            "s",
            color=col,
            label=f"Table {sc.table.name} measured",
        )
        ax.plot(
            [r.normal_force / fbs for r in sc.sweep],
            [r.p_dis for r in sc.sweep],
            "-o",
            ms=3,
            color=col,
            alpha=0.7,
            label=f"Table {sc.table.name} simulated",
        )
    ax.set_xlabel(f"{NORMALIZED_FORCE} (analytic: a/F)")
    ax.set_ylabel(P_DIS)
    ax.set_title(f"Power dissipated, f = {scenarios[0].table.frequency:g} Hz (cf. Fig. 13)\n{block_note}", fontsize=9)
    ax.set_xlim(0.0, 1.2)
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    ax.legend(**legend)
    return save_figure(fig, out / "fig13_power_vs_normalized_force.png")


def _plot_fig14(scenarios: Sequence[TableAnalysis], out: Path, block_note: str) -> Path:
    """Fig. 14: x_rms (µm) and the friction force rms (N) against the normalized normal force."""
    from matplotlib.figure import Figure

    from .figures import NORMALIZED_FORCE

    colors, legend = _COLORS, _outside_legend()
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    ax, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for sc, col in zip(scenarios, colors, strict=False):
        fbm = fbs = sc.blocking_measured[0]
        n_meas = sc.table.column("normal_force") / fbm
        n_sim = np.array([r.normal_force / fbs for r in sc.sweep])
        ax.plot(n_meas, sc.table.column("x_rms") * 1e6, "s", color=col, label=f"Table {sc.table.name} measured")
        ax.plot(n_sim, [r.x_rms * 1e6 for r in sc.sweep], "-", color=col, label=f"Table {sc.table.name} simulated")
        if sc.table.has("friction_force_rms"):
            ax2.plot(
                n_meas, sc.table.column("friction_force_rms"), "s", color=col, label=f"Table {sc.table.name} measured"
            )
        ax2.plot(
            n_sim, [r.friction_force_rms for r in sc.sweep], "-", color=col, label=f"Table {sc.table.name} simulated"
        )
    ax.set_ylabel(r"$x_\mathrm{rms}$ (µm)")
    ax.set_title("(a) displacement rms", fontsize=9, loc="left")
    ax2.set_ylabel(r"$F_\mathrm{fr,rms}$ (N)")
    ax2.set_title("(b) friction force rms", fontsize=9, loc="left")
    for a in (ax, ax2):
        a.set_xlabel(NORMALIZED_FORCE)
        a.set_ylim(bottom=0.0)
        a.grid(alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()  # (a) has every series; (b) lacks Table 2's measured F_fr
    ax2.legend(handles, labels, **legend)
    fig.suptitle(f"Displacement and friction force rms (cf. Fig. 14); {block_note}", fontsize=9)
    return save_figure(fig, out / "fig14_rms_vs_normalized_force.png")


def _plot_tables_vs_voltage(scenarios: Sequence[TableAnalysis], out: Path) -> Path:
    """Tables 2 and 3 against the piezo voltage (V): P_dis and x_rms, measured and simulated."""
    from matplotlib.figure import Figure

    from .figures import P_DIS

    colors, legend = _COLORS, _outside_legend()
    fig = Figure(figsize=(10.4, 4.0), layout="constrained")
    axp, axx = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for sc, col in zip(scenarios, colors, strict=False):
        u = sc.table.voltages
        axp.plot(u, sc.table.column("p_dis"), "s", color=col, label=f"Table {sc.table.name} measured")
        axp.plot(
            [r.voltage for r in sc.sweep],
            [r.p_dis for r in sc.sweep],
            "-",
            color=col,
            label=f"Table {sc.table.name} simulated",
        )
        axx.plot(u, sc.table.column("x_rms") * 1e6, "s", color=col, label=f"Table {sc.table.name} measured")
        axx.plot(
            [r.voltage for r in sc.sweep],
            [r.x_rms * 1e6 for r in sc.sweep],
            "-",
            color=col,
            label=f"Table {sc.table.name} simulated",
        )
    for a, lab, title in (
        (axp, P_DIS, "(a) dissipated power"),
        (axx, r"$x_\mathrm{rms}$ (µm)", "(b) displacement rms"),
    ):
        a.set_xlabel(r"piezo voltage $U_\mathrm{N}$ (V)")
        a.set_ylabel(lab)
        a.set_title(title, fontsize=9, loc="left")
        a.set_ylim(bottom=0.0)
        a.grid(alpha=0.3)
    axx.legend(**legend)
    fig.suptitle("Tables 2 and 3 against the voltage: measured and simulated", fontsize=10)
    return save_figure(fig, out / "tables_vs_voltage.png")


def write_outputs(
    curve: dict[str, Any],
    scenarios: Sequence[TableAnalysis],
    out: Path,
    extra: dict[str, object],
    figures: bool = True,
) -> list[Path]:
    """Write the analytic curve, the sweeps, the comparisons (CSV), ``paper.json`` and the figures."""
    out.mkdir(parents=True, exist_ok=True)
    if not os.access(out, os.W_OK):
        raise PermissionError(f"--out {out} is not writable")
    written = [
        write_csv(
            out / "analytic_curve.csv",
            ("a_over_f", "p_dis_w", "x_amplitude_um"),
            [
                [float(a), float(p), float(x) * 1e6]
                for a, p, x in zip(curve["a_over_f"], curve["p_dis_w"], curve["x_amplitude_m"], strict=True)
            ],
        )
    ]
    summary: dict[str, Any] = {
        "analytic": {k: v for k, v in curve.items() if not isinstance(v, np.ndarray)},
        **extra,
    }
    summary["scenarios"] = []
    for sc in scenarios:
        written.append(write_csv(out / f"sweep_table{sc.table.name}.csv", SWEEP_HEADER, sweep_rows(sc.sweep)))
        header, rows = comparison_rows(sc.comparison)
        written.append(write_csv(out / f"comparison_table{sc.table.name}.csv", header, rows))
        summary["scenarios"].append(
            {
                "table": sc.table.name,
                "source": sc.table.source,
                "params": params_dict(sc.params),
                "sweep": [asdict(r) for r in sc.sweep],
                "comparison": sc.comparison,
                "blocking_normal_force_measured_n": sc.blocking_measured[0],
                "blocking_normal_force_measured_from": sc.blocking_measured[1],
                "blocking_normal_force_simulated_n": sc.blocking_simulated[0],
                "blocking_normal_force_simulated_from": sc.blocking_simulated[1],
            }
        )
    if figures:
        written += plot_figures(curve, scenarios, out)
    written.append(write_json(out / "paper.json", summary))
    return written
