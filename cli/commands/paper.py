"""``frictiongym paper`` (the paper's analysis regenerated) and ``frictiongym calibrate`` (the model
fitted to a measured constant-voltage table)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

from .options import figures_possible, param_flag, parse_key_values, preset_physics

if TYPE_CHECKING:  # pragma: no cover
    from ...eval.calibration import CalibrationResult

#: ``--quick``: a smoke-test budget (s settled, cycles measured, simulator-in-the-loop evaluations).
QUICK_SETTLE_S = 0.1
QUICK_CYCLES = 3
QUICK_EVALUATIONS = 2
#: ``frictiongym.eval.calibration.DEFAULT_FIT``, spelled out so that ``--help`` imports no SciPy.
DEFAULT_FIT_NAMES = ("amplitude", "mu_c", "pad_force_loss", "sigma0", "damping", "mass")


def _add_budget(p: argparse.ArgumentParser) -> None:
    p.add_argument("--settle", type=float, default=None, help="settling time before measuring, s (default 0.5)")
    p.add_argument("--cycles", type=int, default=None, help="excitation cycles measured (default 20)")
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"tiny budget for a smoke test ({QUICK_SETTLE_S:g} s settle, {QUICK_CYCLES} cycles)",
    )
    p.add_argument(
        "--param",
        nargs="*",
        default=None,
        metavar="KEY=VALUE",
        help="DamperParams overrides, e.g. amplitude=60 (paper: on the calibrated preset; calibrate and "
        "paper --calibrate: on the uncalibrated device DamperParams())",
    )


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "paper",
        help="regenerate the paper's analysis: Eq. 13-16, Tables 2-3 simulated and compared, Fig. 13-14",
        description="Regenerate the paper's analysis with the (calibrated) paper preset: the analytic P_dis(a) "
        "curve and its optimum a/F = 0.707 (Eq. 13-16), the simulated constant-voltage sweep at -200..+200 V "
        "laid out like Tables 2 and 3, the measured tables side by side with the simulation, and figures like "
        "Fig. 13 and 14. Writes CSV, JSON and PNG files into --out.",
    )
    p.add_argument("--out", default="runs/paper", help="output folder (default runs/paper)")
    p.add_argument(
        "--calibrate", action="store_true", help="calibrate against Table 3 first and use the fitted parameters"
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    _add_budget(p)
    p.set_defaults(func=run_paper)

    c = sub.add_parser(
        "calibrate",
        help="fit the model's unknowns to a measured constant-voltage table by least squares",
        description="Fit excitation amplitude, friction level, pad-force loss, contact stiffness, damping and "
        "mass (choose with --fit) to a measured table by least squares with the simulator inside, "
        "after fitting the actuator map (Eq. 24) to the table's normal forces. Reports the residuals per voltage "
        "as % of the largest measured value. A table CSV has the columns voltage_v, fn_mean_n, x_rms_um, "
        "p_dis_w (required) and frequency_hz, p_inj_w, ffr_rms_n, e_dis_mj, fnr_mean_n, fnl_mean_n (optional); "
        "'# frequency_hz: F' may replace the frequency column.",
    )
    c.add_argument("--table", default="paper:3", help="paper:3 (default), paper:2 or a CSV file")
    c.add_argument(
        "--fit",
        default=None,
        help=f"comma-separated parameters to fit (default: {','.join(DEFAULT_FIT_NAMES)}; "
        "without damping if the table has no p_inj_w); also v_s, stiction_ratio",
    )
    c.add_argument(
        "--targets",
        default=None,
        help="comma-separated fitted quantities among p_dis,x_rms,p_inj,"
        "friction_force_rms (default: p_dis,x_rms and p_inj where the table has it)",
    )
    c.add_argument("--max-evaluations", type=int, default=None, help="simulator-in-the-loop iterations (default 40)")
    c.add_argument(
        "--joint",
        nargs="*",
        default=None,
        metavar="TABLE",
        help="fit these tables jointly with one rig (default with no TABLE: paper:2 paper:3): shared mass, "
        "damping, mu_c, sigma0, per table the amplitude and the pad-force loss; writes "
        "scenario_table<NAME>.yml per table, report.txt and joint.json to --out (docs/identification.md)",
    )
    c.add_argument(
        "--prior",
        nargs="*",
        default=None,
        metavar="KEY=SD",
        help="with --joint: Table 1's mass and/or damping as a prior of relative sd SD (--prior alone: "
        "mass=0.1 damping=0.2)",
    )
    c.add_argument("--loo", action="store_true", help="with --joint: also the leave-one-voltage-out prediction errors")
    c.add_argument("--out", default="runs/calibrate", help="output folder (default runs/calibrate)")
    c.add_argument("--json", action="store_true", help="print the result as one JSON object")
    _add_budget(c)
    c.set_defaults(func=run_calibrate)


def _budget(args: argparse.Namespace) -> tuple[float, int]:
    from ...envs.core.steady_state import DEFAULT_MEASURE_CYCLES, DEFAULT_SETTLE_TIME

    settle = args.settle if args.settle is not None else (QUICK_SETTLE_S if args.quick else DEFAULT_SETTLE_TIME)
    cycles = args.cycles if args.cycles is not None else (QUICK_CYCLES if args.quick else DEFAULT_MEASURE_CYCLES)
    if not settle >= 0.0:
        raise ValueError(f"--settle must lie in [0, inf) s, got {settle!r}")
    if cycles < 1:
        raise ValueError(f"--cycles must be >= 1, got {cycles!r}")
    return settle, cycles


def _calibrate(args: argparse.Namespace, table_spec: str, settle: float, cycles: int) -> CalibrationResult:
    from ...envs.core.params import DamperParams
    from ...eval.calibration import calibrate, parse_fit
    from ...eval.paper_data import load_table

    table = load_table(table_spec)
    # the uncalibrated device (DamperParams' defaults, not a preset) at the table's frequency
    base = DamperParams(frequency=table.frequency, **param_flag(args.param))
    fit = None if getattr(args, "fit", None) is None else parse_fit(args.fit)
    targets = (
        None
        if getattr(args, "targets", None) is None
        else tuple(t.strip() for t in args.targets.split(",") if t.strip())
    )
    max_eval = getattr(args, "max_evaluations", None)
    if max_eval is None:
        max_eval = QUICK_EVALUATIONS if args.quick else 40
    return calibrate(
        table, base, fit=fit, targets=targets, settle_time=settle, measure_cycles=cycles, max_evaluations=max_eval
    )


def format_calibration(res: CalibrationResult) -> str:
    """Printable summary of a :class:`~frictiongym.eval.calibration.CalibrationResult`."""
    from ...eval.calibration import FIT_PARAMETERS

    lines = [
        f"calibration against table {res.table.name} ({res.table.frequency:g} Hz, {len(res.table)} voltages): "
        f"{res.n_evaluations} sweeps in {res.wall_time:.1f} s; {res.message}"
    ]
    a = res.actuator
    lines.append(f"  actuator map (Eq. 24): F0 = {a.offset:.3f} N, {a.gain:.5f} N/V, k_e = {a.k_e:.4g} N/m")
    for n, v in res.values.items():
        lines.append(f"  {n:<15} = {v:.5g} {FIT_PARAMETERS[n].unit:<6} (start {res.start.get(n, float('nan')):.4g})")
    keys = list(res.residuals)
    lines.append("  residuals, % of the largest measured value (* = fitted):")
    lines.append(f"  {'U_N (V)':>8}" + "".join(f" {k + ('*' if k in res.targets else ''):>19}" for k in keys))
    for i, u in enumerate(res.table.voltages):
        lines.append(f"  {u:8.0f}" + "".join(f" {100 * res.residuals[k][i]:+19.1f}" for k in keys))
    lines.append(f"  {'max':>8}" + "".join(f" {100 * res.max_residual(k):19.1f}" for k in keys))
    lines.append(
        f"  optimum voltage: measured {res.measured_optimum_voltage:+.0f} V, simulated "
        f"{res.simulated_optimum_voltage:+.0f} V ({'matches' if res.optimum_matches else 'differs'})"
    )
    return "\n".join(lines)


def run_calibrate(args: argparse.Namespace) -> int:
    from ...eval.paper import jsonable, write_csv, write_json

    if args.joint is not None:
        return run_joint(args)
    if args.prior is not None or args.loo:
        raise ValueError("--prior and --loo belong to --joint")
    settle, cycles = _budget(args)
    res = _calibrate(args, args.table, settle, cycles)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary = res.as_dict()
    write_json(out / "calibration.json", summary)
    keys = list(res.residuals)
    header = ["voltage_v"] + [f"{k}_{w}" for k in keys for w in ("measured", "simulated", "residual_percent")]
    sim = dict(res.simulated)
    sim["normal_force"] = sim["measured_normal_force"]
    rows = [
        [float(u)]
        + [x for k in keys for x in (float(res.measured[k][i]), float(sim[k][i]), float(100 * res.residuals[k][i]))]
        for i, u in enumerate(res.table.voltages)
    ]
    write_csv(out / "calibration_residuals.csv", header, rows)
    plotted = figures_possible("calibrate")
    if plotted:
        _plot_calibration(res, out / "calibration.png")
    if args.json:
        print(json.dumps(jsonable(summary), allow_nan=False))
    else:
        print(format_calibration(res))
        print(f"wrote calibration.json, calibration_residuals.csv{', calibration.png' if plotted else ''} to {out}")
    return 0


def _joint_prior(items: list[str] | None) -> dict[str, float] | None:
    """``--prior KEY=SD ...``: Table 1's mass and damping as a prior (relative sd in (0, 10])."""
    from ...eval.joint_tables import TABLE1_PRIOR_SD

    if items is None:
        return None
    prior = parse_key_values(items, "--prior") if items else dict(TABLE1_PRIOR_SD)
    for k, v in prior.items():
        if k not in TABLE1_PRIOR_SD or isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v <= 10:
            raise ValueError(f"--prior {k}={v!r}: give mass=SD and/or damping=SD with SD in (0, 10] (relative)")
    return {k: float(v) for k, v in prior.items()}


