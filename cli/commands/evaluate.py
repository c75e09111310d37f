"""``frictiongym eval``: agents x scenarios x seeds, a table, CSV/JSON files and figures."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from .options import (
    add_cache_arguments,
    add_env_arguments,
    add_flag,
    cache_announcement,
    cache_dir_from_args,
    figures_possible,
    parse_key_values,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "eval",
        help="evaluate agents (baselines, trained models) on scenarios and write a table, CSV/JSON and figures",
        description="Roll every agent out in every scenario (--env ids or --scenario files, x --frequency x --amplitude x "
        "--preload, or a --suite) through the "
        "native vector env, one episode per seed and episode index, and report the steady-state dissipated power "
        "with a Student-t confidence interval, its ratio to the analytic constant optimum and to the best constant, "
        "x_rms and the friction-force rms.",
        epilog="Agents: constant:U (V for the paper preset, N for the ideal one), analytic, best-constant, switching, "
        "modulated, lyapunov, clipped-optimal, open-loop (tuned on the simulator and cached unless gains are given, "
        "e.g. switching:f_high=200,f_low=0), ppo:RUN (also sac/td3/a2c/ddpg, or sb3:RUN to read the algorithm from "
        "the run; RUN a frictiongym or rl-zoo3 run folder or a model .zip), module.path:Name[:key=value,...] or "
        "file.py:Name[...] (your own controller: a factory taking (scenario, **options) and returning a controller, or a "
        "function obs -> action).",
    )
    _add_agent_arguments(p)
    _add_scenario_arguments(p)
    _add_budget_arguments(p)
    _add_output_arguments(p)
    p.set_defaults(func=run)


def _add_agent_arguments(p: argparse.ArgumentParser) -> None:
    """``--agents``."""
    from ...eval.defaults import DEFAULT_AGENTS, DEFAULT_BROADBAND_AGENTS

    p.add_argument(
        "--agents",
        nargs="+",
        default=None,
        metavar="SPEC",
        help=f"agent specs (default: {' '.join(DEFAULT_AGENTS)}; where no scenario has the single-tone excitation, "
        f"e.g. --suite broadband: {' '.join(DEFAULT_BROADBAND_AGENTS)})",
    )


def _add_scenario_arguments(p: argparse.ArgumentParser) -> None:
    """The scenarios: ``--env``/``--scenario``/``--suite``, the grid flags, the references."""
    from ...eval.defaults import DEFAULT_ENV_IDS

    add_env_arguments(
        p,
        env_help=f"env ids (default: {' '.join(DEFAULT_ENV_IDS)})",
        env_kwargs_help="keyword arguments of every env, e.g. params.amplitude=60 params.friction_model=coulomb "
        "obs_noise=0.05",
        scenario_help="scenario files (YAML/JSON, Scenario.to_dict form) instead of --env; --env-kwargs apply on top",
        many=True,
    )
    p.add_argument(
        "--suite",
        default=None,
        metavar="NAME|FILE",
        help="a scenario suite: nominal, frequency, robustness, random, or a suite YAML file; prints the per-scenario "
        "table and the suite aggregate (IQM and worst case with bootstrap CIs)",
    )
    p.add_argument(
        "--optimum",
        action="store_true",
        help="also find each scenario's best known programme (the best periodic normal-force programme found, as "
        "frictiongym optimum) and report every agent's fraction of it",
    )
    p.add_argument(
        "--no-clairvoyant",
        action="store_true",
        help="skip the clairvoyant reference of the scenarios without the single tone (a planner that knows the "
        "coming excitation; the best constant and the best classical law are computed regardless)",
    )
    p.add_argument(
        "--draws",
        type=int,
        default=None,
        metavar="N",
        help="fixed draws evaluated for a randomized scenario such as the Random id, each with its own references "
        "(default: 8)",
    )
    p.add_argument(
        "--frequency",
        nargs="+",
        type=float,
        default=None,
        metavar="HZ",
        help="excitation frequencies (default: the env's, 80 Hz)",
    )
    p.add_argument(
        "--amplitude",
        nargs="+",
        type=float,
        default=None,
        metavar="N",
        help="excitation amplitudes (default: the preset's)",
    )
    p.add_argument(
        "--preload",
        nargs="+",
        type=float,
        default=None,
        metavar="N",
        help="preloads F0 (paper preset; default: the preset's)",
    )


def _add_budget_arguments(p: argparse.ArgumentParser) -> None:
    """The evaluation settings beside the scenario (seeds, episodes, length, unmeasured start)."""
    from ...eval.defaults import DEFAULT_EPISODE_DURATION, DEFAULT_EPISODES, DEFAULT_SEEDS, DEFAULT_TRANSIENT

    p.add_argument(
        "--seeds",
        nargs="+",
        type=int,
        default=None,
        metavar="SEED",
        help=f"seeds (default: {' '.join(map(str, DEFAULT_SEEDS))})",
    )
    p.add_argument("--episodes", type=int, default=None, help=f"episodes per seed (default: {DEFAULT_EPISODES})")
    p.add_argument(
        "--episode-duration",
        type=float,
        default=None,
        metavar="S",
        help=f"evaluation episode length in s (default: {DEFAULT_EPISODE_DURATION})",
    )
    p.add_argument(
        "--transient",
        type=float,
        default=None,
        metavar="S",
        help=f"start-up time not measured, s (default: {DEFAULT_TRANSIENT})",
    )


def _add_output_arguments(p: argparse.ArgumentParser) -> None:
    """Output folder, cache, workers, figures and the trained-model options."""
    p.add_argument(
        "--out",
        type=Path,
        default=Path("runs/eval"),
        help="output folder (default: runs/eval); one that holds earlier results is refused unless --overwrite",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the earlier results in --out (results.csv/json, episodes.csv, suite.*, figures/; nothing else)",
    )
    add_cache_arguments(p)
    p.add_argument(
        "--workers",
        type=int,
        default=1,
        help="processes, one scenario each (default: 1; one process already uses every core)",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument(
        "--all-figures",
        action="store_true",
        help="the four figures of every scenario also for more than 4 scenarios (default there: the suite figures)",
    )
    p.add_argument("--quick", action="store_true", help="tiny budget: one seed of two 0.25 s episodes, cheap tuning")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_flag(p, "--device", "torch device of trained models (default: cpu)")
    p.add_argument(
        "--vecnormalize",
        default=None,
        metavar="PATH",
        help="VecNormalize statistics (.pkl) of the one trained model in --agents (default: found next to the model "
        "by the frictiongym, rl-zoo3 and SB3-docs conventions)",
    )


def _with_statistics(agents: list[Any], specs: list[Any], stats: str, device: str, workers: int) -> list[Any]:
    """``agents`` with the one trained-model spec replaced by a factory that loads it with ``stats``."""
    from ...agents.registry import make_agent
    from ...agents.sb3_loader import ALGORITHMS, AUTO_ALGO

    models = [i for i, s in enumerate(specs) if s.name in ALGORITHMS or s.name == AUTO_ALGO]
    if len(models) != 1:
        raise ValueError(
            f"--vecnormalize needs exactly one trained model in --agents (ppo:RUN, sb3:RUN ...), got {len(models)}"
        )
    if workers > 1:
        raise ValueError("--vecnormalize works with --workers 1 only")
    spec = specs[models[0]]

    def factory(scenario: Any) -> Any:
        return make_agent(spec, scenario, device=device, vecnormalize=stats)

    out = list(agents)
    out[models[0]] = factory
    return out


def run(args: argparse.Namespace) -> int:
    from ...agents.cache import TuningCache
    from ...eval.evaluate import evaluate
    from ...eval.report import claimed_output

    if args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    specs = _specs(args.agents)
    settings = settings_from_args(args)
    suite, scenarios = _scenarios_of(args)
    agents = _agents_of(args, specs, scenarios)
    cache_dir = cache_dir_from_args(args)
    announce = cache_announcement("eval", cache_dir)
    if announce is not None and args.workers > 1:  # the worker processes use it: say it now
        print(announce, file=sys.stderr)
        announce = None
    cache = TuningCache(cache_dir, announce=announce)
    # the output folder is claimed before anything is computed: earlier results are refused
    # (unless --overwrite) and a second evaluation into the same folder at once is refused
    with claimed_output(args.out, overwrite=args.overwrite):
        result = evaluate(agents, scenarios, settings, cache=cache, progress=not args.no_progress, workers=args.workers)
        paths = _report(args, result, suite)
    if len(result.scenarios) > 1:
        from ...eval.report import suite_summary

        print()
        print(suite_summary(result, suite))
    print(f"wrote {len(paths)} files to {args.out}", file=sys.stderr)
    return 0


def _specs(agents: list[str] | None) -> list[Any]:
    from ...agents.registry import parse_spec

    return [parse_spec(spec) for spec in agents or ()]


def settings_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~frictiongym.eval.evaluate.EvalSettings` of the flags (``--quick`` first, the
    flags given on top): how the scenarios are measured, never what they are."""
    from ...eval.defaults import (
        DEFAULT_DRAWS,
        DEFAULT_EPISODE_DURATION,
        DEFAULT_EPISODES,
        DEFAULT_SEEDS,
        DEFAULT_TRANSIENT,
        QUICK_SETTINGS,
    )
    from ...eval.evaluate import EvalSettings

    base: dict[str, Any] = (
        dict(QUICK_SETTINGS)
        if args.quick
        else {
            "seeds": list(DEFAULT_SEEDS),
            "episodes": DEFAULT_EPISODES,
            "episode_duration": DEFAULT_EPISODE_DURATION,
            "transient": DEFAULT_TRANSIENT,
        }
    )
    for key in ("seeds", "episodes", "episode_duration", "transient"):
        value = getattr(args, key)
        if value is not None:
            base[key] = value
    return EvalSettings(
        seeds=tuple(base["seeds"]),
        episodes=int(base["episodes"]),
        episode_duration=float(base["episode_duration"]),
        transient=float(base["transient"]),
        quick=bool(args.quick),
        device=args.device,
        draws=DEFAULT_DRAWS if args.draws is None else args.draws,
        optimum=bool(args.optimum),
        clairvoyant=not args.no_clairvoyant,
    )


