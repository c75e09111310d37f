"""The evaluation's table (text), CSV and JSON files.

Files written by :func:`write_results` (all atomically, temporary file + ``os.replace``):

* ``results.csv``: one row per scenario and agent (the table's figures, SI units plus um);
* ``episodes.csv``: one row per episode (seed, episode, P_dis, P_inj, x_rms, F_f rms, F_N);
* ``results.json``: settings, per scenario its parameters, analytic optimum, best constant
  and constant sweep, and per agent its summary, description (gains) and timings;
* ``figures/*.png`` (see :mod:`frictiongym.eval.figures`) unless ``figures=False``.
"""

from __future__ import annotations

import csv
import io
import math
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..envs.core.certificates import passive_ceiling
from ..envs.io import atomic_write_json, atomic_write_text
from .evaluate import AgentResult, EvalResult, ScenarioResult
from .statistics import mean_ci

SUMMARY_COLUMNS = (
    "scenario",
    "agent",
    "score_w",
    "score_ci95_w",
    "p_dis_w",
    "p_dis_ci95_w",
    "stored_energy_drop_j",
    "ratio_analytic",
    "ratio_analytic_ci95",
    "ratio_best_constant",
    "ratio_best_constant_ci95",
    "ratio_best_known",
    "ratio_best_known_ci95",
    "ratio_bound",
    "ratio_optimum",
    "ratio_optimum_ci95",
    "ratio_best_classical",
    "ratio_best_classical_ci95",
    "ratio_clairvoyant",
    "ratio_clairvoyant_ci95",
    "x_rms_um",
    "f_fric_rms_n",
    "f_n_mean_n",
    "a_over_f",
    "n_episodes",
    "setup_time_s",
    "eval_time_s",
    "warning",
)
EPISODE_COLUMNS = (
    "scenario",
    "agent",
    "seed",
    "episode",
    "score_w",
    "p_dis_w",
    "stored_energy_drop_j",
    "p_inj_w",
    "x_rms_um",
    "f_fric_rms_n",
    "f_n_mean_n",
    "saturated_fraction",
)


def _ci(x: float | None) -> Any:
    return "" if x is None else x


def summary_row(scenario: ScenarioResult, a: AgentResult) -> dict[str, Any]:
    """One agent in one scenario: the score (the headline, W), the raw P_dis beside it, the
    ratios (``ratio_optimum`` is ``ratio_best_known``'s name before 0.3, kept for one release)."""
    raw = mean_ci(a.p_dis, a.power.confidence) if a.p_dis.size else a.power
    return {
        "scenario": scenario.label,
        "agent": a.agent,
        "score_w": a.power.mean,
        "score_ci95_w": _ci(a.power.half_width),
        "p_dis_w": raw.mean,
        "p_dis_ci95_w": _ci(raw.half_width),
        "stored_energy_drop_j": float(a.stored_energy_drop.mean()) if a.stored_energy_drop.size else 0.0,
        "ratio_analytic": "" if a.ratio_analytic is None else a.ratio_analytic.mean,
        "ratio_analytic_ci95": "" if a.ratio_analytic is None else _ci(a.ratio_analytic.half_width),
        "ratio_best_constant": a.ratio_best_constant.mean,
        "ratio_best_constant_ci95": _ci(a.ratio_best_constant.half_width),
        "ratio_best_known": "" if a.ratio_optimum is None else a.ratio_optimum.mean,
        "ratio_best_known_ci95": "" if a.ratio_optimum is None else _ci(a.ratio_optimum.half_width),
        "ratio_bound": "" if a.ratio_bound is None else a.ratio_bound.mean,
        "ratio_optimum": "" if a.ratio_optimum is None else a.ratio_optimum.mean,
        "ratio_optimum_ci95": "" if a.ratio_optimum is None else _ci(a.ratio_optimum.half_width),
        "ratio_best_classical": "" if a.ratio_best_classical is None else a.ratio_best_classical.mean,
        "ratio_best_classical_ci95": "" if a.ratio_best_classical is None else _ci(a.ratio_best_classical.half_width),
        "ratio_clairvoyant": "" if a.ratio_clairvoyant is None else a.ratio_clairvoyant.mean,
        "ratio_clairvoyant_ci95": "" if a.ratio_clairvoyant is None else _ci(a.ratio_clairvoyant.half_width),
        "x_rms_um": float(a.x_rms.mean() * 1e6),
        "f_fric_rms_n": float(a.f_fric_rms.mean()),
        "f_n_mean_n": float(a.f_n_mean.mean()),
        "a_over_f": a.a_over_f if math.isfinite(a.a_over_f) else "",
        "n_episodes": a.power.n,
        "setup_time_s": a.setup_time,
        "eval_time_s": a.eval_time,
        "warning": a.warning or "",
    }


