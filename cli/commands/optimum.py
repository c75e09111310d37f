"""``frictiongym optimum``: the best periodic normal-force programme of a scenario, and its bounds."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import TYPE_CHECKING, Any

from .options import add_env_arguments, add_flag, parse_key_values
from .train import non_negative_int

if TYPE_CHECKING:  # pragma: no cover
    from ...agents.optimum import BestKnownResult
    from ...envs.core.params import DamperParams


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "optimum",
        help="find the best known periodic normal-force programme at the control rate, and the proved bound",
        description="Search the best periodic normal-force programme of one scenario on the simulator's batched "
        "kernel (half-wave-symmetric bang-bang grid and compass search, then CMA-ES and a coordinate search over one "
        "command per bin, re-optimized at each grid phase), and print it with its best known power (a lower bound "
        "on the optimum), the proved upper bound (F^2/8c; for the Coulomb model the harmonic bound) and their "
        "ratio, the settle and measure windows and the wall time.",
    )
    add_env_arguments(
        p,
        env_help="env id (default: frictiongym/FrictionDamperIdeal-v0)",
        env_kwargs_help="env keyword arguments, e.g. params.frequency=45 params.friction_model=coulomb",
        scenario_help="a scenario file (YAML/JSON, e.g. from frictiongym identify) instead of --env; --env-kwargs apply "
        "on top",
    )
    p.add_argument(
        "--control-rate",
        default=None,
        metavar="HZ",
        help="deprecated (kept for this release): write --env-kwargs control_rate=HZ, the scenario's one spelling",
    )
    p.add_argument("--quick", action="store_true", help="small budget and short windows (a smoke test, a few seconds)")
    add_flag(p, "--seed", "CMA-ES seed (default: 0)", metavar="N")
    p.add_argument("--start", default="bang-bang", metavar="NAME", help="CMA-ES start: bang-bang (default) or constant")
    p.add_argument("--json", action="store_true", help="print one JSON object (power in W)")
    p.set_defaults(func=run)


def _rate(value: str | None) -> float | None:
    if value is None:
        return None
    try:
        rate = float(value)
    except ValueError:
        rate = math.nan
    if not (math.isfinite(rate) and rate > 0):
        raise ValueError(f"--control-rate expects a positive number of Hz, got {value!r}")
    return rate


def _runs(commands: list[float]) -> str:
    """Run-length form of a command sequence: ``200x5 0x8 ...`` (value x consecutive steps)."""
    out: list[tuple[str, int]] = []
    for u in commands:
        text = f"{u:.4g}"
        if out and out[-1][0] == text:
            out[-1] = (text, out[-1][1] + 1)
        else:
            out.append((text, 1))
    return " ".join(f"{t}x{n}" for t, n in out)


def run(args: argparse.Namespace) -> int:
    from ...agents.optimum import STARTS, find_best_known
    from ...envs.core.certificates import scenario_bounds
    from .options import scenario_from_cli

    seed = non_negative_int(args.seed, "--seed") or 0
    rate_arg = _rate(args.control_rate)
    if args.start not in STARTS:
        raise ValueError(f"--start must be one of {', '.join(STARTS)}, got {args.start!r}")
    kwargs = parse_key_values(args.env_kwargs, nested=True)
    scenario = scenario_from_cli(args.env, args.env_kwargs, args.scenario)
    if rate_arg is not None:
        print("frictiongym optimum: --control-rate is deprecated; use --env-kwargs control_rate=HZ", file=sys.stderr)
        kwargs["control_rate"] = rate_arg
        scenario = scenario.replace(control_rate=rate_arg)
    t0 = time.perf_counter()
    params = scenario.params
    res = find_best_known(scenario, quick=args.quick, seed=seed, start=args.start)
    bounds = scenario_bounds(params, quick=args.quick)
    wall = time.perf_counter() - t0
    out = _record(args, kwargs, params, res, bounds, wall)
    if args.json:
        print(json.dumps(out, default=float))
        return 0
    _print_report(args, params, res, bounds, out, wall)
    return 0


def _record(
    args: argparse.Namespace,
    kwargs: dict[str, Any],
    params: DamperParams,
    res: BestKnownResult,
    bounds: dict[str, Any],
    wall: float,
) -> dict[str, Any]:
    """The ``--json`` object: the scenario, the best known and bound powers (W), the search."""
    unit = "V" if params.actuator == "piezo" else "N"
    bound = float(bounds["bound"])
    out: dict[str, Any] = {
        "env": args.env,
        "env_kwargs": {k: v for k, v in kwargs.items()},
        "frequency_hz": params.frequency,
        "amplitude_n": params.amplitude,
        "friction_model": params.friction_model,
        "command_unit": unit,
        "best_known_w": res.power,
        "best_known_fixed_table_w": res.power_fixed,
        "bang_bang_w": res.structured_power,
        "bound_w": bound,
        "bound_name": bounds["bound_name"],
        "gap": bound / res.power if res.power > 0 else math.inf,
        "bounds_w": bounds,
        "wall_time_s": wall,
        "best_known": res.as_dict(),
        # the names of 0.2, kept for one release
        "power_w": res.power,
        "power_adapted_w": res.power,
        "structured_power_w": res.structured_power,
        "ratio_to_passive_ceiling": res.power / bounds["passive_ceiling"],
    }
    return out


def _print_report(
    args: argparse.Namespace,
    params: DamperParams,
    res: BestKnownResult,
    bounds: dict[str, Any],
    out: dict[str, Any],
    wall: float,
) -> None:
    """The printed report: the programme, its power (W), the bound, the windows and the budget."""
    from ...agents.optimum import describe_programme

    unit = "V" if params.actuator == "piezo" else "N"
    bound = float(bounds["bound"])
    print(
        f"frictiongym optimum: {args.env} {params.friction_model}, {params.frequency:g} Hz, F = {params.amplitude:g} N, "
        f"control rate {res.control_rate:g} Hz ({res.steps_per_period:g} steps/period, n_sub {res.n_sub}, dt {res.dt:.4g} s)"
    )
    grid = (
        f"{res.bins} bins over the half-period, the grid repeating every {res.sequence_steps} steps "
        f"({res.half_periods} half-periods)"
        if res.mode == "per-step"
        else f"{res.bins} bins over the half-period, phase-locked (the grid does not repeat)"
    )
    print(f"  programme   {res.mode}: {grid}; {res.parameterization}")
    print(f"  structured  {describe_programme(res, unit)}")
    print(f"  per step    {_runs(res.commands_per_step)} ({unit} x steps; the fixed table from a grid-aligned start)")
    print(
        f"  best known  {res.power:.4f} W: the mean over {len(res.offsets)} grid phases of each phase's own table "
        f"(spread {100 * res.offset_spread:.2f} %); one table at every phase {res.power_fixed:.4f} W; "
        f"bang-bang {res.structured_power:.4f} W"
    )
    extra = ""
    if params.friction_model == "coulomb":
        extra = (
            f"; grid-class QPs (not certificates): active {bounds['active_qp']:.4f} W, "
            f"semi-active {bounds['semi_active_qp']:.4f} W"
        )
    print(
        f"  bound       {bound:.4f} W ({bounds['bound_name']}, proved), gap bound / best known = {out['gap']:.3f}; "
        f"F^2/8c {bounds['passive_ceiling']:.4f} W{extra}"
    )
    print(
        f"  windows     settle {res.settle_time:g} s ({res.settle_steps} steps), measure {res.measure_time:g} s "
        f"({res.measure_cycles:g} periods, {res.measure_steps} steps); halves differ by {res.settle_check:.1e}"
    )
    print(
        f"  budget      {res.evaluations} programmes ({res.structured_evaluations} bang-bang, "
        f"{res.search_evaluations} search), {res.row_steps} row-steps, wall {wall:.1f} s (search {res.wall_time:.1f} s)"
    )
