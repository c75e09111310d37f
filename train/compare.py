"""The headline comparison: train PPO, evaluate it against the constant optimum and the
classical semi-active laws, write a report.

For each scenario (default: the ideal actuator and the paper's piezo preset, both at 80 Hz):

1. PPO is trained with the packaged hyperparameters (:mod:`frictiongym.train.trainer`, fixed
   seed) into ``ROOT/train/<scenario>``;
2. the trained model and the baselines (analytic constant optimum, best constant, the
   classical laws, the optimized open-loop schedule) are evaluated the same way by
   :func:`frictiongym.eval.evaluate.evaluate`;
3. the evaluation's table, CSV/JSON and figures (:mod:`frictiongym.eval.report`) go to
   ``ROOT/eval``, the learning curves to ``ROOT/figures``, and ``ROOT/report.md`` sums it up.

The steps are those of every experiment (:mod:`frictiongym.train.experiment`): this module gives
the plan (:func:`compare_plan`: one PPO specialist per scenario, evaluated where it was trained)
and its outputs (:class:`CompareReporter`: learning curves, the headline, the command lines).
"""

from __future__ import annotations

import io
import math
import shlex
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..envs.registration import preset_env_id
from ..envs.scenario import PRESETS
from ..eval.defaults import SCORE_DEFINITION
from .callbacks import selection_score
from .config import TrainConfig, resolve_config
from .experiment import (
    ExperimentPlan,
    ExperimentResult,
    ScenarioOutcome,
    baseline_specs,
    evaluation_settings,
    experiment_root,
    run_experiment,
)
from .run_dir import atomic_write

#: Scenarios of the comparison by preset name: the id registered for each preset alone (80 Hz,
#: the envs' default), from the registration itself, so ``compare --scenarios ideal`` and
#: ``gym.make`` of that id are one experiment.
SCENARIOS = {preset: preset_env_id(preset) for preset in sorted(PRESETS)}
DEFAULT_SCENARIOS = ("ideal", "paper")
#: --quick: frames of PPO training per scenario, copies, and held-out evaluation frequency.
QUICK_TIMESTEPS = 8192
QUICK_N_ENVS = 16
#: Held-out evaluations during a full run (frames), for the learning curve.
EVAL_FREQ = 65_536
#: Checkpoints of a full run (frames).
CHECKPOINT_FREQ = 200_000


#: The result of ``compare`` (one result type for every experiment).
CompareResult = ExperimentResult


def is_scenario_file(name: str) -> bool:
    """Whether a ``--scenarios`` entry names a scenario file (YAML or JSON) rather than a preset."""
    return Path(name).suffix.lower() in (".yml", ".yaml", ".json") and Path(name).is_file()


def training_config(
    scenario: str,
    quick: bool,
    seed: int,
    timesteps: int | None,
    n_envs: int | None,
    hyperparams: str | Path | None,
    device: str,
) -> TrainConfig:
    """The PPO config of one scenario (packaged hyperparameters unless a file is given)."""
    if scenario not in SCENARIOS and not is_scenario_file(scenario):
        raise ValueError(f"--scenarios must be among {', '.join(SCENARIOS)} or a scenario file, got {scenario!r}")
    if quick:
        timesteps = timesteps or QUICK_TIMESTEPS
        n_envs = n_envs or QUICK_N_ENVS
    steps = timesteps
    from ..envs.scenario import Scenario

    return resolve_config(
        "ppo",
        Scenario.from_env_id(SCENARIOS[scenario]) if scenario in SCENARIOS else Scenario.from_file(scenario),
        n_envs=n_envs,
        timesteps=steps,
        seed=seed,
        device=device,
        hyperparams_file=hyperparams,
        eval_freq=QUICK_TIMESTEPS // 2 if quick else EVAL_FREQ,
        eval_episodes=2 if quick else 8,
        checkpoint_freq=0 if quick else CHECKPOINT_FREQ,
    )


