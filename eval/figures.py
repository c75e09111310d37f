"""PNG figures of an evaluation (matplotlib, Agg canvas; no display needed).

Per scenario (``LABEL`` the scenario label):

* ``bars_LABEL.png``: mean score per agent with its confidence interval, the
  analytic optimum (Eq. 16), the best constant and (with the optimum) the best known programme as lines;
* ``power_vs_normal_force_LABEL.png``: the paper's Fig. 13: P_dis against the normalized
  normal force F_N / F_N,block (F_N,block = pi F / (4 mu_c), the Coulomb force that blocks the
  motion, so F_N / F_N,block = a/F of Eq. 13), with the harmonic-balance curve (Eq. 13), the
  simulated constant-command sweep, the optimum a/F = 1/sqrt(2) = 0.707 (Eq. 15) marked, and
  every agent at its mean normal force;
* ``loops_LABEL.png``: friction force against displacement over the last two excitation
  periods of the first episode (Fig. 7b and 11: the loop's area is the energy per cycle), one
  panel per agent with its own axis limits (so that no loop swamps the others);
* ``time_LABEL.png``: time histories of the last three periods (Fig. 8): displacement,
  excitation and friction forces, normal force.

Every figure shows every evaluated agent, each in the same colour in all of them. With more
than :data:`MAX_CURVES` agents the time histories are grouped: one column of panels per group,
every group holding the subject agents (:func:`subject_agents`: the trained policies and the
reference, ``best-known`` (``optimal``) or else ``best-constant``) and its share of the others.

Without the single tone there is no period: both figures show the last :data:`NON_TONE_WINDOW`
of the episode, and the loops carry no energy per cycle.

Names and units are those of :mod:`frictiongym.eval.paper`'s figures (``F_N``, ``F_N,block``,
``P_dis``, µm/mm). Legends sit outside the axes. Signals are sampled at the control rate (the
env's observation instants), as the time-history figure states.
"""

from __future__ import annotations

import io
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.core.analytic import analytic_power_at_normal_force
from ..envs.io import atomic_write_bytes
from .evaluate import EvalResult, ScenarioResult

#: The most curves one panel of the time-history figure holds; more agents are grouped.
MAX_CURVES = 6
#: The reference agent a report is about: the best known programme, else the best constant.
REFERENCE_AGENTS = ("best-known", "optimal", "best-constant")
DPI = 120
#: Axis labels shared with :mod:`frictiongym.eval.paper` (one name per quantity).
P_DIS = r"$P_\mathrm{dis}$ (W)"
NORMALIZED_FORCE = r"normalized normal force $F_\mathrm{N}/F_\mathrm{N,block}$"
F_N = r"$F_\mathrm{N}$ (N)"
F_F = r"friction force $F_\mathrm{f}$ (N)"
X_MM = r"displacement $x$ (mm)"


def slug(label: str) -> str:
    """A file-name-safe version of a scenario label."""
    return re.sub(r"[^A-Za-z0-9._=-]+", "_", label).strip("_") or "scenario"


def _base_name(agent: str) -> str:
    """The agent's kind: ``ppo`` of ``ppo:runs/x`` or ``ppo-stack8``."""
    return agent.split(":")[0].split("-stack")[0]


def subject_agents(names: list[str]) -> list[str]:
    """The agents a report is about, drawn in every group: the trained policies (any algorithm
    of :data:`frictiongym.agents.sb3_loader.ALGORITHMS`) and the first of
    :data:`REFERENCE_AGENTS` that was evaluated."""
    from ..agents.sb3_loader import ALGORITHMS, AUTO_ALGO

    trained = [n for n in names if _base_name(n) in (*ALGORITHMS, AUTO_ALGO)]
    reference = next((r for r in REFERENCE_AGENTS if r in names), None)
    return [n for n in names if n in trained or n == reference]


def agent_groups(names: list[str], size: int = MAX_CURVES) -> list[list[str]]:
    """``names`` in groups of at most ``size`` (more only where the subjects alone are more):
    one group when they fit, else every group has the subject agents and an even share of the
    others, each in the order of ``names``. Every name is in at least one group."""
    if len(names) <= size:
        return [list(names)]
    subjects = subject_agents(names)
    others = [n for n in names if n not in subjects]
    room = max(1, size - len(subjects))
    n_groups = math.ceil(len(others) / room)
    per = math.ceil(len(others) / n_groups)
    return [[n for n in names if n in subjects or n in others[g * per : (g + 1) * per]] for g in range(n_groups)]