def run_joint(args: argparse.Namespace) -> int:
    """``calibrate --joint``: one parameter set for several constant-voltage tables."""
    import shlex
    import sys

    from ...eval.joint_tables import format_joint, joint_fit, write_joint
    from ...eval.paper_data import load_table

    specs = args.joint or ["paper:2", "paper:3"]
    if len(specs) < 2:
        raise ValueError(f"--joint needs two or more tables, got {specs}")
    tables = [load_table(t) for t in specs]
    base = preset_physics("paper", args.param)
    max_eval = args.max_evaluations if args.max_evaluations is not None else (QUICK_EVALUATIONS if args.quick else 60)
    if not 1 <= max_eval <= 10_000:
        raise ValueError(f"--max-evaluations must lie in [1, 10000], got {max_eval}")
    res = joint_fit(tables, base, prior_sd=_joint_prior(args.prior), max_nfev=max_eval, leave_one_out=args.loo)
    command = "frictiongym " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else "calibrate --joint"
    written = write_joint(res, tables, base, Path(args.out), command)
    if args.json:
        print(json.dumps(json.loads(written[-1].read_text()), allow_nan=False))
    else:
        print(format_joint(res))
        print(f"wrote {', '.join(p.name for p in written)} to {args.out}")
    return 0 if res.converged else 1


