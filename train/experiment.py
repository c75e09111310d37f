"""The one experiment pipeline: train policies, evaluate them with baselines, tabulate, report.

``frictiongym compare`` (:mod:`.compare`), ``compare --suite`` (:mod:`.suite_compare`) and the
sweep's trials (:mod:`.sweep`) all run these steps:

1. :func:`train_policies`: one training per :class:`~frictiongym.train.config.TrainConfig` into
   ``ROOT/train/<run name>`` (a finished run reused, an interrupted one resumed, with ``reuse``),
   each trained model loaded as an agent labelled for the table;
2. :func:`evaluate_agents`: the baselines and the policies evaluated together
   (:func:`frictiongym.eval.evaluate.evaluate`) on the scenarios, with the training's thread
   settings: a *generalist* acts in every scenario it fits, *specialists* (:class:`Specialists`,
   one per scenario, sharing one table row) each in its own scenario;
3. :func:`write_evaluation`: the evaluation's CSV/JSON, figures and text table (``ROOT/eval``);
4. the command's :class:`Reporter` adds its figures, ``summary.json`` and ``report.md``.

:func:`run_experiment` chains them for an :class:`ExperimentPlan`; :class:`ExperimentResult` is
what every command gets back.
"""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from ..eval.aggregate import CLASSICAL_LAWS
from .config import TrainConfig
from .run_dir import RunDir, atomic_write_text
from .trainer import TrainResult, load_model, resume, thread_counts, train

#: The settings a reused run must share with the requested training (``--resume``).
REUSE_FIELDS = ("algo", "total_timesteps", "seed", "n_envs", "frame_stack", "policy", "hyperparams", "normalize")


# ---------------------------------------------------------------------- what is compared
def baseline_specs(baselines: Sequence[str] | None, scenarios: Sequence[Any] = ()) -> list[str]:
    """The baselines to compare with (default: every baseline of ``frictiongym eval``, or where
    none of ``scenarios`` has the single tone the ones that fit other excitations); a model
    spec is refused, the compared policies are trained here."""
    from ..agents.registry import ALGORITHMS, parse_spec
    from ..eval.defaults import DEFAULT_AGENTS, DEFAULT_BROADBAND_AGENTS

    broadband = bool(scenarios) and not any(sc.is_tone for sc in scenarios)
    default = DEFAULT_BROADBAND_AGENTS if broadband else DEFAULT_AGENTS
    specs = list(default if baselines is None else baselines)
    for spec in specs:
        if parse_spec(spec).name in ALGORITHMS:
            raise ValueError(f"--agents takes baselines only (the policies are trained here), got {spec!r}")
    return specs


def evaluation_settings(quick: bool, device: str, optimum: bool) -> Any:
    """The evaluation settings of a comparison (``--quick``: the smoke-test budget)."""
    from ..eval.defaults import QUICK_SETTINGS
    from ..eval.evaluate import EvalSettings

    if quick:
        return EvalSettings(**QUICK_SETTINGS, quick=True, device=device, optimum=optimum)
    return EvalSettings(device=device, optimum=optimum)


def policy_label(algo: str, frame_stack: int = 1) -> str:
    """The row label of a policy variant: ``ppo``, ``ppo-stack8``, ``ppo_lstm``."""
    return algo + (f"-stack{frame_stack}" if frame_stack > 1 else "")


class Specialists:
    """One table row made of one trained agent per scenario: a factory ``scenario -> agent``
    (:func:`frictiongym.eval.evaluate.build_agent`) that hands each scenario its own specialist,
    keyed by the scenario's label; a scenario without one is :class:`AgentDoesNotFit`."""

    def __init__(self, label: str, agents: dict[str, Any]) -> None:
        self.spec = label
        self.agents = dict(agents)

    def __call__(self, scenario: Any) -> Any:
        from ..agents.base import AgentDoesNotFit

        agent = self.agents.get(scenario.label)
        if agent is None:
            raise AgentDoesNotFit(f"{self.spec} has no specialist trained on {scenario.label}")
        return agent


