"""``frictiongym compare``: train PPO and compare it with the constant optimum and the classical laws."""

from __future__ import annotations

import argparse
from pathlib import Path

from .options import add_cache_arguments, add_flag, cache_announcement, cache_dir_from_args
from .train import DEFAULT_OUT, positive_int, seed_value


def register(sub: argparse._SubParsersAction) -> None:
    from ...eval.defaults import DEFAULT_AGENTS

    p = sub.add_parser(
        "compare",
        help="train PPO and compare it with the constant optimum and the classical laws (the headline result)",
        description="Train PPO on the default scenarios (ideal actuator and paper preset at 80 Hz, fixed seed), "
        f"evaluate it with the baselines ({', '.join(DEFAULT_AGENTS)}), print the table and write report.md, CSV/JSON and PNG figures into "
        "a new folder under --out. The full budget (500k frames per scenario) takes about a minute on 2 idle cores, "
        "a few minutes on busy ones; --quick is a smoke test.",
    )
    p.add_argument(
        "--scenarios",
        nargs="+",
        default=None,
        metavar="NAME",
        help="ideal and/or paper (default: both; --quick: ideal)",
    )
    add_flag(
        p,
        "--scenario",
        "scenario files (YAML/JSON, Scenario.to_dict form) to train and evaluate on, instead of --scenarios",
        nargs="+",
    )
    p.add_argument(
        "--suite",
        default=None,
        metavar="NAME|FILE",
        help="train the suite's generalist policies (its train: section, e.g. frequency; train: each gives one "
        "specialist per scenario, e.g. broadband) and evaluate them with the baselines on every scenario of the "
        "suite instead of --scenarios",
    )
    p.add_argument(
        "--algo",
        default="ppo",
        help="with --suite: the algorithm of the trained policies, ppo or ppo_lstm (default: ppo)",
    )
    add_flag(
        p,
        "--frame-stack",
        "with --suite: stack the last N observations for the policy (default: the hyperparameter file's, else 1)",
    )
    p.add_argument(
        "--agents",
        nargs="+",
        default=None,
        metavar="SPEC",
        help=f"baselines to compare with (default: {' '.join(DEFAULT_AGENTS)})",
    )
    p.add_argument(
        "--quick", action="store_true", help="tiny training and evaluation budget (a smoke test, well under a minute)"
    )
    add_flag(
        p,
        "--timesteps",
        "PPO training frames per scenario (default: the hyperparameter file's), rounded up to whole "
        "rollouts of n_steps x n-envs frames (said when it rounds)",
    )
    add_flag(p, "--n-envs", "parallel env copies (default: the hyperparameter file's)")
    add_flag(p, "--seed", "training seed (default: 0)")
    add_flag(
        p,
        "--hyperparams",
        "rl-zoo format PPO hyperparameters (default: with --suite the suite's hyperparams file, "
        "e.g. ppo_generalist.yml for frequency; else packaged)",
    )
    add_flag(p, "--device")
    add_flag(p, "--out", "parent folder of the comparison folder (default: runs/)", default=DEFAULT_OUT)
    add_flag(p, "--name", "comparison folder name (default: compare_<time>)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="with --suite and --name: continue that comparison folder (finished trainings reused, interrupted ones "
        "resumed from their last checkpoint)",
    )
    add_cache_arguments(p)
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    add_flag(p, "--quiet", "no progress output; print only the table")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ...train.compare import DEFAULT_SCENARIOS, SCENARIOS, is_scenario_file, run_compare

    if args.device not in ("cpu", "auto"):
        raise ValueError(f"--device must be one of cpu, auto, got {args.device!r}")
    cache_dir = cache_dir_from_args(args)
    if args.suite is not None:
        return run_suite(args, cache_dir)
    if args.algo != "ppo" or args.frame_stack is not None or args.resume:
        raise ValueError("--algo, --frame-stack and --resume apply to --suite; the headline comparison trains PPO")

    if args.scenario is not None:
        if args.scenarios is not None:
            raise ValueError("give --scenarios or --scenario, not both")
        missing = [f for f in args.scenario if not is_scenario_file(f)]
        if missing:
            raise ValueError(f"--scenario expects YAML/JSON scenario files, not found: {' '.join(missing)}")
    scenarios = args.scenario or args.scenarios or (["ideal"] if args.quick else list(DEFAULT_SCENARIOS))
    # a scenario file (e.g. frictiongym identify's scenario.yml) stands for itself
    bad = [s for s in scenarios if s not in SCENARIOS and not is_scenario_file(s)]
    if bad or len(set(scenarios)) != len(scenarios):
        raise ValueError(
            f"--scenarios expects distinct names among {', '.join(SCENARIOS)} or scenario files, got {' '.join(scenarios)}"
        )
    result = run_compare(
        out=args.out,
        name=args.name,
        scenarios=scenarios,
        quick=args.quick,
        **_shared_options(args, cache_dir),
    )
    print(result.table)
    for o in result.outcomes:
        h = o.headline()
        best = (
            f", {h['ratio_best_classical']:.3f}x the best classical law ({h['best_classical']})"
            if h["best_classical"]
            else ""
        )
        opt = f"{h['ratio_optimum']:.3f}x the best known programme, " if h.get("ratio_optimum") is not None else ""
        if h.get("ratio_bound") is not None:
            opt += f"{h['ratio_bound']:.3f}x the bound F^2/8c, "
        print(f"PPO on {h['scenario']}: {opt}{h['ratio_best_constant']:.3f}x the best constant{best}")
    print(f"report: {result.root / 'report.md'}")
    return 0


def run_suite(args: argparse.Namespace, cache_dir: Path | None) -> int:
    """``compare --suite``: the suite's generalists against the baselines on every scenario."""
    from ...eval.suites import load_suite
    from ...train.config import check_algo
    from ...train.suite_compare import run_suite_compare

    if args.scenarios is not None or args.scenario is not None:
        raise ValueError("--suite brings its own scenarios; drop --scenarios and --scenario")
    if check_algo(args.algo) not in ("ppo", "ppo_lstm"):
        raise ValueError(f"--algo must be ppo or ppo_lstm with --suite, got {args.algo!r}")
    result = run_suite_compare(
        load_suite(args.suite),
        out=args.out,
        name=args.name,
        algo=args.algo,
        quick=args.quick,
        frame_stack=positive_int(args.frame_stack, "--frame-stack"),
        resume_root=args.resume,
        **_shared_options(args, cache_dir),
    )
    print(result.table)
    print()
    print(result.summary)
    print(f"report: {result.root / 'report.md'}")
    return 0


def _shared_options(args: argparse.Namespace, cache_dir: Path | None) -> dict:
    """The options ``compare`` and ``compare --suite`` take alike, validated."""
    return {
        "seed": seed_value(args.seed),
        "timesteps": positive_int(args.timesteps, "--timesteps"),
        "n_envs": positive_int(args.n_envs, "--n-envs"),
        "hyperparams": args.hyperparams,
        "device": args.device,
        "cache_dir": cache_dir,
        "cache_announcement": cache_announcement("compare", cache_dir, quiet=args.quiet),
        "quiet": args.quiet,
        "figures": not args.no_figures,
        "baselines": args.agents,
    }
