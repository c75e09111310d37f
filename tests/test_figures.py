"""Figures fit for a paper (issue 12): one name and unit per quantity across ``eval`` and ``paper``,
legends outside the data, titled panels, per-agent loop limits; labelled renders."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

pytestmark = pytest.mark.slow  # renders every figure with matplotlib

pytest.importorskip("matplotlib")

import frictiongym  # noqa: E402,F401
from frictiongym.agents.adapters import as_agent  # noqa: E402
from frictiongym.envs import rendering  # noqa: E402
from frictiongym.envs.core.params import paper_params  # noqa: E402
from frictiongym.envs.scenario import Scenario  # noqa: E402
from frictiongym.eval import figures, paper  # noqa: E402
from frictiongym.eval.evaluate import EvalSettings, evaluate  # noqa: E402
from frictiongym.eval.paper_data import paper_table  # noqa: E402

IDEAL = "frictiongym/FrictionDamperIdeal-v0"


def _texts(fig: Any) -> list[str]:
    out = [t.get_text() for t in fig.findobj(lambda o: hasattr(o, "get_text"))]
    return [t for t in out if t]


def _check_common(fig: Any) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):  # paper's figures get their canvas in savefig
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    texts = " | ".join(_texts(fig))
    assert "(um)" not in texts and " um" not in texts, texts
    assert "stick" not in texts, texts  # one name for the normalizing force: F_N,block
    renderer = fig.canvas.get_renderer()
    axes = [a for a in fig.axes if a.get_visible()]
    for ax in axes:
        assert ax.get_title(loc="left") or ax.get_title() or fig.get_suptitle(), "an untitled panel"
        legend = ax.get_legend()
        if legend is not None:  # outside every axes: never over the data
            box = legend.get_window_extent(renderer)
            for other in axes:
                assert not box.overlaps(other.get_window_extent(renderer)), (
                    ax.get_title(),
                    legend.get_texts()[0].get_text(),
                )


@pytest.fixture(scope="module")
def captured_eval() -> dict[str, Any]:
    settings = EvalSettings(seeds=(0,), episodes=2, episode_duration=0.15, transient=0.05, quick=True)
    result = evaluate(
        ["constant:20", "switching:f_high=200,f_low=0", "constant:60"], [Scenario.from_env_id(IDEAL)], settings
    )
    captured: dict[str, Any] = {}
    mp = pytest.MonkeyPatch()
    mp.setattr(
        figures, "_save", lambda fig, path: captured.setdefault(Path(path).stem.split("_ideal")[0], fig) and path
    )
    try:
        figures.write_figures(result, Path("unused"))
    finally:
        mp.undo()
    return captured


def test_eval_figures_names_units_legends_titles(captured_eval: dict[str, Any]) -> None:
    assert set(captured_eval) == {"bars", "power_vs_normal_force", "loops", "time"}
    for fig in captured_eval.values():
        _check_common(fig)
    labels = [ax.get_xlabel() for ax in captured_eval["power_vs_normal_force"].axes]
    assert any(r"$F_\mathrm{N}/F_\mathrm{N,block}$" in lab for lab in labels)


def test_loops_have_one_panel_per_agent_with_own_limits(captured_eval: dict[str, Any]) -> None:
    axes = [a for a in captured_eval["loops"].axes if a.get_visible()]
    assert len(axes) == 3 and [a.get_title().splitlines()[0] for a in axes] == [
        "constant:20",
        "switching:f_high=200,f_low=0",
        "constant:60",
    ]
    spans = [np.diff(a.get_ylim())[0] for a in axes]
    assert max(spans) / min(spans) > 1.5  # the 20 N loop is not drawn on the 200 N loop's scale


#: More agents than one panel of curves holds (figures.MAX_CURVES), custom labels among them.
MANY_AGENTS = [f"constant:{u}" for u in (10, 20, 30, 40, 60, 80, 120)] + [
    "switching:f_high=200,f_low=0",
    "best-constant",
]


def test_agent_groups_keep_the_subjects_in_every_group() -> None:
    from frictiongym.eval.defaults import DEFAULT_AGENTS

    names = [*DEFAULT_AGENTS, "ppo"]  # what frictiongym compare evaluates
    groups = figures.agent_groups(names)
    assert len(groups) > 1
    assert {n for g in groups for n in g} == set(names)
    for g in groups:
        assert "ppo" in g and "best-known" in g and len(g) <= figures.MAX_CURVES
        assert g == [n for n in names if n in g]  # the order of the evaluation
    assert figures.agent_groups(["a", "b"]) == [["a", "b"]]
    assert figures.subject_agents(["switching", "best-constant", "ppo-stack8", "sac:runs/x"]) == [
        "best-constant",
        "ppo-stack8",
        "sac:runs/x",
    ]


@pytest.fixture(scope="module")
def captured_many() -> tuple[list[str], dict[str, Any]]:
    settings = EvalSettings(seeds=(0,), episodes=1, episode_duration=0.12, transient=0.05, quick=True)
    law = as_agent(lambda obs: np.array([0.3], np.float32), name="my law: 30 % of full scale")
    result = evaluate([*MANY_AGENTS, law], [Scenario.from_env_id(IDEAL)], settings)
    names = [a.agent for a in result.scenarios[0].agents]
    captured: dict[str, Any] = {}
    mp = pytest.MonkeyPatch()
    mp.setattr(
        figures, "_save", lambda fig, path: captured.setdefault(Path(path).stem.split("_ideal")[0], fig) and path
    )
    try:
        figures.write_figures(result, Path("unused"))
    finally:
        mp.undo()
    return names, captured


def _legend_texts(fig: Any) -> list[str]:
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]


def test_every_figure_names_every_evaluated_agent(captured_many: tuple[list[str], dict[str, Any]]) -> None:
    names, figs = captured_many
    assert len(names) == len(MANY_AGENTS) + 1 > figures.MAX_CURVES
    assert "my law: 30 % of full scale" in names  # the custom label, not <lambda>
    assert set(figs) == {"bars", "power_vs_normal_force", "loops", "time"}
    for fig in figs.values():
        _check_common(fig)
    bars = [t.get_text() for ax in figs["bars"].axes for t in ax.get_xticklabels()]
    assert bars == names
    pvnf = _legend_texts(figs["power_vs_normal_force"])
    assert all(f"{n} (at its mean $F_\\mathrm{{N}}$)" in pvnf for n in names)
    loops = [ax.get_title().splitlines()[0] for ax in figs["loops"].axes if ax.get_visible()]
    assert loops == names
    # the time histories: every agent in a legend; the reference in every group of panels
    time_legend = _legend_texts(figs["time"])
    assert set(names) <= set(time_legend)
    top_row = [ax for ax in figs["time"].axes if ax.get_title(loc="left").startswith("(a)")]
    assert len(top_row) > 1
    for ax in top_row:
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert "best-constant" in labels and len(labels) <= figures.MAX_CURVES


def test_paper_figures_share_the_names_of_eval(monkeypatch: pytest.MonkeyPatch) -> None:
    params = paper_params()
    scenarios = [paper.run_scenario(params, paper_table(int(n)), paper.REMAP_TABLES[n], 0.1, 3) for n in ("3", "2")]
    captured: dict[str, Any] = {}
    monkeypatch.setattr(paper, "save_figure", lambda fig, path: captured.setdefault(Path(path).stem, fig) and path)
    paper.plot_figures(paper.analytic_curve(params), scenarios, Path("unused"))
    assert set(captured) == {"fig13_power_vs_normalized_force", "fig14_rms_vs_normalized_force", "tables_vs_voltage"}
    for fig in captured.values():
        _check_common(fig)
    fig14 = captured["fig14_rms_vs_normalized_force"]
    assert {ax.get_xlabel() for ax in fig14.axes} == {figures.NORMALIZED_FORCE}
    assert any("µm" in ax.get_ylabel() for ax in fig14.axes)
    # every series of fig. 14 is in its legend (Table 2 has no measured friction force)
    labels = [t.get_text() for ax in fig14.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
    assert sorted(labels) == sorted(f"Table {n} {w}" for n in "32" for w in ("measured", "simulated"))


def test_render_is_labelled_with_time_axes_and_playback_rate() -> None:
    env = gym.make(IDEAL, render_mode="rgb_array")
    env.reset(seed=0)
    assert rendering.PLAYBACK_FPS == env.metadata["render_fps"]  # the stated playback rate is the real one
    first = env.render()
    for _ in range(40):
        env.step(np.array([0.5], np.float32))
    frame = env.render()
    ink = (frame == rendering._TEXT).all(axis=2)
    assert ink[:12, :].sum() > 200  # the top line: time, x, F_N
    assert ink[-12:, :].sum() > 200  # the bottom line: the playback rate
    top = slice(0, 12), slice(0, rendering.text_width("t = 0.0000 s"))
    assert (frame[top] != first[top]).any()  # the time stamp moves
    img = np.zeros((10, 40, 3), np.uint8)
    rendering.draw_text(img, 0, 0, "F_N", np.array([255, 255, 255], np.uint8))
    assert img[7:, 6:].any() and not img[7:, :6].any()  # the subscript drawn lower, after the F
    env.close()