def agent_colors(names: list[str]) -> dict[str, Any]:
    """One colour per agent, the same in every figure of a scenario (tab10, tab20 past ten)."""
    from matplotlib import colormaps

    cmap = colormaps["tab10" if len(names) <= 10 else "tab20"]
    return {n: cmap(i % cmap.N) for i, n in enumerate(names)}


def _new_figure(width: float, height: float, rows: int = 1, cols: int = 1) -> tuple[Any, Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, (axes[:, 0] if cols == 1 else axes.ravel())


def _save(fig: Any, path: Path) -> Path:
    buf = io.BytesIO()
    # bbox "tight": legends placed outside the axes and long labels are never clipped
    fig.savefig(buf, format="png", bbox_inches="tight", pad_inches=0.08)
    return atomic_write_bytes(path, buf.getvalue())


def _legend_right(ax: Any, **kw: Any) -> None:
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8, frameon=False, **kw)


def bar_chart(s: ScenarioResult, path: Path) -> Path:
    fig, (ax,) = _new_figure(max(5.0, 0.9 * len(s.agents) + 2.0), 4.0)
    names = [a.agent for a in s.agents]
    means = [a.power.mean for a in s.agents]
    errs = [a.power.half_width or 0.0 for a in s.agents]
    x = np.arange(len(names))
    conf = int(round(100 * s.agents[0].power.confidence)) if s.agents else 95
    ax.bar(x, means, yerr=errs, capsize=4, color="tab:blue", alpha=0.8, label=f"agent, mean +- {conf} % CI")
    # the references as horizontal lines: (power W, colour, line style, label), those that exist
    lines = [(s.best_constant["power"], "k", ":", "best constant")]
    if s.analytic:
        lines.insert(0, (s.analytic["power"], "tab:red", "--", "analytic optimum, Eq. 16"))
    if s.clairvoyant is not None:
        lines.append((s.clairvoyant["power"], "tab:green", "-.", "clairvoyant, best found"))
    if s.optimum is not None:
        lines.append((s.optimum["power"], "k", "-", "best known programme"))
    for power, color, style, name in lines:
        ax.axhline(power, color=color, ls=style, lw=1, label=f"{name} ({power:.2f} W)")
    refs = [line[0] for line in lines]
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=30, ha="right")
    ax.set_ylabel("score (W)")
    ax.set_ylim(
        0.0,
        1.12 * max([*(m + e for m, e in zip(means, errs, strict=True)), *refs]),
    )
    ax.set_title(f"{s.label}: mean {'steady-state' if s.scenario.is_tone else 'measured'} score per agent")
    ax.grid(axis="y", alpha=0.3)
    _legend_right(ax)  # beside the axes: long agent names below it never run into the legend
    return _save(fig, path)


def power_vs_normal_force(s: ScenarioResult, path: Path) -> Path:
    fig, (ax,) = _new_figure(6.0, 4.2)
    stick = s.sticking_normal_force
    top = max(1.05, max(s.sweep["a_over_f"]) * 1.05, *(ag.a_over_f * 1.05 for ag in s.agents))
    a = np.linspace(0.0, top, 300)
    ax.plot(
        a,
        [analytic_power_at_normal_force(s.params, v * stick) for v in a],
        "r-",
        lw=1.2,
        label="harmonic balance, Eq. 13",
    )
    ax.plot(s.sweep["a_over_f"], s.sweep["p_dis_w"], "ko-", ms=3, lw=0.8, label="simulated constant command")
    ax.axvline(1.0 / math.sqrt(2.0), color="tab:gray", ls="--", lw=1, label="a/F = 0.707, Eq. 15")
    markers = "sD^v<>ph*PX"
    colors = agent_colors([ag.agent for ag in s.agents])
    for i, ag in enumerate(s.agents):
        ax.errorbar(
            ag.a_over_f,
            ag.power.mean,
            yerr=ag.power.half_width or 0.0,
            fmt=markers[i % len(markers)],
            color=colors[ag.agent],
            ms=6,
            capsize=3,
            label=f"{ag.agent} (at its mean $F_\\mathrm{{N}}$)",
        )
    ax.set_xlabel(f"{NORMALIZED_FORCE} = a/F")
    ax.set_ylabel(P_DIS)
    ax.set_title(
        f"{s.label}: power against normal force (cf. Fig. 13)\n"
        f"$F_\\mathrm{{N,block}} = \\pi F/(4\\mu_c)$ = {stick:.1f} N",
        fontsize=10,
    )
    ax.set_xlim(0.0, top)
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    _legend_right(ax)
    return _save(fig, path)


