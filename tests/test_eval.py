"""Evaluation machinery (issue 4, "frictiongym eval"): statistics on synthetic inputs, the
rollout's measurement against the core's steady state, and the files it writes."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from frictiongym.agents.cache import TuningCache
from frictiongym.agents.constant import ConstantAgent
from frictiongym.agents.switching import SwitchingAgent
from frictiongym.envs.core.steady_state import steady_state
from frictiongym.envs.rollout import episode_steps
from frictiongym.envs.scenario import Scenario
from frictiongym.eval.evaluate import EvalSettings, episode_seed, evaluate, evaluate_agent, make_scenarios
from frictiongym.eval.report import EPISODE_COLUMNS, SUMMARY_COLUMNS, format_table, write_results
from frictiongym.eval.statistics import mean_ci

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
PAPER = "frictiongym/FrictionDamper-v0"


# ---------------------------------------------------------------------------- statistics
def test_t_interval_of_known_samples() -> None:
    ci = mean_ci([1.0, 2.0, 3.0, 4.0, 5.0])
    # s = sqrt(2.5); t_{0.975, 4} = 2.7764 (Student-t table)
    assert ci.mean == 3.0
    assert ci.std == pytest.approx(math.sqrt(2.5))
    assert ci.half_width == pytest.approx(2.7764451 * math.sqrt(2.5) / math.sqrt(5), rel=1e-6)
    assert (ci.low, ci.high) == pytest.approx((3.0 - ci.half_width, 3.0 + ci.half_width))
    ci90 = mean_ci([1.0, 2.0, 3.0, 4.0, 5.0], confidence=0.90)
    assert ci90.half_width == pytest.approx(2.1318468 * math.sqrt(2.5) / math.sqrt(5), rel=1e-6)
    # two samples: t_{0.975, 1} = 12.706
    assert mean_ci([0.0, 2.0]).half_width == pytest.approx(12.706205 * math.sqrt(2.0) / math.sqrt(2.0), rel=1e-6)


@pytest.mark.slow
def test_t_interval_covers_the_true_mean_95_percent_of_the_time() -> None:
    rng = np.random.default_rng(0)
    trials, n = 4000, 6
    hits = 0
    for _ in range(trials):
        ci = mean_ci(rng.normal(10.0, 3.0, n))
        hits += ci.low <= 10.0 <= ci.high
    # binomial(4000, 0.95): std 0.34 %; 4 std either way
    assert abs(hits / trials - 0.95) < 0.014


def test_interval_edge_cases() -> None:
    one = mean_ci([4.2])
    assert one.mean == 4.2 and one.half_width is None and one.low is None
    assert mean_ci([2.0, 2.0, 2.0]).half_width == 0.0
    scaled = mean_ci([1.0, 2.0, 3.0]).scaled(0.5)
    assert scaled.mean == 1.0 and scaled.half_width == pytest.approx(0.5 * mean_ci([1.0, 2.0, 3.0]).half_width)
    for bad in ([], [1.0, math.nan], [math.inf]):
        with pytest.raises(ValueError):
            mean_ci(bad)
    with pytest.raises(ValueError, match="confidence"):
        mean_ci([1.0, 2.0], confidence=1.5)
    with pytest.raises(ValueError, match="factor"):
        mean_ci([1.0, 2.0]).scaled(0.0)


def test_episode_window_validation() -> None:
    assert episode_steps(0.5, 0.1, 2000.0) == (1000, 200)
    with pytest.raises(ValueError, match="transient"):
        episode_steps(0.5, 0.5, 2000.0)
    with pytest.raises(ValueError, match="duration"):
        episode_steps(-1.0, 0.0, 2000.0)
    with pytest.raises(ValueError, match="seeds"):
        EvalSettings(seeds=())
    with pytest.raises(ValueError, match="episodes"):
        EvalSettings(episodes=0)


def test_episode_seeds_are_distinct() -> None:
    seeds = {episode_seed(s, e) for s in range(20) for e in range(20)}
    assert len(seeds) == 400
    assert episode_seed(3, 1) == episode_seed(3, 1)


# ---------------------------------------------------------------------------- rollouts
def test_rollout_of_a_constant_matches_the_core_steady_state() -> None:
    scenario = Scenario.from_env_id(IDEAL)
    params = scenario.params
    # 0.35 s episodes, 0.1 s transient: 0.25 s = 20 whole periods at 80 Hz are measured
    settings = EvalSettings(seeds=(0, 1), episodes=1, episode_duration=0.35, transient=0.1)
    res = evaluate_agent(ConstantAgent(scenario, 60.0), scenario, settings, reference_power=(2.0, 4.0))
    ss = steady_state(params, 60.0)
    assert res.power.mean == pytest.approx(ss.p_dis, rel=2e-3)
    assert res.x_rms.mean() == pytest.approx(ss.x_rms, rel=5e-3)  # sampled at the control rate
    assert res.f_n_mean.mean() == pytest.approx(60.0)
    assert res.ratio_analytic.mean == pytest.approx(res.power.mean / 2.0)
    assert res.ratio_best_constant.mean == pytest.approx(res.power.mean / 4.0)
    assert res.power.n == 2 and res.seeds == [0, 1]
    assert res.trace["time"].shape == (700, 1)


def test_make_scenarios_is_the_product_and_labels_them() -> None:
    scen = make_scenarios(
        [IDEAL, PAPER], frequencies=[60.0, 80.0], preloads=[100.0], env_kwargs={"params": {"amplitude": 70.0}}
    )
    assert len(scen) == 4
    assert dict(scen[0].overrides) == {"amplitude": 70.0, "frequency": 60.0, "preload": 100.0}
    labels = [s.label for s in scen]
    assert labels[0].startswith("ideal-60Hz") and "amplitude=70" in labels[0] and "preload=100" in labels[0]
    assert labels[2].startswith("paper-60Hz")
    assert len(set(labels)) == 4
    with pytest.raises(ValueError, match="unknown env id"):
        Scenario.from_env_id("frictiongym/Nope-v0")


@pytest.mark.slow
def test_evaluate_api_writes_every_file(tmp_path) -> None:
    pytest.importorskip("matplotlib")  # the figures (the core install writes the tables only: test_core_install)
    settings = EvalSettings(seeds=(0,), episodes=2, episode_duration=0.15, transient=0.05, quick=True)
    factory = lambda scenario: SwitchingAgent(scenario, tune=False)  # noqa: E731
    result = evaluate(
        ["constant:50", "analytic", factory], [Scenario.from_env_id(IDEAL)], settings, cache=TuningCache()
    )
    (scenario,) = result.scenarios
    assert [a.agent for a in scenario.agents] == ["constant:50", "analytic", "switching"]
    assert scenario.agents[2].ratio_best_constant.mean > 1.5
    paths = write_results(result, tmp_path)
    names = {p.name for p in paths}
    assert {"results.csv", "episodes.csv", "results.json"} <= names
    assert {f"{kind}_ideal-80Hz.png" for kind in ("bars", "power_vs_normal_force", "loops", "time")} <= names
    for p in paths:
        assert p.is_file() and p.stat().st_size > 0
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["scenarios"][0]["best_constant"]["power"] > 0
    assert len(data["scenarios"][0]["agents"]) == 3
    rows = (tmp_path / "results.csv").read_text().splitlines()
    assert rows[0].split(",") == list(SUMMARY_COLUMNS) and len(rows) == 4
    assert (tmp_path / "episodes.csv").read_text().splitlines()[0].split(",") == list(EPISODE_COLUMNS)
    table = format_table(result)
    assert "ideal-80Hz" in table and "switching" in table and "+-" in table
    assert not list(tmp_path.glob(".*tmp"))  # no temporary files left behind