def compare_plan(
    scenarios: Sequence[str],
    quick: bool,
    seed: int,
    timesteps: int | None,
    n_envs: int | None,
    hyperparams: str | Path | None,
    device: str,
    baselines: Sequence[str] | None,
) -> ExperimentPlan:
    """The experiment of ``compare``: one PPO specialist per scenario (a scenario file trains into
    a folder named by its stem), evaluated on exactly the scenario it was trained on, with every
    agent also as a fraction of the scenario's best known programme."""
    if not scenarios:
        raise ValueError(f"--scenarios needs at least one of {', '.join(SCENARIOS)}")
    specs = baseline_specs(baselines)
    configs = [training_config(s, quick, seed, timesteps, n_envs, hyperparams, device) for s in scenarios]
    labels = [c.scenario.label for c in configs]
    if len(set(labels)) != len(labels):
        raise ValueError(f"--scenarios must describe distinct scenarios, got the labels {', '.join(labels)}")
    return ExperimentPlan(
        configs=configs,
        run_names=[Path(s).stem if is_scenario_file(s) else s for s in scenarios],
        labels=["ppo"] * len(configs),
        scenarios=[c.scenario for c in configs],
        baselines=specs,
        settings=evaluation_settings(quick, device, optimum=True),
        specialists=True,
        where=", ".join(c.env_id for c in configs),
    )


def run_compare(
    out: str | Path = "runs",
    name: str | None = None,
    scenarios: Sequence[str] = DEFAULT_SCENARIOS,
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
) -> ExperimentResult:
    """Train, evaluate and report (see the module docstring); returns what was written.
    ``baselines``: agent specs to compare with (default: every baseline of ``frictiongym eval``);
    ``cache_announcement``: a line printed on stderr when the tuning cache folder is first used."""
    from ..agents.cache import TuningCache

    plan = compare_plan(scenarios, quick, seed, timesteps, n_envs, hyperparams, device, baselines)
    t0 = time.monotonic()
    root = experiment_root(out, name, "compare")
    options = (quick, timesteps, n_envs, hyperparams, device, cache_dir, baselines, figures)
    cache = TuningCache(cache_dir, announce=cache_announcement)
    return run_experiment(plan, root, CompareReporter(*options), cache, quiet=quiet, figures=figures, t0=t0)


@dataclass
class CompareReporter:
    """``compare``'s outputs: learning curves, report.md with the headline, summary.json."""

    quick: bool
    timesteps: int | None
    n_envs: int | None
    hyperparams: str | Path | None
    device: str
    cache_dir: str | Path | None
    baselines: Sequence[str] | None
    figures_on: bool

    def figures(self, result: ExperimentResult) -> list[Path]:
        folder = result.root / "figures"
        return [
            learning_curve(o, folder / f"learning_curve_{o.name}.png")
            for o in result.outcomes
            if o.training.evaluations
        ]

    def reproduce(self, result: ExperimentResult) -> list[str]:
        options = (self.timesteps, self.n_envs, self.hyperparams, self.device, self.cache_dir, self.baselines)
        return reproduce_lines(result.outcomes, result.root, self.quick, *options, self.figures_on)

    def summary(self, result: ExperimentResult) -> dict[str, Any]:
        return {"quick": self.quick, "wall_s": result.wall_s, "scenarios": [o.headline() for o in result.outcomes]}

    def report(self, result: ExperimentResult) -> str:
        return markdown_report(result, quick=self.quick)