#: Window of the loop and time-history figures without the single tone (s): no period to count,
#: so about two periods of the ideal preset's 44 Hz resonance, where the suites put the power.
NON_TONE_WINDOW = 0.05


def _window(s: ScenarioResult, periods: float) -> tuple[float, str]:
    """The plotted end of the episode: (duration s, its words): ``periods`` excitation periods
    for the single tone, :data:`NON_TONE_WINDOW` otherwise."""
    if s.scenario.is_tone:
        return periods / s.params.frequency, f"last {periods:g} periods"
    return NON_TONE_WINDOW, f"last {1e3 * NON_TONE_WINDOW:g} ms"


def _last(s: ScenarioResult, trace: dict[str, np.ndarray], duration: float) -> slice:
    """The samples of the last ``duration`` s of the traced episode."""
    t = trace["time"][:, 0]
    n = t.shape[0]
    rate = (n - 1) / (t[-1] - t[0]) if n > 1 and t[-1] > t[0] else s.control_rate  # samples per s
    k = int(round(duration * rate))
    return slice(max(0, n - k - 1), n)


def _fine(ag: Any) -> dict[str, np.ndarray]:
    """The agent's traced episode at substep resolution where recorded, else at the control rate."""
    return ag.substeps or ag.trace


def friction_loops(s: ScenarioResult, path: Path) -> Path:
    colors = agent_colors([ag.agent for ag in s.agents])
    agents = [ag for ag in s.agents if ag.trace]
    n = max(1, len(agents))
    cols = min(n, 3 if n <= 9 else 4)
    rows = int(math.ceil(n / cols))
    fig, axes = _new_figure(3.3 * cols + 0.4, 3.0 * rows + 0.6, rows=rows, cols=cols)
    duration, window = _window(s, 2.0)
    for i, ax in enumerate(axes):
        if i >= len(agents):
            ax.set_visible(False)
            continue
        ag = agents[i]
        tr = _fine(ag)
        w = _last(s, tr, duration)
        x_mm, f = tr["x"][w, 0] * 1e3, tr["f_fric"][w, 0]
        ax.plot(x_mm, f, lw=1.2, color=colors[ag.agent])
        title = f"{ag.agent}\n{ag.power.mean:.2f} W"
        if s.scenario.is_tone:  # the energy per cycle (the loop's area) from the measured power
            title += f" = {1e3 * ag.power.mean / s.params.frequency:.0f} mJ per cycle"
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.axvline(0.0, color="k", lw=0.5)
        if i % cols == 0:
            ax.set_ylabel(F_F)
        if i >= len(agents) - cols:
            ax.set_xlabel(X_MM)
    fig.suptitle(
        f"{s.label}: friction force against displacement, {window} (cf. Fig. 7b, 11); own axis limits per agent",
        fontsize=10,
    )
    return _save(fig, path)