def _plot_calibration(res: CalibrationResult, path: Path) -> None:
    """P_dis and x_rms against U_N: the table and the calibrated model."""
    import numpy as np
    from matplotlib.figure import Figure

    from ...eval.paper import save_figure

    u = res.table.voltages
    fig = Figure(figsize=(9.6, 4.0), layout="constrained")
    for j, (key, scale, label) in enumerate(
        (("p_dis", 1.0, r"$P_\mathrm{dis}$ (W)"), ("x_rms", 1e6, r"$x_\mathrm{rms}$ (µm)"))
    ):
        ax = fig.add_subplot(1, 2, j + 1)
        ax.plot(u, np.asarray(res.measured[key]) * scale, "s", label=f"table {res.table.name}")
        ax.plot(u, np.asarray(res.simulated[key]) * scale, "-o", ms=3, label="calibrated model")
        ax.set_xlabel(r"piezo voltage $U_\mathrm{N}$ (V)")
        ax.set_ylabel(label)
        ax.set_title(f"({'ab'[j]}) {'dissipated power' if j == 0 else 'displacement rms'}", fontsize=9, loc="left")
        ax.set_ylim(bottom=0.0)
        ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8, frameon=False)
    fig.suptitle(f"Calibration against table {res.table.name}", fontsize=10)
    save_figure(fig, path)


def run_paper(args: argparse.Namespace) -> int:
    from ...eval.paper import (
        REMAP_TABLES,
        analytic_curve,
        format_comparison,
        format_sweep,
        params_dict,
        run_scenario,
        write_outputs,
    )
    from ...eval.paper_data import paper_table

    t0 = time.perf_counter()
    settle, cycles = _budget(args)
    extra: dict[str, object] = {"settle_s": settle, "cycles": cycles}
    if args.calibrate:
        res = _calibrate(args, "paper:3", settle, cycles)
        print(format_calibration(res))
        params = res.params
        extra["calibration"] = res.as_dict()
    else:
        params = preset_physics("paper", args.param)
    extra["params"] = params_dict(params)
    curve = analytic_curve(params)
    print(
        f"frictiongym paper: {'calibrated now' if args.calibrate else 'paper preset'}, F = {params.amplitude:g} N, "
        f"f = {params.frequency:g} Hz, settle {settle:g} s, {cycles} cycles"
    )
    print(
        f"Eq. (13)-(16): optimum a/F = {curve['a_opt_over_f']:.3f}, P_dis,max = {curve['p_dis_max_w']:.3f} W; "
        f"F_N,opt = {curve['normal_force_opt_pads_n']:.2f} N on the pads ({curve['normal_force_opt_measured_n']:.2f} N "
        f"measured), U_N = {curve['voltage_opt_unclipped_v']:+.1f} V{' (clipped)' if curve['voltage_opt_clipped'] else ''}"
    )
    scenarios = []
    for name in ("3", "2"):
        sc = run_scenario(params, paper_table(int(name)), REMAP_TABLES[name], settle, cycles)
        scenarios.append(sc)
        print(
            f"\nSimulated sweep, scenario of Table {name} (preload {sc.table.preload:g} N, F0 = {sc.params.preload:.2f} N):"
        )
        print(format_sweep(sc.sweep))
        print(f"Table {name} measured vs simulated:")
        print(format_comparison(sc.comparison))
    out = Path(args.out)
    written = write_outputs(curve, scenarios, out, extra, figures=figures_possible("paper", not args.no_figures))
    print(
        f"\nwrote {len(written)} files to {out} in {time.perf_counter() - t0:.1f} s: {', '.join(p.name for p in written)}"
    )
    return 0
