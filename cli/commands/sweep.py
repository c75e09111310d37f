"""``frictiongym sweep``: a study file (scenarios x algos x seeds x hyperparameters) as Ray Tune trials."""

from __future__ import annotations

import argparse
import sys

#: Default Tune storage folder of the sweeps (each study in ``<storage>/<name>``).
DEFAULT_STORAGE = "runs/sweeps"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a study file (scenarios x algos x seeds x grid or Optuna search) as Ray Tune trials",
        description="Run every training of a study file as a Ray Tune trial: one frictiongym train run each, its "
        "held-out evaluations reported to Tune (ASHA/median stopping for a search), optionally evaluated next to "
        "baselines. Ray starts in this process with one trial per core unless --address joins a cluster. Running "
        "the same command again resumes an interrupted sweep. Needs the ray extra: pip install 'frictiongym[ray]'.",
        epilog="Writes <storage>/<name>/: one folder per trial (its run folder run/, loadable with frictiongym eval "
        "--agents ppo:<trial>/run), trials.csv, sweep.json, best_hyperparams.yml (rl-zoo format, for frictiongym "
        "train --hyperparams) and, when the study evaluates, results.csv/episodes.csv/results.json/report.txt as "
        "frictiongym eval writes them.",
    )
    p.add_argument(
        "study",
        metavar="STUDY.yml",
        help="the study file (see README, Sweeps on Ray, and docs/training.md), or the name of a packaged study "
        "(benchmark: train/studies/benchmark.yml)",
    )
    p.add_argument(
        "--storage",
        default=DEFAULT_STORAGE,
        metavar="DIR",
        help="Tune storage folder; shared by all nodes on a cluster (default: %(default)s)",
    )
    p.add_argument(
        "--address",
        default=None,
        metavar="auto|HOST:PORT",
        help="join this Ray cluster instead of starting Ray in-process",
    )
    p.add_argument(
        "--workers",
        default=None,
        type=int,
        metavar="N",
        help="CPUs of the in-process Ray, one trial each (default: all cores)",
    )
    p.add_argument("--quiet", action="store_true", help="no Tune progress table")
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="print the trials (entry, algorithm, seeds, frames) and the estimated wall time on --workers cores "
        "(default 2), then exit: nothing is trained and Ray is not needed",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ...train.sweep import MissingRay, load_study, require_ray, run_study

    study = load_study(args.study)
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if args.dry_run:
        from ...train.sweep import format_plan

        print(format_plan(study, workers=args.workers or 2))
        return 0
    try:
        require_ray(optuna=True)
    except MissingRay as exc:
        raise ValueError(str(exc)) from None  # one line, exit 2 (cli.main)
    if args.workers is not None and args.address is not None:
        raise ValueError("--workers sizes the in-process Ray; a cluster (--address) brings its own CPUs")
    result = run_study(
        study, storage=args.storage, address=args.address, workers=args.workers, verbose=0 if args.quiet else 1
    )
    done = sum(t["status"] == "finished" for t in result.trials)
    errors = sum(t["status"] == "error" for t in result.trials)
    print(
        f"frictiongym sweep: {study.name}: {done}/{len(result.trials)} trials finished"
        + (f", {errors} failed" if errors else "")
        + f" in {result.wall_s:.1f} s{' (resumed)' if result.resumed else ''}; results in {result.experiment}"
    )
    if result.best is not None:
        print(
            f"best: trial {result.best['trial_id']} ({result.best['algo']}, seed {result.best['seed']}, "
            f"{result.best['overrides']}): held-out score {result.best['score_w']:.3f} W; run {result.best['run']}"
        )
    if result.interrupted:
        print(
            f"frictiongym sweep: interrupted; run the same command again to resume {result.experiment}", file=sys.stderr
        )
        return 130
    return 1 if errors else 0
