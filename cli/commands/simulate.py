"""``frictiongym simulate``: steady state of one constant command (Tables 2 and 3 figures)."""

from __future__ import annotations

import argparse
import json

from .options import add_scenario_arguments, scenario_from_flags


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
    r = p.add_argument_group("synthetic recording (frictiongym identify's input format)")
    r.add_argument(
        "--record",
        default=None,
        metavar="FILE.csv",
        help="write a synthetic rig recording (CSV + YAML side file) instead of the steady-state table",
    )
    r.add_argument("--duration", type=float, default=1.0, help="record length in s (default 1)")
    r.add_argument("--sample-rate", type=float, default=10_000.0, help="sampling rate in Hz (default 10000)")
    r.add_argument(
        "--command",
        dest="record_command",  # args.command is the subcommand's name (error messages)
        choices=("constant", "steps", "random"),
        default="steps",
        help="command signal (default steps)",
    )
    r.add_argument("--levels", type=float, nargs="*", default=None, help="command levels (V, or N for ideal)")
    r.add_argument("--hold", type=float, default=0.05, help="hold time of random levels in s (default 0.05)")
    r.add_argument(
        "--excitation", choices=("tone", "multisine"), default="tone", help="excitation force (default tone)"
    )
    r.add_argument(
        "--noise",
        nargs="*",
        default=None,
        metavar="COLUMN=STD",
        help="sensor noise std per column, SI (default x=5e-7 a=0.2 F_exc=0.01 F_N=0.1)",
    )
    r.add_argument(
        "--quantization", nargs="*", default=None, metavar="COLUMN=LSB", help="LSB per column, SI (default 16 bit)"
    )
    r.add_argument("--acceleration", action="store_true", help="also record the acceleration column a")
    r.add_argument("--seed", type=int, default=0, help="seed of the noise and random levels (default 0)")
    p.set_defaults(func=run)


def record(args: argparse.Namespace) -> int:
    """``simulate --record``: a synthetic recording of the scenario's physics."""
    from ...eval.recording import synthesize, true_params_dict, write_recording
    from .options import parse_key_values

    params = scenario_from_flags(args).params
    source = {"scenario_file": args.scenario} if args.scenario is not None else {"preset": args.preset or "paper"}
    noise = parse_key_values(args.noise, "--noise") if args.noise is not None else None
    quant = parse_key_values(args.quantization, "--quantization") if args.quantization is not None else None
    rec = synthesize(
        params,
        duration=args.duration,
        sample_rate=args.sample_rate,
        command=args.record_command,
        levels=args.levels,
        hold=args.hold,
        excitation=args.excitation,
        noise=noise,
        quantization=quant,
        acceleration=args.acceleration,
        seed=args.seed,
        name=str(args.record),
    )
    csv_path, side = write_recording(args.record, rec, {**source, "true_params": true_params_dict(params)})
    print(f"wrote {csv_path} ({rec.time.size} samples at {args.sample_rate:g} Hz) and {side}")
    return 0


def run(args: argparse.Namespace) -> int:
    if args.record is not None:
        return record(args)
    from ...envs.core.analytic import analytic_optimum, analytic_power_at_normal_force
    from ...envs.core.steady_state import DEFAULT_MEASURE_CYCLES, DEFAULT_SETTLE_TIME, steady_state

    scenario = scenario_from_flags(args)
    params = scenario.params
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
        "preset": scenario.preset,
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
    print(
        f"frictiongym simulate: {scenario.preset} preset, {params.friction_model}, settle {settle:g} s, {cycles} cycles"
    )
    for k, v in rows:
        print(f"  {k:<{width}}  {v:>10}")
    return 0