def _scenarios_of(args: argparse.Namespace) -> tuple[Any, list[Any]]:
    """The suite (or None) and the scenarios the flags name."""
    from ...eval.defaults import DEFAULT_ENV_IDS

    for reserved in ("episode_duration", "max_episode_steps", "num_envs"):
        if reserved in parse_key_values(args.env_kwargs, "--env-kwargs", nested=True):
            raise ValueError(f"--env-kwargs cannot set {reserved}; use --episode-duration")
    if args.suite is None:
        return None, scenarios_from_args(args, DEFAULT_ENV_IDS)
    from ...eval.suites import load_suite

    if args.env is not None or args.scenario is not None or args.env_kwargs is not None:
        raise ValueError("--suite brings its own scenarios; drop --env, --scenario and --env-kwargs")
    if any(getattr(args, k) is not None for k in ("frequency", "amplitude", "preload")):
        raise ValueError("--suite brings its own scenarios; drop --frequency, --amplitude and --preload")
    suite = load_suite(args.suite)
    return suite, list(suite.scenarios)


def _agents_of(args: argparse.Namespace, specs: list[Any], scenarios: list[Any]) -> list[Any]:
    """The agent specs (the default baselines that fit some scenario where none are given), a
    ``--vecnormalize`` model as its loading factory."""
    from ...eval.defaults import DEFAULT_AGENTS, DEFAULT_BROADBAND_AGENTS

    if args.agents is None:  # the default: the baselines that fit some scenario
        tone = any(sc.is_tone for sc in scenarios)
        args.agents = list(DEFAULT_AGENTS if tone else DEFAULT_BROADBAND_AGENTS)
        specs = _specs(args.agents)
    agents: list[Any] = list(args.agents)
    if args.vecnormalize is not None:
        agents = _with_statistics(agents, specs, args.vecnormalize, args.device, args.workers)
    return agents


