"""``frictiongym identify``: from a rig's recordings to a scenario, with intervals."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .options import parse_key_values

if TYPE_CHECKING:  # pragma: no cover
    from ...envs.core.params import DamperParams
    from ...envs.scenario import Scenario
    from ...eval.identification import IdentificationResult
    from ...eval.recording import Recording


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "identify",
        help="fit the damper model to measured time series and write a scenario with intervals",
        description="Identify m, k, c, the actuator map (Eq. 24) and the LuGre parameters from recordings "
        "(CSV or NPY: time, x and/or a, F_exc, U_N and/or F_N; see docs/identification.md) by output-error "
        "least squares on the batched kernel. Writes DIR/scenario.yml (for --scenario of train, eval, compare, "
        "optimum), DIR/identification.json, DIR/report.txt and DIR/validation.png.",
    )
    p.add_argument("data", nargs="+", metavar="DATA", help="recordings fitted jointly (shared physics)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--validate",
        nargs="*",
        default=(),
        metavar="FILE",
        help="held-out recordings: simulated with the fitted model, not fitted",
    )
    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="base scenario: starting values and the fixed parameters (default: the paper preset with "
        "U_N recorded, else the ideal preset)",
    )
    p.add_argument("--preset", choices=("paper", "ideal"), default=None, help="base preset when no --scenario is given")
    p.add_argument(
        "--free",
        default=None,
        help="comma-separated parameters to fit (default: mass,stiffness,damping,mu_c,mu_s,v_s,sigma0,sigma2, "
        "plus pad_force_loss, preload, actuator_gain where F_N and U_N are recorded; also sigma1, and "
        "amp_bandwidth and amp_slew_rate with --start amp_bandwidth=HZ amp_slew_rate=V_PER_S)",
    )
    p.add_argument("--start", nargs="*", default=None, metavar="KEY=VALUE", help="starting values (SI), e.g. mass=0.3")
    p.add_argument(
        "--bootstrap",
        type=int,
        default=0,
        metavar="N",
        help="also N bootstrap refits over segments of the recordings (percentile intervals; default 0: none)",
    )
    p.add_argument("--segments", type=int, default=4, help="segments per recording for --bootstrap (default 4)")
    p.add_argument("--max-nfev", type=int, default=60, help="evaluation budget per least-squares stage (default 60)")
    p.add_argument("--no-figures", action="store_true", help="skip validation.png")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import json

    from ...envs.scenario import Scenario
    from ...eval.identification import identify, validate
    from ...eval.identify_report import plot_validation, scenario_of, scenario_text, validation_json
    from ...eval.recording import read_recording
    from .options import figures_possible

    free, start = _fit_options(args)
    recs = [read_recording(d) for d in args.data]
    held = [read_recording(d) for d in args.validate]
    names = [r.name for r in recs + held]
    if len(set(names)) != len(names):
        raise ValueError(f"recordings must have distinct file names (stems), got {names}")
    base, base_scenario = _base_physics(args, recs)
    result = identify(recs, base, free=free, start=start or None, max_nfev=args.max_nfev)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    control_rate = base_scenario.control_rate if base_scenario is not None else None
    scenario = scenario_of(result, recs, control_rate)
    command = "frictiongym " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else "identify()"
    text = scenario_text(scenario, result, recs, [*args.data], command)
    (out / "scenario.yml").write_text(text)
    Scenario.from_file(out / "scenario.yml")  # the file reads back as it is
    states = result.initial_states + [(0.0, 0.0)] * len(held)
    rows = validate(result.params, recs + held, [True] * len(recs) + [False] * len(held), states)
    boot, boot_text = _bootstrap(args, recs, result)
    report = _report(recs, held, result, rows, boot_text)
    (out / "report.txt").write_text(report + "\n")
    summary = validation_json(result, rows)
    if boot:
        summary["bootstrap"] = {"resamples": args.bootstrap, "segments": args.segments, "intervals": boot}
    (out / "identification.json").write_text(json.dumps(summary, indent=2, default=str))
    if figures_possible("identify", not args.no_figures):
        plot_validation(rows, out / "validation.png")
    print(report)
    print(f"\nwrote {out / 'scenario.yml'}, {out / 'report.txt'}, {out / 'identification.json'}")
    return 0 if result.converged else 1


def _fit_options(args: argparse.Namespace) -> tuple[list[str] | None, dict[str, Any]]:
    """``--free`` and ``--start`` checked against the fittable parameters (and the budgets)."""
    from ...eval.identification import FITTABLE

    if args.bootstrap != 0 and not 2 <= args.bootstrap <= 1000:
        raise ValueError(f"--bootstrap must be 0 or lie in [2, 1000], got {args.bootstrap}")
    if not 1 <= args.max_nfev <= 10_000:
        raise ValueError(f"--max-nfev must lie in [1, 10000], got {args.max_nfev}")
    free = None
    if args.free is not None:
        free = [f.strip() for f in args.free.split(",") if f.strip()]
        for f in free:
            if f not in FITTABLE:
                raise ValueError(f"--free: cannot fit {f!r}; the fittable parameters are {', '.join(FITTABLE)}")
    start = parse_key_values(args.start, "--start")
    for k, v in start.items():
        if k not in FITTABLE or isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"--start {k}={v!r}: give a number for one of {', '.join(FITTABLE)}")
    return free, start


def _base_physics(args: argparse.Namespace, recs: list[Recording]) -> tuple[DamperParams, Scenario | None]:
    """The starting physics: ``--scenario``'s (and that scenario), else the preset's (``paper``
    when every recording has U_N, else ``ideal``) and ``None``."""
    from ...envs.core import make_params
    from ...envs.scenario import Scenario

    if args.scenario is not None:
        base_scenario = Scenario.from_file(args.scenario)
        return base_scenario.params, base_scenario
    preset = args.preset or ("paper" if all(r.u_n is not None for r in recs) else "ideal")
    return make_params(preset), None


def _bootstrap(
    args: argparse.Namespace, recs: list[Recording], result: IdentificationResult
) -> tuple[dict[str, tuple[float, float]], str]:
    """The segment bootstrap's intervals (SI) and their report text (empty without ``--bootstrap``)."""
    from ...eval.identification import bootstrap

    boot_text = ""
    boot: dict[str, tuple[float, float]] = {}
    if args.bootstrap:
        boot = bootstrap(recs, result, n_resamples=args.bootstrap, n_segments=args.segments)
        boot_text = (
            f"bootstrap over segments ({args.bootstrap} refits, {args.segments} segments per recording), 95 %:\n"
        )
        boot_text += "\n".join(f"  {n:15s} [{lo:.6g}, {hi:.6g}]" for n, (lo, hi) in boot.items())
    return boot, boot_text


def _report(
    recs: list[Recording], held: list[Recording], result: IdentificationResult, rows: Any, boot_text: str
) -> str:
    """``report.txt``: the summary line, the estimates, correlations, messages and validation."""
    from ...eval.identify_report import correlation_table, estimates_table, validation_table

    return "\n\n".join(
        [
            f"frictiongym identify: {len(recs)} recording(s) fitted, {len(held)} held out; "
            f"{'converged' if result.converged else 'NOT CONVERGED'}; s^2 = {result.residual_variance:.4g}; "
            f"{result.n_obs} residuals; {result.n_eval} kernel calls; wall {result.wall_s:.1f} s",
            estimates_table(result),
            "correlation of the free parameters:\n" + correlation_table(result),
            "\n".join(result.undetermined) or "every free parameter is determined by these data",
            "\n".join(result.message),
            validation_table(rows),
            *([boot_text] if boot_text else []),
        ]
    )
