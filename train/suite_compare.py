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
from .trainer import TrainResult, load_model, resume, thread_counts, train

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
    command: str = ""  # the compare --suite line that reproduces it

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
                            # scenarios without the single tone (in-sample references)
                            "ratio_best_classical": None
                            if a.ratio_best_classical is None
                            else a.ratio_best_classical.mean,
                            "ratio_clairvoyant": None if a.ratio_clairvoyant is None else a.ratio_clairvoyant.mean,
                        }
                    )
        return rows


class Specialists:
    """One table row made of one trained agent per scenario: a factory ``scenario -> agent``
    (:func:`frictiongym.eval.evaluate.build_agent`) that hands each scenario its own specialist,
    keyed by the scenario's label; a scenario without one is :class:`AgentDoesNotFit`."""

    def __init__(self, label: str, agents: dict[str, Any]) -> None:
        self.spec = label
        self.agents = dict(agents)

    def __call__(self, scenario: Any) -> Any:
        from frictiongym.agents.base import AgentDoesNotFit

        agent = self.agents.get(scenario.label)
        if agent is None:
            raise AgentDoesNotFit(f"{self.spec} has no specialist trained on {scenario.label}")
        return agent


def policy_label(algo: str, frame_stack: int = 1) -> str:
    """The row label of a policy variant: ``ppo``, ``ppo-stack8``, ``ppo_lstm``."""
    return algo + (f"-stack{frame_stack}" if frame_stack > 1 else "")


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
            frame_stack=frame_stack,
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
    cache_announcement: str | None = None,
    quiet: bool = False,
    figures: bool = True,
    baselines: Sequence[str] | None = None,
    optimum: bool = True,
    frame_stack: int | None = None,
    resume_root: bool = False,
) -> SuiteCompareResult:
    """Train the suite's generalists (or, with ``train: each``, its specialists), evaluate them
    with the baselines on every scenario of the suite, and write the report (see the module
    docstring). ``resume_root``: continue the comparison folder ``out/name`` of an earlier call
    (after Ctrl-C, say): finished trainings are reused, interrupted ones resumed from their last
    checkpoint, the rest trained. ``cache_announcement``: a line printed on stderr when the tuning
    cache folder is first used."""
    from frictiongym.agents.cache import TuningCache
    from frictiongym.agents.registry import make_agent
    from frictiongym.eval.evaluate import evaluate
    from frictiongym.eval.report import format_table, suite_summary, write_results

    specs = baseline_specs(baselines, suite.scenarios)
    configs = suite_training_configs(suite, algo, quick, seed, timesteps, n_envs, hyperparams, device, frame_stack)
    settings = evaluation_settings(quick, device, optimum)
    t0 = time.monotonic()
    if resume_root:
        if not name or not (Path(out) / name).is_dir():
            raise ValueError(f"--resume needs --name of an existing comparison folder in {str(out)!r}")
        root = Path(out) / name
    else:
        root = RunDir.create(out, name or f"compare_{suite.name}_{time.strftime('%Y%m%d-%H%M%S')}").path
    trainings: list[TrainResult] = []
    agents: list[Any] = list(specs)
    labels: list[str] = []
    specialists: dict[str, Any] = {}
    for k, config in enumerate(configs):
        run_name = f"{k}_{config.env_id.split('/')[-1]}"
        if not quiet:
            print(
                f"frictiongym compare: training {algo} on {config.scenario.label} "
                f"({config.total_timesteps} frames, seed {config.seed})"
            )
        tr = _train_or_reuse(config, root / "train", run_name, quiet, resume_root)
        if tr.interrupted:
            raise KeyboardInterrupt(f"training {run_name} interrupted; its model is in {tr.run.path}")
        trainings.append(tr)
        agent = make_agent(f"{algo}:{tr.run.path}", device=device)
        if suite.train_each:
            agent.spec = policy_label(algo, config.frame_stack)
            specialists[config.scenario.label] = agent
            labels.append(agent.spec)
            continue
        # the row label (its training scenario: summary.json, report.md)
        agent.spec = f"{policy_label(algo, config.frame_stack)}-generalist-{k}"
        agents.append(agent)
        labels.append(agent.spec)
    if specialists:
        agents.append(Specialists(labels[0], specialists))
    if not quiet:
        print(
            f"frictiongym compare: evaluating {len(agents)} agents on the {len(suite.scenarios)} scenarios of {suite.name}"
        )
    cache = TuningCache(cache_dir, announce=cache_announcement)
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
        command=reproduce_command(suite, algo, quick, seed, timesteps, n_envs, hyperparams, frame_stack, baselines),
    )
    data = {
        "suite": suite.name,
        "suite_version": suite.version,
        "quick": quick,
        "command": out_result.command,
        "wall_s": out_result.wall_s,
        "policies": [
            {
                "label": label,
                "training_scenario": tr.config.scenario.to_dict(),
                "frames": int(tr.model.num_timesteps),
                "training_wall_s": tr.wall_s,
                "run": str(tr.run.path),
                "frame_stack": tr.config.frame_stack,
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


def _train_or_reuse(config: TrainConfig, out: Path, name: str, quiet: bool, reuse: bool) -> TrainResult:
    """Train ``config`` into ``out/name``; with ``reuse``, a finished run there is loaded and an
    interrupted one resumed, provided it was started with the same settings."""
    path = out / name
    if not (reuse and (path / "config.yaml").is_file()):
        return train(config, out=out, name=name, quiet=quiet)
    run = RunDir.open(path)
    saved = TrainConfig.from_yaml(run.config)
    fields = ("algo", "total_timesteps", "seed", "n_envs", "frame_stack", "policy", "hyperparams", "normalize")
    differ = [f for f in fields if getattr(saved, f) != getattr(config, f)]
    if saved.scenario.to_dict() != config.scenario.to_dict():
        differ.append("scenario")
    if differ:
        raise ValueError(
            f"--resume: {str(path)!r} was trained with other settings ({', '.join(differ)}); start a new --name"
        )
    status = run.read_status()
    if status.get("state") == "finished" and run.model.is_file():
        if not quiet:
            print(f"frictiongym compare: reusing the finished training {path}")
        model = load_model(saved.algo, run.model, device=saved.device)
        wall = float(status.get("wall_s") or 0.0)
        return TrainResult(run=run, model=model, config=saved, timesteps=0, interrupted=False, wall_s=wall)
    if run.last_checkpoint() is not None:
        return resume(path, quiet=quiet)
    import shutil

    shutil.rmtree(path)  # started but no checkpoint yet: nothing to keep
    return train(config, out=out, name=name, quiet=quiet)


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
    from frictiongym.eval.suites import suite_argument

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
