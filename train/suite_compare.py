"""``frictiongym compare --suite``: generalist policies on a whole scenario suite.

For a suite with a ``train:`` section (see :mod:`frictiongym.eval.suites`):

1. one policy is trained per training scenario (typically one randomized scenario per
   actuator, e.g. the ideal actuator over 14-280 Hz) with the hyperparameters of its env id
   from ``--hyperparams``, else the suite's ``hyperparams`` file for the algorithm (the
   frequency suite's ``ppo_generalist.yml``), else the packaged file, into
   ``ROOT/train/<k>_<env>``;
2. the policies and the baselines are evaluated on every scenario of the suite with that
   scenario's own references (best constant, classical laws tuned there, the best known
   programme); a policy is left out of the scenarios it cannot act in (the other actuator);
3. the per-scenario tables, the suite aggregates (IQM and worst case of every ratio, with
   bootstrap CIs) and the figures go to ``ROOT/eval``, a summary to ``ROOT/summary.json``
   and ``ROOT/report.md``.

For a suite with ``train: each`` (e.g. ``broadband``, one scenario per excitation family) one
*specialist* is trained per scenario and evaluated on that scenario only; the specialists
share one table row (:class:`Specialists`), labelled by the algorithm and its frame stack
(``ppo``, ``ppo-stack8``, ``ppo_lstm``), so runs of several variants line up scenario by scenario.

The steps are those of every experiment (:mod:`frictiongym.train.experiment`): this module gives
the plan (:func:`suite_plan`) and its outputs (:class:`SuiteReporter`).
"""

from __future__ import annotations

import io
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .config import TrainConfig, resolve_config, resolve_hyperparams_file
from .experiment import (
    ExperimentPlan,
    ExperimentResult,
    Specialists,
    baseline_specs,
    evaluation_settings,
    experiment_root,
    policy_label,
    run_experiment,
)

#: --quick: training frames and copies per policy, held-out evaluation frequency.
QUICK_TIMESTEPS = 4096
QUICK_N_ENVS = 8
#: held-out evaluations of a full run (frames) and checkpoints
EVAL_FREQ = 100_000
CHECKPOINT_FREQ = 200_000


#: The result of ``compare --suite`` (one result type for every experiment).
SuiteCompareResult = ExperimentResult


def suite_training_configs(
    suite: Any,
    algo: str = "ppo",
    quick: bool = False,
    seed: int = 0,
    timesteps: int | None = None,
    n_envs: int | None = None,
    hyperparams: str | Path | None = None,
    device: str = "cpu",
    frame_stack: int | None = None,
) -> list[TrainConfig]:
    """The training config of each ``train:`` scenario of ``suite`` (ValueError if it has none)."""
    if not suite.train:
        raise ValueError(
            f"suite {suite.name} has no train: section; compare --suite needs the scenarios to train on "
            "(see eval/suites/frequency.yml)"
        )
    own = suite.hyperparams_for(algo)
    if hyperparams is None and own is not None:
        # the suite's own file for this algorithm (e.g. ppo_generalist.yml), beside the suite or packaged
        source = Path(suite.source)
        hyperparams = resolve_hyperparams_file(own, source.parent if source.is_file() else None)
    if quick:
        timesteps = timesteps or QUICK_TIMESTEPS
        n_envs = n_envs or QUICK_N_ENVS
    return [
        resolve_config(
            algo,
            scenario,
            n_envs=n_envs,
            timesteps=timesteps,
            seed=seed,
            device=device,
            hyperparams_file=hyperparams,
            eval_freq=timesteps // 2 if quick and timesteps else EVAL_FREQ,
            eval_episodes=2 if quick else 8,
            checkpoint_freq=0 if quick else CHECKPOINT_FREQ,
            frame_stack=frame_stack,
        )
        for scenario in suite.train
    ]


def suite_plan(
    suite: Any,
    configs: list[TrainConfig],
    algo: str,
    baselines: Sequence[str] | None,
    settings: Any,
) -> ExperimentPlan:
    """The experiment of ``compare --suite``: the generalists of its ``train:`` section on every
    scenario (rows ``<algo>-generalist-<k>``), or with ``train: each`` one row of specialists."""
    names = [f"{k}_{c.env_id.split('/')[-1]}" for k, c in enumerate(configs)]
    if suite.train_each:
        labels = [policy_label(algo, c.frame_stack) for c in configs]
    else:  # the row label (its training scenario: summary.json, report.md)
        labels = [f"{policy_label(algo, c.frame_stack)}-generalist-{k}" for k, c in enumerate(configs)]
    return ExperimentPlan(
        configs=configs,
        run_names=names,
        labels=labels,
        scenarios=list(suite.scenarios),
        baselines=baseline_specs(baselines, suite.scenarios),
        settings=settings,
        specialists=suite.train_each,
        where=f"the {len(suite.scenarios)} scenarios of {suite.name}",
        suite=suite,
    )


