"""``frictiongym simulate``: steady state of one constant command (Tables 2 and 3 figures)."""

from __future__ import annotations

import argparse
import json

from .options import add_scenario_arguments, scenario_overrides


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "simulate",
        help="run one scenario at a constant command and print its steady-state figures",
        description="Simulate the damper from rest at a constant voltage (or normal force) and print the "
        "steady-state figures of the paper's Tables 2 and 3.",
    )
    add_scenario_arguments(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--voltage", type=float, default=None, help="constant stack voltage U_N in V (paper preset; default 0)"
    )
    g.add_argument(
        "--normal-force", type=float, default=None, help="constant normal force in N (converted through Eq. 24)"
    )
    p.add_argument("--settle", type=float, default=None, help="settling time before measuring, s (default 0.5)")
    p.add_argument("--cycles", type=int, default=None, help="excitation cycles measured (default 20)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from frictiongym.envs.core import make_params
    from frictiongym.envs.core.analytic import analytic_optimum, analytic_power_at_normal_force
    from frictiongym.envs.core.steady_state import DEFAULT_MEASURE_CYCLES, DEFAULT_SETTLE_TIME, steady_state

    params = make_params(args.preset, **scenario_overrides(args))
    if args.normal_force is not None:
        command = params.command_for_normal_force(args.normal_force)
    elif args.voltage is not None:
        if params.actuator != "piezo":
            raise ValueError("--voltage applies to the paper (piezo) preset; use --normal-force with --preset ideal")
        command = args.voltage
    else:
        command = 0.0 if params.actuator == "piezo" else analytic_optimum(params).command  # clipped to the range
    if not params.u_min <= command <= params.u_max:
        raise ValueError(
            f"the command must lie in [{params.u_min:g}, {params.u_max:g}] for this preset, got {command:g}"
        )
    settle = DEFAULT_SETTLE_TIME if args.settle is None else args.settle
    cycles = DEFAULT_MEASURE_CYCLES if args.cycles is None else args.cycles
    ss = steady_state(params, command, settle, cycles)
    opt = analytic_optimum(params)
    result = {
        "preset": args.preset,
        "frequency_hz": params.frequency,
        "amplitude_n": params.amplitude,
        "friction_model": params.friction_model,
        "command": ss.command,
        "command_unit": "V" if params.actuator == "piezo" else "N",
        "normal_force_mean_n": ss.normal_force_mean,
        "friction_force_rms_n": ss.friction_force_rms,
        "x_rms_um": ss.x_rms * 1e6,
        "energy_per_cycle_mj": ss.energy_per_cycle * 1e3,
        "p_dis_w": ss.p_dis,
        "p_inj_w": ss.p_inj,
        "p_visc_w": ss.p_visc,
        "analytic_p_dis_w": analytic_power_at_normal_force(params, ss.normal_force_mean),
        "analytic_optimum_normal_force_n": opt.normal_force,
        "analytic_optimum_power_w": opt.power,
        "settle_s": settle,
        "cycles": cycles,
    }
    if args.json:
        print(json.dumps(result))
        return 0
    unit = result["command_unit"]
    rows = [
        ("f (Hz)", f"{params.frequency:g}"),
        ("F (N)", f"{params.amplitude:g}"),
        (f"U_N ({unit})" if unit == "V" else "F_N command (N)", f"{ss.command:.2f}"),
        ("F_N mean (N)", f"{ss.normal_force_mean:.2f}"),
        ("F_fr rms (N)", f"{ss.friction_force_rms:.2f}"),
        ("x_rms (um)", f"{ss.x_rms * 1e6:.2f}"),
        ("E_dis (mJ/cycle)", f"{ss.energy_per_cycle * 1e3:.3f}"),
        ("P_dis (W)", f"{ss.p_dis:.3f}"),
        ("P_inj (W)", f"{ss.p_inj:.3f}"),
        ("P_visc (W)", f"{ss.p_visc:.3f}"),
        ("P_dis harmonic balance, Eq. 13 (W)", f"{result['analytic_p_dis_w']:.3f}"),
    ]
    width = max(len(k) for k, _ in rows)
    print(f"frictiongym simulate: {args.preset} preset, {params.friction_model}, settle {settle:g} s, {cycles} cycles")
    for k, v in rows:
        print(f"  {k:<{width}}  {v:>10}")
    return 0