def time_histories(s: ScenarioResult, path: Path) -> Path:
    agents = [ag for ag in s.agents if _fine(ag)]
    colors = agent_colors([ag.agent for ag in s.agents])
    groups = agent_groups([ag.agent for ag in agents])
    cols = len(groups)
    fig, axes = _new_figure(7.5 if cols == 1 else 5.6 * cols + 1.6, 7.0, rows=3, cols=cols)
    grid = np.asarray(axes).reshape(3, cols)
    resolution = f"samples at the {s.control_rate / 1e3:g} kHz control rate"
    duration, window = _window(s, 3.0)
    excitation = r"excitation $F\cos(\omega t)$" if s.scenario.is_tone else "excitation force"
    by_name = {ag.agent: ag for ag in agents}
    titles = ("(a) displacement", "(b) friction force and excitation", "(c) normal force on the pads")
    for c, group in enumerate(groups):
        col = grid[:, c]
        for i, name in enumerate(group):
            ag = by_name[name]
            tr = _fine(ag)
            if ag.substeps:
                resolution = "every integrator substep; the command changes at the control rate"
            w = _last(s, tr, duration)
            t = tr["time"][w, 0] * 1e3
            color = colors[name]
            col[0].plot(t, tr["x"][w, 0] * 1e3, lw=1, color=color, label=name)
            col[1].plot(t, tr["f_fric"][w, 0], lw=1, color=color, label=f"$F_\\mathrm{{f}}$, {name}")
            if i == 0:
                col[1].plot(t, tr["f_exc"][w, 0], "k--", lw=0.8, label=excitation)
            col[2].plot(t, tr["f_n"][w, 0], lw=1, color=color, label=name)
        col[2].set_xlabel("time $t$ (ms)")
        part = "" if cols == 1 else f", group {c + 1} of {cols}"
        for ax, title in zip(col, titles, strict=True):
            ax.set_title(title + part, fontsize=9, loc="left")
            ax.grid(alpha=0.3)
            _legend_right(ax)
    for row in range(3):  # one scale per quantity across the groups
        lows, highs = zip(*(ax.get_ylim() for ax in grid[row]), strict=True)
        for ax in grid[row]:
            ax.set_ylim(min(lows), max(highs))
    grid[0, 0].set_ylabel(r"$x$ (mm)")
    grid[1, 0].set_ylabel("force (N)")
    grid[2, 0].set_ylabel(F_N)
    grouped = (
        ""
        if cols == 1
        else f"\n{len(agents)} agents in {cols} groups, each with {', '.join(subject_agents([ag.agent for ag in agents])) or 'no subject'}"
    )
    fig.suptitle(
        f"{s.label}: time histories, {window} (cf. Fig. 8); {resolution}{grouped}",
        fontsize=10,
    )
    return _save(fig, path)


def write_figures(result: EvalResult, folder: str | Path) -> list[Path]:
    """All figures of ``result`` into ``folder``; returns their paths."""
    out = Path(folder)
    paths: list[Path] = []
    for s in result.scenarios:
        name = slug(s.label)
        paths.append(bar_chart(s, out / f"bars_{name}.png"))
        if s.is_tone:  # (Fig. 13 and its a/F axis are the tone's)
            paths.append(power_vs_normal_force(s, out / f"power_vs_normal_force_{name}.png"))
        paths.append(friction_loops(s, out / f"loops_{name}.png"))
        paths.append(time_histories(s, out / f"time_{name}.png"))
    return paths


def performance_profile_figure(profile: dict[str, Any], path: Path) -> Path:
    """Performance profiles of a suite (Agarwal et al. 2021): for each agent, the fraction of
    episodes (over every scenario) whose power ratio exceeds tau, with its 95 % bootstrap band."""
    fig, axes = _new_figure(7.5, 4.2)
    ax = axes[0]
    taus = profile["tau"]
    for name, curve in profile["profiles"].items():
        (line,) = ax.plot(taus, curve, label=name, lw=1.5)
        band = profile["cis"].get(name)
        if band is not None:
            ax.fill_between(taus, band[0], band[1], color=line.get_color(), alpha=0.15, lw=0)
    ref = profile["reference"].replace("_", " ")
    ax.set_xlabel(f"tau: episode power / {ref} of its scenario")
    ax.set_ylabel("fraction of episodes with ratio > tau")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.set_title(f"Performance profile over the suite (ratio to the {ref})")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return _save(fig, path)


def suite_ratio_figure(result: EvalResult, path: Path) -> Path:
    """Each agent's mean power / best constant in every scenario of a suite (one marker per
    scenario, the 95 % CI as error bar): where along the suite an agent wins or loses."""
    labels = [s.label for s in result.scenarios]
    agents: list[str] = []
    for s in result.scenarios:
        agents += [a.agent for a in s.agents if a.agent not in agents]
    fig, axes = _new_figure(max(7.5, 0.45 * len(labels) + 3.0), 4.4)
    ax = axes[0]
    x = np.arange(len(labels))
    width = 0.8 / max(1, len(agents))
    for k, name in enumerate(agents):
        xs, ys, es = [], [], []
        for i, s in enumerate(result.scenarios):
            a = next((a for a in s.agents if a.agent == name), None)
            if a is None:
                continue
            xs.append(i + (k - (len(agents) - 1) / 2) * width)
            ys.append(a.ratio_best_constant.mean)
            es.append(a.ratio_best_constant.half_width or 0.0)
        ax.errorbar(xs, ys, yerr=es, fmt="o", ms=4, capsize=2, label=name)
    ax.axhline(1.0, color="0.4", lw=0.8, ls="--")
    ax.set_xticks(x)
    ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("P_dis / best constant")
    ax.set_title("Power relative to each scenario's best constant (95 % CI)")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return _save(fig, path)