def run_suite_compare(
    suite: Any,
    out: str | Path = "runs",
    name: str | None = None,
    algo: str = "ppo",
    quick: bool = False,
    seed: int = 0,
    timesteps: int | None = None,
    n_envs: int | None = None,
    hyperparams: str | Path | None = None,
    device: str = "cpu",
    cache_dir: str | Path | None = None,
    cache_announcement: str | None = None,
    quiet: bool = False,
    figures: bool = True,
    baselines: Sequence[str] | None = None,
    optimum: bool = True,
    frame_stack: int | None = None,
    resume_root: bool = False,
) -> ExperimentResult:
    """Train the suite's generalists (or, with ``train: each``, its specialists), evaluate them
    with the baselines on every scenario of the suite, and write the report (see the module
    docstring). ``resume_root``: continue the comparison folder ``out/name`` of an earlier call
    (after Ctrl-C, say): finished trainings are reused, interrupted ones resumed from their last
    checkpoint, the rest trained. ``cache_announcement``: a line printed on stderr when the tuning
    cache folder is first used."""
    from ..agents.cache import TuningCache

    baseline_specs(baselines, suite.scenarios)  # refused before any training
    configs = suite_training_configs(suite, algo, quick, seed, timesteps, n_envs, hyperparams, device, frame_stack)
    plan = suite_plan(suite, configs, algo, baselines, evaluation_settings(quick, device, optimum))
    t0 = time.monotonic()
    root = experiment_root(out, name, f"compare_{suite.name}", reuse=resume_root)
    command = reproduce_command(suite, algo, quick, seed, timesteps, n_envs, hyperparams, frame_stack, baselines)
    cache = TuningCache(cache_dir, announce=cache_announcement)
    reporter = SuiteReporter(quick, command)
    return run_experiment(plan, root, reporter, cache, quiet=quiet, figures=figures, reuse=resume_root, t0=t0)


@dataclass
class SuiteReporter:
    """``compare --suite``'s outputs: summary.json (policies and their rows) and report.md."""

    quick: bool
    command: str

    def figures(self, result: ExperimentResult) -> list[Path]:
        return []  # the suite's figures are the evaluation's

    def reproduce(self, result: ExperimentResult) -> list[str]:
        return [self.command]

    def summary(self, result: ExperimentResult) -> dict[str, Any]:
        return {
            "suite": result.suite.name,
            "suite_version": result.suite.version,
            "quick": self.quick,
            "command": result.command,
            "wall_s": result.wall_s,
            "policies": [
                {
                    "label": p.label,
                    "training_scenario": p.training.config.scenario.to_dict(),
                    "frames": int(p.training.model.num_timesteps),
                    "training_wall_s": p.training.wall_s,
                    "run": str(p.training.run.path),
                    "frame_stack": p.training.config.frame_stack,
                }
                for p in result.policies
            ],
            "rows": result.policy_rows(),
        }

    def report(self, result: ExperimentResult) -> str:
        return _report(result, self.quick)


def _report(result: ExperimentResult, quick: bool) -> str:
    out = io.StringIO()
    w = out.write
    w(f"# frictiongym compare --suite {result.suite.name} (v{result.suite.version})\n\n")
    w(
        f"Total wall time {result.wall_s:.0f} s"
        + (" (**--quick: the figures are not meaningful**)" if quick else "")
        + ".\n\n"
    )
    w("## Trained policies\n\n| policy | trained on | frames | wall (s) |\n|---|---|---|---|\n")
    for label, tr in zip(result.labels, result.trainings, strict=True):
        w(f"| {label} | {tr.config.scenario.label} | {int(tr.model.num_timesteps)} | {tr.wall_s:.0f} |\n")
    w(
        "\n## Per scenario\n\n| policy | scenario | P_dis (W) | / best constant | / optimum | / best classical law "
        "(non-tone) | / clairvoyant (non-tone) |\n|---|---|---|---|---|---|---|\n"
    )

    def fmt(x: float | None) -> str:
        return "-" if x is None else f"{x:.3f}"

    for r in result.policy_rows():
        w(
            f"| {r['policy']} | {r['scenario']} | {r['p_dis_w']:.3f} | {r['ratio_best_constant']:.3f} | "
            f"{fmt(r['ratio_optimum'])} | {fmt(r['ratio_best_classical'])} | {fmt(r['ratio_clairvoyant'])} |\n"
        )
    w(f"\n## Suite statistics\n\n```\n{result.summary}\n```\n\n## Reproduce\n\n```\n{result.command}\n```\n")
    return out.getvalue()


def reproduce_command(
    suite: Any,
    algo: str,
    quick: bool,
    seed: int,
    timesteps: int | None,
    n_envs: int | None,
    hyperparams: str | Path | None,
    frame_stack: int | None,
    baselines: Sequence[str] | None = None,
) -> str:
    """The ``frictiongym compare --suite`` line that trains the same policies again."""
    from ..eval.suites import suite_argument

    parts = ["frictiongym compare --suite", suite_argument(suite)]
    if algo != "ppo":
        parts += ["--algo", algo]
    for flag, value in (("--frame-stack", frame_stack), ("--timesteps", timesteps), ("--n-envs", n_envs)):
        if value is not None:
            parts += [flag, str(value)]
    if hyperparams is not None:
        parts += ["--hyperparams", str(hyperparams)]
    parts += ["--seed", str(seed)] + (["--quick"] if quick else [])
    if baselines:
        parts += ["--agents", *baselines]
    return " ".join(parts)


__all__ = ["Specialists", "SuiteCompareResult", "policy_label", "run_suite_compare", "suite_training_configs"]