def summary_rows(result: EvalResult) -> list[dict[str, Any]]:
    return [summary_row(s, a) for s in result.scenarios for a in s.agents]


def episode_rows(result: EvalResult) -> list[dict[str, Any]]:
    rows = []
    for s in result.scenarios:
        for a in s.agents:
            for i in range(len(a.p_dis)):
                rows.append(
                    {
                        "scenario": s.label,
                        "agent": a.agent,
                        "seed": a.seeds[i],
                        "episode": a.episode_index[i],
                        "score_w": float(a.score[i]) if a.score.size else float(a.p_dis[i]),
                        "p_dis_w": float(a.p_dis[i]),
                        "stored_energy_drop_j": float(a.stored_energy_drop[i]) if a.stored_energy_drop.size else 0.0,
                        "p_inj_w": float(a.p_inj[i]),
                        "x_rms_um": float(a.x_rms[i] * 1e6),
                        "f_fric_rms_n": float(a.f_fric_rms[i]),
                        "f_n_mean_n": float(a.f_n_mean[i]),
                        "saturated_fraction": float(a.saturated_fraction[i]),
                    }
                )
    return rows


def to_csv(rows: list[dict[str, Any]], columns: tuple[str, ...]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return buf.getvalue()


#: The narrowest agent column of the text tables (a longer name widens it).
AGENT_WIDTH = 24


def agent_width(s: ScenarioResult) -> int:
    """The agent column's width for ``s``: :data:`AGENT_WIDTH`, or the longest agent name."""
    return max(AGENT_WIDTH, *(len(a.agent) for a in s.agents)) if s.agents else AGENT_WIDTH


def format_table(result: EvalResult) -> str:
    """The text table: per scenario, the references and one line per agent."""
    conf = int(round(100 * result.settings.confidence))
    lines: list[str] = []
    notes: list[str] = []
    for s in result.scenarios:
        if not s.is_tone:
            _broadband_block(s, lines, notes)
            continue
        an, bc = s.analytic, s.best_constant
        unit = "V" if s.params.actuator == "piezo" else "N"
        lines.append(
            f"{s.label}: analytic optimum F_N = {an['normal_force']:.1f} N (u = {an['command']:.1f} {unit}{', clipped' if an['clipped'] else ''}), "
            f"P = {an['power']:.3f} W (Eq. 16); best constant u = {bc['command']:.1f} {unit}, F_N = {bc['normal_force']:.1f} N, "
            f"a/F = {bc['a_over_f']:.3f}, P = {bc['power']:.3f} W"
            + ("" if s.optimum is None else f"; best known programme ({s.optimum['mode']}) {s.optimum['power']:.3f} W")
            + f"; bound F^2/8c = {s.optimum['power_bound'] if s.optimum else passive_ceiling(s.params):.3f} W"
        )
        opt_col = f" {'/best known':>15}" if s.optimum is not None else ""
        aw = agent_width(s)
        head = f"  {'agent':<{aw}} {'score (W)':>18} {'/analytic':>15} {'/best const':>15}{opt_col} {'/bound':>7} {'x_rms (µm)':>10} {'F_f rms (N)':>11} {'F_N (N)':>8} {'a/F':>6}"
        lines.append(head)
        lines.append("  " + "-" * (len(head) - 2))
        for a in s.agents:

            def ci(m: Any, fmt: str) -> str:
                return f"{m.mean:{fmt}}" + ("" if m.half_width is None else f" +- {m.half_width:{fmt}}")

            opt = f" {ci(a.ratio_optimum, '.3f'):>15}" if a.ratio_optimum is not None else ""
            bound = f" {a.ratio_bound.mean:>7.3f}" if a.ratio_bound is not None else f" {'-':>7}"
            lines.append(
                f"  {a.agent:<{aw}} {ci(a.power, '.3f'):>18} {ci(a.ratio_analytic, '.3f'):>15} {ci(a.ratio_best_constant, '.3f'):>15}{opt}{bound} "
                f"{a.x_rms.mean() * 1e6:>10.1f} {a.f_fric_rms.mean():>11.2f} {a.f_n_mean.mean():>8.1f} {a.a_over_f:>6.3f}"
            )
            if a.warning:
                notes.append(f"  note [{s.label} {a.agent}]: {a.warning}")
        lines.append("")
    st = result.settings
    lines.append(
        f"{st.n_episodes} episodes per agent ({len(st.seeds)} seeds x {st.episodes}), {st.episode_duration:g} s each, "
        f"first {st.transient:g} s not measured; +- is the {conf} % Student-t half-width; wall time {result.wall_time:.1f} s"
    )
    skipped: dict[tuple[str, str], list[str]] = {}
    for s in result.scenarios:
        for x in s.skipped:
            skipped.setdefault((x["agent"], x["reason"]), []).append(s.label)
    for (agent, reason), labels in skipped.items():
        notes.append(f"  note [{agent}]: not evaluated on {', '.join(labels)}: {reason}")
    lines.extend(notes)
    return "\n".join(lines)


def _ci_text(m: Any, fmt: str) -> str:
    if m is None:
        return "-"
    return f"{m.mean:{fmt}}" + ("" if m.half_width is None else f" +- {m.half_width:{fmt}}")


def _broadband_block(s: ScenarioResult, lines: list[str], notes: list[str]) -> None:
    """The references and agent lines of a scenario without the single tone (in-sample references)."""
    bc, cl, cv = s.best_constant, s.best_classical, s.clairvoyant
    unit = "V" if s.params.actuator == "piezo" else "N"
    refs = [f"best constant u = {bc['command']:.1f} {unit}, P = {bc['power']:.3f} W"]
    if cl is not None:
        refs.append(f"best classical law {cl['law']} P = {cl['power']:.3f} W")
    if cv is not None:
        refs.append(f"clairvoyant P = {cv['power']:.3f} W ({cv['seconds_per_episode']:.2f} s/episode)")
        if cv.get("ceiling") is not None:
            refs.append(f"ceiling (any controller) {cv['ceiling']:.3f} W")
    lines.append(f"{s.label} ({s.scenario.excitation.kind}): " + "; ".join(refs))
    aw = agent_width(s)
    head = (
        f"  {'agent':<{aw}} {'P_dis (W)':>18} {'/best const':>15} {'/best classical':>15} {'/clairvoyant':>15} "
        f"{'x_rms (µm)':>10} {'F_f rms (N)':>11} {'F_N (N)':>8}"
    )
    lines.append(head)
    lines.append("  " + "-" * (len(head) - 2))
    for a in s.agents:
        lines.append(
            f"  {a.agent:<{aw}} {_ci_text(a.power, '.3f'):>18} {_ci_text(a.ratio_best_constant, '.3f'):>15} "
            f"{_ci_text(a.ratio_best_classical, '.3f'):>15} {_ci_text(a.ratio_clairvoyant, '.3f'):>15} "
            f"{a.x_rms.mean() * 1e6:>10.1f} {a.f_fric_rms.mean():>11.2f} {a.f_n_mean.mean():>8.1f}"
        )
        if a.warning:
            notes.append(f"  note [{s.label} {a.agent}]: {a.warning}")
    lines.append(
        "  (references found on these very episodes, in-sample; the clairvoyant one knows the coming force "
        "and is a best found, a lower bound on the clairvoyant optimum; the ceiling is an upper bound for every "
        "controller and friction model)"
    )
    lines.append("")


#: Up to this many scenarios, every scenario gets its four figures by default; a larger suite
#: gets its summary figures only (``all_figures=True`` for every one).
PER_SCENARIO_FIGURES_MAX = 4


#: The files and folders an evaluation writes into its --out (what --overwrite replaces).
RESULT_NAMES = ("results.csv", "episodes.csv", "results.json", "suite.csv", "suite.json", "figures")
#: The claim an evaluation holds on its --out while it runs (and leaves as the mark of its results).
CLAIM_NAME = ".frictiongym-eval"


@contextmanager
def claimed_output(out_dir: str | Path, overwrite: bool = False, flag: str = "--out") -> Iterator[Path]:
    """Claim the output folder ``out_dir`` for one evaluation, before anything is computed.

    A folder that holds earlier results (or another evaluation's claim) is refused unless
    ``overwrite``, which removes the earlier results (:data:`RESULT_NAMES`, nothing else) first;
    the claim is a file created exclusively, so two evaluations started at once into one folder
    cannot both write there (the second is refused). If the body raises, the claim is released
    and a folder created here is removed again: a refused or failed run leaves no trace."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"{flag} {out} exists and is not a folder")
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    earlier = sorted(p.name for p in out.iterdir() if p.name in (*RESULT_NAMES, CLAIM_NAME))
    if earlier and not overwrite:
        raise ValueError(
            f"{flag} {out} already holds results ({', '.join(earlier)}); pass --overwrite to replace them, "
            f"or give another {flag}"
        )
    claim = out / CLAIM_NAME
    if overwrite:
        holder = _claim_holder(claim)
        if holder is not None:
            raise ValueError(f"{flag} {out} is being written by another evaluation (pid {holder}); give another {flag}")
        for name in RESULT_NAMES:
            target = out / name
            if target.is_dir():
                shutil.rmtree(target)
            elif target.exists():
                target.unlink()
        claim.unlink(missing_ok=True)
    try:
        fd = os.open(claim, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        raise ValueError(f"{flag} {out} is being written by another evaluation; give another {flag}") from None
    with os.fdopen(fd, "w") as fh:
        fh.write(f"pid {os.getpid()}\n")
    try:
        yield out
    except BaseException:
        claim.unlink(missing_ok=True)
        if created and not any(out.iterdir()):
            out.rmdir()
        raise


def _claim_holder(claim: Path) -> int | None:
    """The pid of a running process that holds ``claim`` (None: no claim, a finished run's, or
    one of this process)."""
    try:
        words = claim.read_text().split()
        pid = int(words[1]) if len(words) == 2 and words[0] == "pid" else None
    except (OSError, ValueError):
        return None
    if pid is None or pid == os.getpid():
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:  # alive, another user's
        return pid
    return pid


def write_results(
    result: EvalResult, out_dir: str | Path, figures: bool = True, suite: Any = None, all_figures: bool = False
) -> list[Path]:
    """Write the CSV, JSON and (optionally) PNG files into ``out_dir``; returns their paths.

    With more than one scenario also ``suite.csv``/``suite.json`` (the rliable aggregates, see
    :mod:`frictiongym.eval.aggregate`) and ``figures/performance_profile.png``. The per-scenario
    figures are drawn for at most :data:`PER_SCENARIO_FIGURES_MAX` scenarios unless ``all_figures``."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"--out {out} exists and is not a folder")
    paths = [
        atomic_write_text(out / "results.csv", to_csv(summary_rows(result), SUMMARY_COLUMNS)),
        atomic_write_text(out / "episodes.csv", to_csv(episode_rows(result), EPISODE_COLUMNS)),
        atomic_write_json(out / "results.json", result.as_dict()),
    ]
    if figures and (all_figures or len(result.scenarios) <= PER_SCENARIO_FIGURES_MAX):
        from .figures import write_figures

        paths += write_figures(result, out / "figures")
    if len(result.scenarios) > 1:
        paths += write_suite_results(result, out, figures, suite)
    return paths


AGGREGATE_COLUMNS = (
    "agent",
    "reference",
    "iqm",
    "iqm_low",
    "iqm_high",
    "worst",
    "worst_low",
    "worst_high",
    "worst_scenario",
    "mean",
    "n_scenarios",
    "n_episodes",
)


def suite_summary(result: EvalResult, suite: Any = None) -> str:
    """The text that follows the per-scenario table of a multi-scenario evaluation: the ratio
    of every agent to every reference per scenario, then the suite aggregates (IQM and worst
    case with bootstrap CIs), or one line saying why they were skipped."""
    from .aggregate import MissingStatistics, format_aggregate, ratio_table

    lines = [ratio_table(result)]
    try:
        rows = suite_aggregates(result)
        name = f"suite {suite.name} v{suite.version}" if suite is not None else "all scenarios"
        lines += ["", f"{name}: {len(result.scenarios)} scenarios", format_aggregate(rows)]
    except MissingStatistics as exc:
        lines.append(f"(suite statistics skipped: {exc})")
    return "\n".join(lines)


def suite_aggregates(result: EvalResult) -> list[Any]:
    """The suite statistics against every reference that exists (computed once, kept on
    ``result.aggregates``); MissingStatistics without rliable."""
    from .aggregate import aggregate

    if result.aggregates is None:
        rows = aggregate(result, "best_constant")
        for extra in ("best_classical", "best_known", "clairvoyant"):
            try:
                rows += aggregate(result, extra)
            except ValueError:  # no classical law / no optimum in some scenario: no such reference
                pass
        result.aggregates = rows
    return result.aggregates


def write_suite_results(result: EvalResult, out: Path, figures: bool, suite: Any = None) -> list[Path]:
    """``suite.csv`` and ``suite.json`` (IQM and worst case per agent and reference), and the
    performance profile figure; nothing (and no error) without rliable."""
    from .aggregate import MissingStatistics, performance_profile

    try:
        rows = suite_aggregates(result)
    except MissingStatistics:
        return []
    data = {"suite": suite.as_dict() if suite is not None else None, "aggregates": [r.as_dict() for r in rows]}
    paths = [
        atomic_write_text(out / "suite.csv", to_csv([r.as_dict() for r in rows], AGGREGATE_COLUMNS)),
        atomic_write_json(out / "suite.json", data),
    ]
    if figures:
        from .figures import performance_profile_figure, suite_ratio_figure

        paths.append(
            performance_profile_figure(performance_profile(result), out / "figures" / "performance_profile.png")
        )
        paths.append(suite_ratio_figure(result, out / "figures" / "suite_ratios.png"))
    return paths