def _report(args: argparse.Namespace, result: Any, suite: Any) -> list[Path]:
    """Print the table and the trained models' warnings; write the files (figures once for all scenarios)."""
    from ...agents.sb3_loader import ALGORITHMS
    from ...eval.report import format_table, write_results

    print(format_table(result))
    for sc in result.scenarios:
        for a in sc.agents:
            if a.warning and a.kind in ALGORITHMS:
                print(f"frictiongym eval: warning: {a.agent}: {a.warning}", file=sys.stderr)
    return list(
        write_results(
            result,
            args.out,
            figures=figures_possible("eval", not args.no_figures),
            suite=suite,
            all_figures=args.all_figures,
        )
    )


def scenarios_from_args(args: argparse.Namespace, default_env_ids: tuple[str, ...]) -> list:
    """The scenarios of --env/--scenario x --frequency x --amplitude x --preload, --env-kwargs on
    top: the grid of :func:`~frictiongym.eval.evaluate.make_scenarios` (one builder for both)."""
    from ...eval.evaluate import grid_scenarios
    from .options import scenario_from_cli

    if args.scenario is not None and args.env is not None:
        raise ValueError("give --env or --scenario, not both")
    bases = (
        [scenario_from_cli(None, args.env_kwargs, f) for f in args.scenario]
        if args.scenario is not None
        else [scenario_from_cli(e, args.env_kwargs) for e in (args.env or default_env_ids)]
    )
    try:
        return grid_scenarios(bases, args.frequency, args.amplitude, args.preload)
    except TypeError as exc:
        raise ValueError(str(exc)) from None
