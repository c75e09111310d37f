"""``frictiongym export``: a trained policy as a NumPy, C99 or ONNX controller for the rig."""

from __future__ import annotations

import argparse

FORMATS = ("numpy", "c", "onnx")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export",
        help="export a trained policy (readings in SI units to the command) as NumPy, C99 or ONNX",
        description="Write the deterministic policy of a run, with everything between the rig's readings and the "
        "actuator command (observation scaling, the run's normalization statistics, the frame stack, the network, "
        "the action clipping, the map to volts or newtons, saturation, a safe command for NaN readings), as one "
        "artefact carrying its provenance. See docs/deploying.md.",
        epilog="Formats: numpy (policy.npz + policy_runner.py, loads without torch), c (NAME.h + NAME.c, C99, no "
        "allocation, libm only, float32 with -DNAME_FLOAT32), onnx (policy.onnx float32 + policy_float64.onnx, "
        "opset 17; the onnx extra: pip install 'frictiongym[export]'). Exported: the MlpPolicy actors of PPO, A2C, SAC, "
        "TD3/DDPG and RecurrentPPO (one-layer LSTM), with or without frame_stack; anything else is refused naming "
        "what is unsupported.",
    )
    p.add_argument(
        "run", metavar="RUN", help="a run folder of frictiongym train or rl-zoo3 (pretrained:NAME: none exist yet)"
    )
    p.add_argument("--format", required=True, choices=FORMATS, help="the artefact's format")
    p.add_argument("--out", required=True, metavar="DIR", help="folder to write the artefact into (created)")
    p.add_argument("--name", default="fg_policy", help="C name of the export (files NAME.h/.c, functions NAME_*)")
    p.add_argument(
        "--safe-command",
        type=float,
        default=None,
        metavar="U",
        help="command of a faulty step (NaN or infinite reading), V or N (default: the middle of the command range)",
    )
    p.add_argument(
        "--vecnormalize", default=None, metavar="PATH", help="the run's VecNormalize statistics (if not found)"
    )
    p.add_argument(
        "--check",
        action="store_true",
        help="then run the artefact (C compiled with the system compiler, NumPy, or onnxruntime) and the SB3 policy "
        "in closed loop from the same seeds and print both P_dis; exit 1 if they differ by more than 0.1 %%",
    )
    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="scenario file (YAML/JSON) of the check (default: the run's own scenario)",
    )
    p.add_argument("--seeds", type=int, default=4, metavar="N", help="episodes of the check (default 4)")
    p.add_argument("--duration", type=float, default=0.5, help="episode length of the check, s (default 0.5)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ...agents.export.source import load_run, spec_of_run
    from ...agents.export.write import write_format

    if args.seeds < 1:
        raise ValueError(f"--seeds must be >= 1, got {args.seeds}")
    loaded = load_run(args.run, args.vecnormalize)
    spec = spec_of_run(loaded, safe_command=args.safe_command)
    for path in write_format(spec, args.format, args.out, name=args.name):
        print(path)
    if not args.check:
        return 0
    from ...agents.export.check import check_artefact
    from ...envs.scenario import Scenario

    scenario = Scenario.from_file(args.scenario) if args.scenario else None
    seeds = list(range(1, args.seeds + 1))
    result = check_artefact(
        args.format, args.out, loaded, spec, scenario, seeds, args.duration, min(0.1, args.duration / 5), args.name
    )
    ok = abs(result.ratio - 1.0) <= 1e-3
    print(
        f"closed loop, {len(seeds)} episodes of {args.duration:g} s: P_dis SB3 {result.p_dis_sb3.mean():.6g} W, "
        f"{args.format} {result.p_dis_exported.mean():.6g} W, ratio {result.ratio:.6f} "
        f"({'within' if ok else 'NOT within'} 0.1 %)"
    )
    return 0 if ok else 1
