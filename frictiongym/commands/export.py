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
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from frictiongym.agents.export.write import export_run

    paths = export_run(
        args.run, args.format, args.out, name=args.name, safe_command=args.safe_command, vecnormalize=args.vecnormalize
    )
    for path in paths:
        print(path)
    return 0