# ---------------------------------------------------------------------- figures
def learning_curve(outcome: ScenarioOutcome, path: Path) -> Path:
    """Held-out P_dis (W) against training frames, with the evaluation's references.

    PPO's held-out mean with a band of +- one standard deviation over the held-out episodes;
    each reference (analytic optimum, best constant, best classical law, open-loop schedule,
    best known programme) a labelled horizontal line, its power in W and its ratio to the best
    constant in the legend, which sits outside the axes so it never covers the curve."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import EngFormatter

    rows = outcome.training.evaluations
    ev = outcome.evaluation
    fig = Figure(figsize=(6.0, 4.0), dpi=120)  # the legend is added outside by the tight bbox
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    frames = [r["timesteps"] for r in rows]
    # the measured score, as the references (rows written before 0.3 have P_dis only)
    mean = [selection_score(r) for r in rows]
    std = [r.get("score_std_w", r.get("p_dis_std_w", 0.0)) for r in rows]
    ax.fill_between(
        frames,
        [m - s for m, s in zip(mean, std, strict=True)],
        [m + s for m, s in zip(mean, std, strict=True)],
        color="C3",
        alpha=0.18,
        linewidth=0,
        label="PPO, +- 1 std over episodes",
    )
    ax.plot(frames, mean, "o-", color="C3", markersize=4, zorder=3, label="PPO, held-out mean")
    best_constant = float(ev.best_constant["power"])
    refs = [("analytic optimum (Eq. 16)", float(ev.analytic["power"]), "C0", ":")] if ev.analytic else []
    refs.append(("best constant", best_constant, "C0", "--"))
    if ev.clairvoyant is not None:
        refs.append(("clairvoyant (best found)", float(ev.clairvoyant["power"]), "C4", "-."))
    best = outcome.best_classical()
    if best is not None:
        refs.append((f"best classical law ({best.agent})", best.power.mean, "C2", "--"))
    open_loop = outcome.agent("open-loop")
    if open_loop is not None:
        refs.append(("open-loop schedule", open_loop.power.mean, "C1", "-."))
    if ev.optimum is not None:
        refs.append(("best known programme", float(ev.optimum["power"]), "k", "-"))
    for label, value, color, style in refs:
        ax.axhline(
            value,
            color=color,
            linestyle=style,
            linewidth=1.2,
            label=f"{label}: {value:.2f} W, {value / best_constant:.3f}x",
        )
    ax.xaxis.set_major_formatter(EngFormatter(sep=""))
    ax.set_xlim(left=0)
    ax.set_xlabel("training frames, all env copies")
    ax.set_ylabel("held-out mean score (W)")
    # the time base of the report's headline: the frames and wall time of the whole training run
    tr = outcome.training
    ax.set_title(
        f"{ev.label}: PPO learning curve ({int(tr.model.num_timesteps)} frames in {tr.wall_s:.0f} s)", fontsize=10
    )
    ax.grid(alpha=0.3)
    ax.legend(
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
        borderaxespad=0.0,
        fontsize=7,
        frameon=False,
        title="the references: score (W), ratio to the best constant",
        title_fontsize=7,
        alignment="left",
    )
    buf = io.BytesIO()
    # bbox "tight": the legend outside the axes and the labels are never clipped
    fig.savefig(buf, format="png", bbox_inches="tight", pad_inches=0.08)
    return atomic_write(path, lambda p: p.write_bytes(buf.getvalue()))


# ---------------------------------------------------------------------- report
def _fmt(value: float | None, spec: str = ".3f") -> str:
    return "-" if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, spec)


def markdown_report(result: ExperimentResult, quick: bool) -> str:
    """``report.md``: headline, per-scenario tables, figures, training settings, reproduction."""
    from .config import _versions

    out = io.StringIO()
    w = out.write
    w("# frictiongym compare: PPO against the constant optimal normal force\n\n")
    w(
        f"frictiongym {_versions()['frictiongym']}, {time.strftime('%Y-%m-%d %H:%M')}, total wall time {result.wall_s:.0f} s"
    )
    w(" (**--quick smoke budget: the figures are not meaningful**)" if quick else "")
    w(".\n\n## Headline\n\n")
    w(
        "| scenario | PPO score (W) | / best known | / bound | / best constant | / analytic optimum | / best classical law | / open-loop schedule | training |\n"
    )
    w("|---|---|---|---|---|---|---|---|---|\n")
    for o in result.outcomes:
        h = o.headline()
        best = f"{_fmt(h['ratio_best_classical'])} ({h['best_classical']})" if h["best_classical"] else "-"
        w(
            f"| {h['scenario']} | {_fmt(h['ppo_score_w'])} +- {_fmt(h['ppo_score_ci95_w'])} | {_fmt(h['ratio_optimum'])} | {_fmt(h['ratio_bound'])} | {_fmt(h['ratio_best_constant'])} | "
            f"{_fmt(h['ratio_analytic'])} | {best} | {_fmt(h['ratio_open_loop'])} | "
            f"{h['training_frames']} frames in {h['training_wall_s']:.0f} s ({h['training_frames_per_s']:.0f} frames/s) |\n"
        )
    st = result.evaluation.settings
    w(
        f"\nEvaluation: {st.n_episodes} episodes per agent ({len(st.seeds)} seeds x {st.episodes}), {st.episode_duration:g} s each "
        f"from rest, the first {st.transient:g} s not measured; +- is the {int(round(100 * st.confidence))} % Student-t half-width. "
        "The best constant is searched on the simulator; the analytic optimum is the paper's harmonic balance (Eq. 14-16).\n\n"
        f"{SCORE_DEFINITION}\n\n"
    )
    for o in result.outcomes:
        ev = o.evaluation
        w(f"## {ev.label} ({o.env_id})\n\n")
        w(
            "| agent | score (W) | / best known | / bound | / analytic | / best constant | x_rms (µm) | F_f rms (N) | F_N mean (N) | a/F |\n"
        )
        w("|---|---|---|---|---|---|---|---|---|---|\n")
        for a in ev.agents:
            label = "ppo (this run)" if a.agent.split(":")[0] == "ppo" else a.agent
            w(
                f"| {label} | {a.power.mean:.3f} +- {_fmt(a.power.half_width)} | "
                f"{_fmt(None if a.ratio_optimum is None else a.ratio_optimum.mean)} | "
                f"{_fmt(None if a.ratio_bound is None else a.ratio_bound.mean)} | "
                f"{_fmt(None if a.ratio_analytic is None else a.ratio_analytic.mean)} | "
                f"{a.ratio_best_constant.mean:.3f} | {a.x_rms.mean() * 1e6:.1f} | {a.f_fric_rms.mean():.2f} | "
                f"{a.f_n_mean.mean():.1f} | {a.a_over_f:.3f} |\n"
            )
        w("\n")
        for f in sorted(p for p in result.files if p.suffix == ".png" and _belongs(p, o)):
            w(f"![{f.stem}]({f.relative_to(result.root).as_posix()})\n\n")
        cfg = o.training.config
        hp = ", ".join(f"{k}={v}" for k, v in cfg.hyperparams.items())
        w(
            f"Training: PPO, {cfg.n_envs} env copies, {cfg.trained_frames} frames"
            + (
                ""
                if cfg.trained_frames == cfg.total_timesteps
                else f" (a budget of {cfg.total_timesteps}, rounded up to whole rollouts)"
            )
            + f", seed {cfg.seed}, "
            f"VecNormalize {cfg.normalize}, {hp}. Run folder: `{o.training.run.path.relative_to(result.root).as_posix()}`.\n\n"
        )
    w("## Reproduce\n\n")
    w(
        "From the folder `compare` was run in: the comparison itself (a new folder, with the same training "
        "budget), then each scenario's evaluation of the same agents, the trained model read from its run "
        "folder, into `reproduce/<scenario>`.\n\n```\n"
    )
    for line in result.reproduce:
        w(line + "\n")
    w("```\n")
    return out.getvalue()


def reproduce_lines(
    outcomes: Sequence[ScenarioOutcome],
    root: Path,
    quick: bool,
    timesteps: int | None,
    n_envs: int | None,
    hyperparams: str | Path | None,
    device: str,
    cache_dir: str | Path | None,
    baselines: Sequence[str] | None,
    figures: bool,
) -> list[str]:
    """The report's command lines, runnable as printed: ``frictiongym compare`` with the
    scenarios, seed and the training budget used (frames and env copies, written out whenever
    every scenario had the same), and per scenario ``frictiongym eval`` of the same agents with
    the same evaluation settings and tuning cache."""
    q = shlex.quote
    configs = [o.training.config for o in outcomes]
    cmd = ["frictiongym", "compare", "--scenarios", *(o.name for o in outcomes), "--seed", str(configs[0].seed)]
    if quick:
        cmd.append("--quick")
    budget = {c.total_timesteps for c in configs}
    copies = {c.n_envs for c in configs}
    if timesteps is not None or len(budget) == 1:
        cmd += ["--timesteps", str(timesteps if timesteps is not None else budget.pop())]
    if n_envs is not None or len(copies) == 1:
        cmd += ["--n-envs", str(n_envs if n_envs is not None else copies.pop())]
    if hyperparams is not None:
        cmd += ["--hyperparams", str(hyperparams)]
    if baselines is not None:
        cmd += ["--agents", *baselines]
    if device != "cpu":
        cmd += ["--device", device]
    cmd += ["--out", str(root.parent)]
    cache = ["--no-cache"] if cache_dir is None else ["--cache-dir", str(cache_dir)]
    lines = [" ".join(q(c) for c in [*cmd, *cache])]
    for o in outcomes:
        agents = [a.agent for a in o.evaluation.agents if a is not o.ppo] + [f"ppo:{o.training.run.path}"]
        ev = ["frictiongym", "eval", "--env", o.env_id, "--agents", *agents, "--optimum"]
        ev += ["--quick"] if quick else []
        ev += ["--device", device] if device != "cpu" else []
        ev += [*cache, "--out", str(root / "reproduce" / o.name)]
        ev += [] if figures else ["--no-figures"]
        lines.append(" ".join(q(c) for c in ev))
    return lines


def _belongs(path: Path, outcome: ScenarioOutcome) -> bool:
    from ..eval.figures import slug

    return path.stem.endswith(slug(outcome.evaluation.label)) or path.stem == f"learning_curve_{outcome.name}"