@dataclass
class ExperimentPlan:
    """What one experiment trains and where it evaluates (built by the command)."""

    #: one training per config, into ``ROOT/train/<run name>``, its row labelled ``labels[k]``
    configs: list[TrainConfig]
    run_names: list[str]
    labels: list[str]
    #: the evaluated scenarios
    scenarios: list[Any]
    baselines: list[str]
    settings: Any  # frictiongym.eval.evaluate.EvalSettings
    #: True: policy k is the specialist of ``configs[k].scenario`` (one row, :class:`Specialists`);
    #: False: each policy is a generalist evaluated on every scenario it fits
    specialists: bool
    #: the progress line's name for the scenarios ("frictiongym/FrictionDamperIdeal-v0", "the 5 scenarios of frequency")
    where: str
    suite: Any = None  # frictiongym.eval.suites.Suite of ``compare --suite``


@dataclass
class TrainedPolicy:
    """One trained policy: its row label, its training and the agent that plays it."""

    label: str
    run_name: str
    training: TrainResult
    agent: Any


@dataclass
class ScenarioOutcome:
    """One scenario's evaluation seen from the policy trained on it (``compare``'s headline)."""

    name: str
    env_id: str
    training: TrainResult
    evaluation: Any  # frictiongym.eval.evaluate.ScenarioResult

    def agent(self, prefix: str) -> Any:
        """The AgentResult whose spec starts with ``prefix`` (None if absent)."""
        return next((a for a in self.evaluation.agents if a.agent.split(":")[0] == prefix), None)

    @property
    def ppo(self) -> Any:
        return self.agent("ppo")

    def best_classical(self) -> Any:
        laws = [a for a in (self.agent(n) for n in CLASSICAL_LAWS) if a is not None]
        return max(laws, key=lambda a: a.power.mean) if laws else None

    def headline(self) -> dict[str, Any]:
        """PPO's power and ratios to the references (JSON-able)."""
        ppo = self.ppo
        best = self.best_classical()
        open_loop = self.agent("open-loop")
        ref = self.evaluation
        return {
            "scenario": ref.label,
            "env_id": self.env_id,
            "ppo_score_w": ppo.power.mean,
            "ppo_score_ci95_w": ppo.power.half_width,
            "ppo_p_dis_w": float(ppo.p_dis.mean()),
            "analytic_p_dis_w": float(ref.analytic["power"]) if ref.analytic else None,
            "best_constant_p_dis_w": float(ref.best_constant["power"]),
            "ratio_best_constant": ppo.ratio_best_constant.mean,
            "ratio_analytic": None if ppo.ratio_analytic is None else ppo.ratio_analytic.mean,
            "best_classical": None if best is None else best.agent,
            "best_classical_p_dis_w": None if best is None else best.power.mean,
            "ratio_best_classical": None if best is None else ppo.power.mean / best.power.mean,
            "optimum_p_dis_w": None if ref.optimum is None else float(ref.optimum["power"]),  # 0.2 name
            "best_known_w": None if ref.optimum is None else float(ref.optimum["power"]),
            "bound_w": None if ref.optimum is None else float(ref.optimum["power_bound"]),
            "ratio_optimum": None if ppo.ratio_optimum is None else ppo.ratio_optimum.mean,
            "ratio_best_known": None if ppo.ratio_optimum is None else ppo.ratio_optimum.mean,
            "ratio_bound": None if ppo.ratio_bound is None else ppo.ratio_bound.mean,
            "open_loop_p_dis_w": None if open_loop is None else open_loop.power.mean,
            "ratio_open_loop": None if open_loop is None else ppo.power.mean / open_loop.power.mean,
            "training_frames": int(self.training.model.num_timesteps),
            "training_wall_s": self.training.wall_s,
            "training_frames_per_s": self.training.frames_per_second,
            "run": str(self.training.run.path),
        }


