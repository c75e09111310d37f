"""``frictiongym compare --suite``: generalist policies on a whole scenario suite.

For a suite with a ``train:`` section (see :mod:`frictiongym.eval.suites`):

1. one policy is trained per training scenario (typically one randomized scenario per
   actuator, e.g. the ideal actuator over 20-200 Hz) with the hyperparameters of its env id
   from ``--hyperparams``, else the suite's ``hyperparams`` file for the algorithm (the
   frequency suite's ``ppo_generalist.yml``), else the packaged file, into
   ``ROOT/train/<k>_<env>``;
2. the policies and the baselines are evaluated on every scenario of the suite with that
   scenario's own references (best constant, classical laws tuned there, the achievable
   optimum); a policy is left out of the scenarios it cannot act in (the other actuator);
3. the per-scenario tables, the suite aggregates (IQM and worst case of every ratio, with
   bootstrap CIs) and the figures go to ``ROOT/eval``, a summary to ``ROOT/summary.json``
   and ``ROOT/report.md``.
"""

from __future__ import annotations

import io
import json
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .compare import baseline_specs, evaluation_settings
from .config import TrainConfig, resolve_config, resolve_hyperparams_file
from .run_dir import RunDir, atomic_write_text
from .trainer import TrainResult, thread_counts, train

#: --quick: training frames and copies per policy, held-out evaluation frequency.
QUICK_TIMESTEPS = 4096
QUICK_N_ENVS = 8
#: held-out evaluations of a full run (frames) and checkpoints
EVAL_FREQ = 100_000
CHECKPOINT_FREQ = 200_000


@dataclass
class SuiteCompareResult:
    """What ``compare --suite`` trained, measured and wrote."""

    root: Path
    suite: Any  # frictiongym.eval.suites.Suite
    trainings: list[TrainResult]
    labels: list[str]  # the row label of each trained policy
    evaluation: Any  # frictiongym.eval.evaluate.EvalResult over the suite
    table: str
    summary: str
    files: list[Path] = field(default_factory=list)
    wall_s: float = 0.0

    def policy_rows(self) -> list[dict[str, Any]]:
        """Per trained policy and scenario: its power and its ratios to the references (JSON-able)."""
        rows = []
        for sc in self.evaluation.scenarios:
            for a in sc.agents:
                if a.agent in self.labels:
                    rows.append(
                        {
                            "policy": a.agent,
                            "scenario": sc.label,
                            "p_dis_w": a.power.mean,
                            "ratio_best_constant": a.ratio_best_constant.mean,
                            "ratio_optimum": None if a.ratio_optimum is None else a.ratio_optimum.mean,
                        }
                    )
        return rows


def suite_training_configs(
    suite: Any,
    algo: str = "ppo",
    quick: bool = False,
    seed: int = 0,
    timesteps: int | None = None,
    n_envs: int | None = None,
    hyperparams: str | Path | None = None,
    device: str = "cpu",
) -> list[TrainConfig]:
    """The training config of each ``train:`` scenario of ``suite`` (ValueError if it has none)."""
    if not suite.train:
        raise ValueError(
            f"suite {suite.name} has no train: section; compare --suite needs the scenarios to train on "
            "(see frictiongym/eval/suites/frequency.yml)"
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
        )
        for scenario in suite.train
    ]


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
    quiet: bool = False,
    figures: bool = True,
    baselines: Sequence[str] | None = None,
    optimum: bool = True,
) -> SuiteCompareResult:
    """Train the suite's generalists, evaluate them with the baselines on every scenario of the
    suite, and write the report (see the module docstring)."""
    from frictiongym.agents.cache import TuningCache
    from frictiongym.agents.registry import make_agent
    from frictiongym.eval.evaluate import evaluate
    from frictiongym.eval.report import format_table, suite_summary, write_results

    specs = baseline_specs(baselines)
    configs = suite_training_configs(suite, algo, quick, seed, timesteps, n_envs, hyperparams, device)
    settings = evaluation_settings(quick, device, optimum)
    t0 = time.monotonic()
    root = RunDir.create(out, name or f"compare_{suite.name}_{time.strftime('%Y%m%d-%H%M%S')}").path
    trainings: list[TrainResult] = []
    agents: list[Any] = list(specs)
    labels: list[str] = []
    for k, config in enumerate(configs):
        run_name = f"{k}_{config.env_id.split('/')[-1]}"
        if not quiet:
            print(
                f"frictiongym compare: training {algo} on {config.scenario.label} "
                f"({config.total_timesteps} frames, seed {config.seed})"
            )
        tr = train(config, out=root / "train", name=run_name, quiet=quiet)
        if tr.interrupted:
            raise KeyboardInterrupt(f"training {run_name} interrupted; its model is in {tr.run.path}")
        trainings.append(tr)
        agent = make_agent(f"{algo}:{tr.run.path}", device=device)
        agent.spec = f"{algo}-generalist-{k}"  # the row label (its training scenario: summary.json, report.md)
        agents.append(agent)
        labels.append(agent.spec)
    if not quiet:
        print(
            f"frictiongym compare: evaluating {len(agents)} agents on the {len(suite.scenarios)} scenarios of {suite.name}"
        )
    cache = TuningCache(cache_dir) if cache_dir is not None else TuningCache()
    with thread_counts(configs[0]):
        result = evaluate(agents, list(suite.scenarios), settings, cache=cache, progress=not quiet)
    files = write_results(result, root / "eval", figures=figures, suite=suite)
    table = format_table(result)
    summary = suite_summary(result, suite)
    out_result = SuiteCompareResult(
        root=root,
        suite=suite,
        trainings=trainings,
        labels=labels,
        evaluation=result,
        table=table,
        summary=summary,
        files=files,
        wall_s=time.monotonic() - t0,
    )
    data = {
        "suite": suite.name,
        "suite_version": suite.version,
        "quick": quick,
        "wall_s": out_result.wall_s,
        "policies": [
            {
                "label": label,
                "training_scenario": tr.config.scenario.to_dict(),
                "frames": int(tr.model.num_timesteps),
                "training_wall_s": tr.wall_s,
                "run": str(tr.run.path),
            }
            for label, tr in zip(labels, trainings, strict=True)
        ],
        "rows": out_result.policy_rows(),
    }
    summary_path = root / "summary.json"
    atomic_write_text(summary_path, json.dumps(data, indent=2) + "\n")
    report_path = root / "report.md"
    atomic_write_text(report_path, _report(out_result, quick))
    out_result.files += [summary_path, report_path]
    return out_result


def _report(result: SuiteCompareResult, quick: bool) -> str:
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
    w("\n## Per scenario\n\n| policy | scenario | P_dis (W) | / best constant | / optimum |\n|---|---|---|---|---|\n")
    for r in result.policy_rows():
        opt = "-" if r["ratio_optimum"] is None else f"{r['ratio_optimum']:.3f}"
        w(f"| {r['policy']} | {r['scenario']} | {r['p_dis_w']:.3f} | {r['ratio_best_constant']:.3f} | {opt} |\n")
    w(f"\n## Suite statistics\n\n```\n{result.summary}\n```\n\n## Reproduce\n\n```\n")
    seed = result.trainings[0].config.seed
    w(f"frictiongym compare --suite {result.suite.source} --seed {seed}{' --quick' if quick else ''}\n```\n")
    return out.getvalue()


__all__ = ["SuiteCompareResult", "run_suite_compare", "suite_training_configs"]