@dataclass
class ExperimentResult:
    """What an experiment trained, measured and wrote (``compare`` and ``compare --suite``)."""

    root: Path
    policies: list[TrainedPolicy]
    evaluation: Any  # frictiongym.eval.evaluate.EvalResult
    table: str
    files: list[Path] = field(default_factory=list)
    wall_s: float = 0.0
    #: shell command lines that rebuild the experiment (first) and re-evaluate its agents
    reproduce: list[str] = field(default_factory=list)
    suite: Any = None
    #: the suite aggregates as text (``compare --suite``; empty otherwise)
    summary: str = ""

    @property
    def trainings(self) -> list[TrainResult]:
        return [p.training for p in self.policies]

    @property
    def labels(self) -> list[str]:
        """The row label of each trained policy."""
        return [p.label for p in self.policies]

    @property
    def command(self) -> str:
        """The command line that trains the same policies again."""
        return self.reproduce[0] if self.reproduce else ""

    @property
    def outcomes(self) -> list[ScenarioOutcome]:
        """Per evaluated scenario, the specialist trained on it (in training order)."""
        by_label = {sc.label: sc for sc in self.evaluation.scenarios}
        return [
            ScenarioOutcome(
                p.run_name, p.training.config.env_id, p.training, by_label[p.training.config.scenario.label]
            )
            for p in self.policies
            if p.training.config.scenario.label in by_label
        ]

    def policy_rows(self) -> list[dict[str, Any]]:
        """Per trained policy and scenario: its power and its ratios to the references (JSON-able)."""
        labels = set(self.labels)
        return [
            {
                "policy": a.agent,
                "scenario": sc.label,
                "p_dis_w": a.power.mean,
                "ratio_best_constant": a.ratio_best_constant.mean,
                "ratio_optimum": _mean(a.ratio_optimum),
                # scenarios without the single tone (in-sample references)
                "ratio_best_classical": _mean(a.ratio_best_classical),
                "ratio_clairvoyant": _mean(a.ratio_clairvoyant),
            }
            for sc in self.evaluation.scenarios
            for a in sc.agents
            if a.agent in labels
        ]

    def __repr__(self) -> str:  # short: the table, files and results are in the fields
        return (
            f"ExperimentResult(root={str(self.root)!r}, policies={self.labels!r}, "
            f"files={len(self.files)}, wall_s={self.wall_s:.1f})"
        )


def _mean(stat: Any) -> float | None:
    return None if stat is None else stat.mean


class Reporter(Protocol):
    """A command's own outputs on top of the evaluation's: figures, command lines, summary, report."""

    def figures(self, result: ExperimentResult) -> list[Path]: ...

    def reproduce(self, result: ExperimentResult) -> list[str]: ...

    def summary(self, result: ExperimentResult) -> dict[str, Any]: ...

    def report(self, result: ExperimentResult) -> str: ...


# ---------------------------------------------------------------------- the steps
def experiment_root(out: str | Path, name: str | None, default: str, reuse: bool = False) -> Path:
    """The experiment folder: a new ``out/name`` (``name`` defaults to ``<default>_<time>``), or
    with ``reuse`` the existing one to continue."""
    if reuse:
        if not name or not (Path(out) / name).is_dir():
            raise ValueError(f"--resume needs --name of an existing comparison folder in {str(out)!r}")
        return Path(out) / name
    return RunDir.create(out, name or f"{default}_{time.strftime('%Y%m%d-%H%M%S')}").path


def train_or_reuse(config: TrainConfig, out: Path, name: str, quiet: bool, reuse: bool) -> TrainResult:
    """Train ``config`` into ``out/name``; with ``reuse``, a finished run there is loaded and an
    interrupted one resumed, provided it was started with the same settings."""
    path = out / name
    if not (reuse and (path / "config.yaml").is_file()):
        return train(config, out=out, name=name, quiet=quiet)
    run = RunDir.open(path)
    saved = TrainConfig.from_yaml(run.config)
    differ = [f for f in REUSE_FIELDS if getattr(saved, f) != getattr(config, f)]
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
    shutil.rmtree(path)  # started but no checkpoint yet: nothing to keep
    return train(config, out=out, name=name, quiet=quiet)


def train_policies(plan: ExperimentPlan, root: Path, quiet: bool, reuse: bool = False) -> list[TrainedPolicy]:
    """Step 1: train (or reuse) every policy of ``plan`` under ``root/train``, each loaded as an
    agent whose spec is its row label; KeyboardInterrupt where a training was interrupted."""
    from ..agents.registry import make_agent

    policies = []
    for config, run_name, label in zip(plan.configs, plan.run_names, plan.labels, strict=True):
        if not quiet:
            print(
                f"frictiongym compare: training {config.algo} on {config.scenario.label} "
                f"({config.trained_frames} frames, seed {config.seed})"
            )
        tr = train_or_reuse(config, root / "train", run_name, quiet, reuse)
        if tr.interrupted:
            raise KeyboardInterrupt(f"training {run_name} interrupted; its model is in {tr.run.path}")
        agent = make_agent(f"{config.algo}:{tr.run.path}", device=config.device)
        agent.spec = label  # the row label; the model lives in ROOT/train/<run name>
        policies.append(TrainedPolicy(label, run_name, tr, agent))
    return policies


def evaluate_agents(
    agents: Sequence[Any], scenarios: Sequence[Any], settings: Any, config: TrainConfig, cache: Any, quiet: bool
) -> Any:
    """Step 2: :func:`frictiongym.eval.evaluate.evaluate` of ``agents`` on ``scenarios`` with the
    thread settings of the training ``config`` (the batched kernel runs in this process)."""
    from ..eval.evaluate import evaluate

    with thread_counts(config):
        return evaluate(list(agents), list(scenarios), settings, cache=cache, progress=not quiet)


def plan_agents(plan: ExperimentPlan, policies: Sequence[TrainedPolicy]) -> list[Any]:
    """The evaluated agents: the baselines, then the generalists or the one row of specialists."""
    if not plan.specialists:
        return [*plan.baselines, *(p.agent for p in policies)]
    own = {p.training.config.scenario.label: p.agent for p in policies}
    return [*plan.baselines, Specialists(policies[0].label, own)] if policies else list(plan.baselines)


def write_evaluation(result: Any, folder: Path, figures: bool, suite: Any = None) -> tuple[list[Path], str]:
    """Step 3: the evaluation's files (:func:`frictiongym.eval.report.write_results`) and its table."""
    from ..eval.report import format_table, write_results

    return write_results(result, folder, figures=figures, suite=suite), format_table(result)


def write_reports(result: ExperimentResult, reporter: Reporter, report_first: bool) -> None:
    """Step 4: the reporter's ``summary.json`` and ``report.md`` into the experiment folder, in
    the order the command has always listed them in ``files``."""
    summary = result.root / "summary.json"
    report = result.root / "report.md"
    atomic_write_text(report, reporter.report(result))
    atomic_write_text(summary, json.dumps(reporter.summary(result), indent=2) + "\n")
    result.files += [report, summary] if report_first else [summary, report]


def run_experiment(
    plan: ExperimentPlan,
    root: Path,
    reporter: Reporter,
    cache: Any,
    quiet: bool = False,
    figures: bool = True,
    reuse: bool = False,
    t0: float | None = None,
) -> ExperimentResult:
    """Train, evaluate, tabulate and report ``plan`` into ``root`` (see the module docstring)."""
    t0 = time.monotonic() if t0 is None else t0
    policies = train_policies(plan, root, quiet, reuse)
    agents = plan_agents(plan, policies)
    if not quiet:
        print(f"frictiongym compare: evaluating {len(agents)} agents on {plan.where}")
    evaluation = evaluate_agents(agents, plan.scenarios, plan.settings, plan.configs[0], cache, quiet)
    files, table = write_evaluation(evaluation, root / "eval", figures, plan.suite)
    result = ExperimentResult(root, policies, evaluation, table, files, suite=plan.suite)
    if figures:
        result.files += reporter.figures(result)
    if plan.suite is not None:
        from ..eval.report import suite_summary

        result.summary = suite_summary(evaluation, plan.suite)
    result.wall_s = time.monotonic() - t0
    result.reproduce = reporter.reproduce(result)
    write_reports(result, reporter, report_first=plan.suite is None)
    return result


__all__ = [
    "ExperimentPlan",
    "ExperimentResult",
    "Reporter",
    "ScenarioOutcome",
    "Specialists",
    "TrainedPolicy",
    "baseline_specs",
    "evaluate_agents",
    "evaluation_settings",
    "experiment_root",
    "policy_label",
    "run_experiment",
    "train_or_reuse",
    "train_policies",
    "write_evaluation",
]
