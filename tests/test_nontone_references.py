"""References for excitations other than the single tone (issue 14, item 3): the best constant
over the evaluation realizations, the classical laws tuned on them, the clairvoyant planner, and
their wiring into ``frictiongym eval`` (short episodes, small scenarios)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from frictiongym.agents.base import AgentDoesNotFit
from frictiongym.agents.best_constant import (
    QUICK_SWEEP,
    find_best_constant,
    find_best_constant_over_realizations,
)
from frictiongym.agents.cache import TuningCache
from frictiongym.agents.clairvoyant import QUICK_CLAIRVOYANT, clairvoyant_reference
from frictiongym.agents.constant import ConstantAgent
from frictiongym.agents.registry import TUNABLE, make_agent
from frictiongym.agents.tunable import TunableLaw
from frictiongym.agents.tuning import Axis, TuningSetup, realization_setup
from frictiongym.cli import main
from frictiongym.envs.scenario import Scenario
from frictiongym.eval.evaluate import EvalSettings, evaluate, evaluate_agent, realization_setup_of

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
BAND = {"kind": "band", "centre": 45.0, "bandwidth": 20.0, "rms": 40.0}
SWEEP = {"kind": "sweep", "f_start": 30.0, "f_end": 60.0, "amplitude": 60.0, "law": "linear"}
SETTINGS = EvalSettings(seeds=(0,), episodes=2, episode_duration=0.15, transient=0.05, quick=True)


def band() -> Scenario:
    return Scenario.from_env_id(IDEAL, excitation=BAND)


def test_best_constant_over_realizations_beats_every_constant_of_a_coarse_sweep() -> None:
    """Off-grid constants (not points of the search's grids), each evaluated on the evaluation's
    episodes, never beat the best constant found on the same episodes; the best-constant agent
    scores exactly the reference there (in-sample: the same realizations)."""
    sc = band()
    setup = realization_setup_of(SETTINGS, sc)
    best = find_best_constant_over_realizations(sc, setup, cache=TuningCache(), **QUICK_SWEEP)
    p = sc.params
    assert best.in_sample and "evaluation realizations" in best.note
    assert best.episode_seeds == setup.seeds and p.u_min <= best.command <= p.u_max
    coarse = p.u_min + (p.u_max - p.u_min) * np.array([0.07, 0.19, 0.31, 0.43, 0.57, 0.69, 0.83, 0.97])
    powers = [
        evaluate_agent(ConstantAgent(sc, float(u)), sc, SETTINGS, reference_power=(None, 1.0)).power.mean
        for u in coarse
    ]
    assert max(powers) <= best.power * (1 + 1e-12)
    assert min(powers) < 0.99 * best.power  # the sweep does probe worse commands
    agent = make_agent("best-constant", sc, quick=True, setup=setup, cache=TuningCache())
    res = evaluate_agent(agent, sc, SETTINGS, reference_power=(None, best.power))
    assert res.power.mean == pytest.approx(best.power, rel=1e-12)
    assert res.ratio_analytic is None


def test_clairvoyant_is_at_least_the_best_constant_on_every_episode() -> None:
    sc = band()
    setup = realization_setup_of(SETTINGS, sc)
    cache = TuningCache()
    best = find_best_constant_over_realizations(sc, setup, cache=cache, **QUICK_SWEEP)
    cv = clairvoyant_reference(sc, setup, best.command, cache=cache, keep_plans=True, **QUICK_CLAIRVOYANT)
    assert cv.base_power == pytest.approx(best.power, rel=1e-12)
    assert cv.power > best.power  # strictly: a band-limited force leaves room to plan
    base = evaluate_agent(ConstantAgent(sc, best.command), sc, SETTINGS, reference_power=(None, 1.0)).p_dis
    assert np.all(np.asarray(cv.power_per_episode) >= base * (1 - 1e-12))
    plans = np.asarray(cv.plans)
    assert plans.shape == (2, 300) and plans.min() >= sc.params.u_min and plans.max() <= sc.params.u_max
    assert "lower bound" in cv.bound and cv.in_sample
    # the ceiling bounds every controller on every episode: the plans and the constant alike
    assert cv.ceiling_per_episode is not None
    assert np.all(np.asarray(cv.power_per_episode) <= np.asarray(cv.ceiling_per_episode))
    assert np.all(base <= np.asarray(cv.ceiling_per_episode))
    assert cv.row_steps > 0 and cv.seconds_per_episode > 0


def test_references_are_deterministic_and_depend_on_the_seeds() -> None:
    sc = Scenario.from_env_id(IDEAL, excitation={"kind": "ou", "correlation_time": 0.004, "rms": 40.0})
    a = realization_setup([5, 6], 0.12, 0.04, grid=5, levels=2)
    b = realization_setup([7, 8], 0.12, 0.04, grid=5, levels=2)
    first = find_best_constant_over_realizations(sc, a, points=9, levels=2, cache=TuningCache())
    again = find_best_constant_over_realizations(sc, a, points=9, levels=2, cache=TuningCache())
    other = find_best_constant_over_realizations(sc, b, points=9, levels=2, cache=TuningCache())
    assert first == again
    assert other.power != first.power
    kw = {"block": 30, "levels": 3}
    c1 = clairvoyant_reference(sc, a, first.command, cache=TuningCache(), **kw)
    c2 = clairvoyant_reference(sc, a, first.command, cache=TuningCache(), **kw)
    assert c1.power_per_episode == c2.power_per_episode
    g1 = TUNABLE["switching"].tuned_gains(sc, a, TuningCache())
    g2 = TUNABLE["switching"].tuned_gains(sc, a, TuningCache())
    assert g1 == g2


def test_record_ceiling_of_a_sampled_tone_is_the_passive_ceiling() -> None:
    """Over whole periods from rest, the finite-record ceiling of a tone's samples is F^2/(8c)
    up to the interpolant (its mean square is (2 + cos(w / rate)) / 3 of the tone's: 0.4 % less at
    50 Hz and 2 kHz); stored energy and a shorter window raise it as the bound says."""
    from frictiongym.envs.core.certificates import passive_ceiling, record_ceiling

    sc = Scenario.from_env_id(IDEAL, params={"frequency": 50.0})
    p = sc.params
    t = np.arange(2001) / 2000.0
    f = p.amplitude * np.cos(2 * np.pi * 50.0 * t)
    ceiling = record_ceiling(f, 2000.0, p.damping, 0)
    assert ceiling == pytest.approx(passive_ceiling(p), rel=5e-3)
    assert ceiling <= passive_ceiling(p)
    assert record_ceiling(f, 2000.0, p.damping, 1000) == pytest.approx(2 * ceiling)
    assert record_ceiling(f, 2000.0, p.damping, 0, stored_energy=1.0) == pytest.approx(ceiling + 1.0)
    with pytest.raises(ValueError, match="measured_from"):
        record_ceiling(f, 2000.0, p.damping, 2000)
    with pytest.raises(ValueError, match="stored_energy"):
        record_ceiling(f, 2000.0, p.damping, 0, stored_energy=-1.0)


@pytest.mark.parametrize("spec", ["analytic", "open-loop", "best-known", "optimal"])
def test_agents_built_from_the_tone_refuse_other_excitations(spec: str) -> None:
    with pytest.raises(AgentDoesNotFit, match="single-tone"):
        make_agent(spec, band(), quick=True, cache=TuningCache())


def test_tone_only_pieces_refuse_by_name() -> None:
    with pytest.raises(ValueError, match="no steady state"):
        find_best_constant(band())

    class ToneOnly(TunableLaw):  # a law with tone-derived boxes only (no broadband hooks)
        name = "tone-only"
        gain_names = ("g",)

        @classmethod
        def axes(cls, params):  # type: ignore[no-untyped-def]
            return [Axis("g", 0.0, 1.0)]

    with pytest.raises(AgentDoesNotFit, match="single tone only"):
        ToneOnly.tuned_gains(band(), realization_setup_of(SETTINGS, band()), TuningCache())
    with pytest.raises(ValueError, match="episode_seeds must hold 2"):
        TuningSetup(episodes=2, episode_seeds=(1,))


def test_every_classical_law_fits_and_tunes_on_a_non_tone_excitation() -> None:
    """Each law's tuned score on the evaluation realizations is what the evaluation measures."""
    sc = band()
    cache = TuningCache()
    for name in TUNABLE:
        agent = make_agent(name, sc, quick=True, setup=realization_setup_of(SETTINGS, sc), cache=cache)
        assert agent.tuned and agent.tuned_power is not None
        res = evaluate_agent(agent, sc, SETTINGS, reference_power=(None, 1.0))
        assert res.power.mean == pytest.approx(agent.tuned_power, rel=1e-12), name


def test_eval_of_a_two_scenario_non_tone_suite_runs_end_to_end(tmp_path, capsys) -> None:
    scenarios = [band(), Scenario.from_env_id(IDEAL, excitation=SWEEP)]
    cache = TuningCache()
    with pytest.raises(AgentDoesNotFit, match="analytic fits none of the scenarios"):
        evaluate(["best-constant", "analytic"], scenarios, SETTINGS, cache=cache)
    result = evaluate(["best-constant", "switching"], scenarios, SETTINGS, cache=cache)
    for s in result.scenarios:
        assert s.analytic == {} and s.best_classical is not None and s.clairvoyant is not None
        by = {a.agent: a for a in s.agents}
        assert by["best-constant"].ratio_best_constant.mean == pytest.approx(1.0, rel=1e-12)
        assert by["switching"].power.mean <= s.best_classical["power"] * (1 + 1e-12)
        assert s.clairvoyant["power"] >= s.best_constant["power"]
        assert by["switching"].ratio_clairvoyant is not None
    suite = tmp_path / "two.yml"
    suite.write_text(
        yaml.safe_dump(
            {
                "name": "two",
                "version": 1,
                "scenarios": [{"env_id": IDEAL, "excitation": BAND}, {"env_id": IDEAL, "excitation": SWEEP}],
            }
        )
    )
    out = tmp_path / "eval"
    argv = ["eval", "--suite", str(suite), "--seeds", "0", "--episodes", "2", "--episode-duration", "0.15"]
    argv += ["--transient", "0.05", "--quick", "--no-progress", "--no-figures", "--out", str(out), "--no-cache"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "/clairvoyant" in printed and "clairv./const" in printed and "clipped-optimal-lugre" in printed
    data = json.loads((out / "results.json").read_text())
    for s in data["scenarios"]:
        assert s["clairvoyant"]["power"] >= s["best_constant"]["power"]
        assert s["best_classical"]["law"] in TUNABLE
        assert {a["agent"] for a in s["agents"]} >= {"best-constant", "switching", "lyapunov"}
    header = (out / "results.csv").read_text().splitlines()[0]
    assert "ratio_clairvoyant" in header and "ratio_best_classical" in header


@pytest.mark.slow
def test_suite_compare_on_non_tone_scenarios_reports_the_new_references(tmp_path, capsys) -> None:
    """``frictiongym compare --suite`` with the default baselines on a suite without the single
    tone: the baselines that fit are used (analytic, open-loop, optimal would fit none) and the
    generalist's rows carry its ratios to the best classical law and the clairvoyant reference."""
    suite = {
        "name": "bb",
        "version": 1,
        "scenarios": [
            {"env_id": IDEAL, "episode_duration": 0.15, "excitation": BAND},
            {"env_id": IDEAL, "episode_duration": 0.15, "excitation": SWEEP},
        ],
        "train": [{"env_id": IDEAL, "excitation": BAND}],
    }
    path = tmp_path / "bb.yml"
    path.write_text(yaml.safe_dump(suite))
    args = ["compare", "--suite", str(path), "--quick", "--timesteps", "1024", "--n-envs", "4"]
    args += ["--out", str(tmp_path), "--name", "c", "--quiet"]
    assert main(args) == 0
    summary = json.loads((tmp_path / "c" / "summary.json").read_text())
    rows = summary["rows"]
    assert len(rows) == 2
    assert all(r["ratio_clairvoyant"] is not None and r["ratio_best_classical"] is not None for r in rows)
    assert all(0 < r["ratio_clairvoyant"] < 1 for r in rows)  # the planner knows the future
    assert "/ clairvoyant" in (tmp_path / "c" / "report.md").read_text()


def test_an_event_is_measured_from_the_start() -> None:
    """A pulse (the transient family) is measured from t = 0, so the energy it brings counts
    however fast a controller damps it; the settle window stays for the other families."""
    from dataclasses import replace

    from frictiongym.eval.evaluate import unmeasured_start

    pulse = Scenario.from_env_id(
        IDEAL, excitation={"kind": "transient", "shape": "pulse", "peak": 400.0, "width": 0.004}
    )
    assert unmeasured_start(SETTINGS, pulse) == 0.0 and realization_setup_of(SETTINGS, pulse).transient == 0.0
    assert unmeasured_start(SETTINGS, band()) == SETTINGS.transient
    other = replace(SETTINGS, transient=0.1)

    def power(sc: Scenario, settings: EvalSettings) -> float:
        return evaluate_agent(ConstantAgent(sc, 50.0), sc, settings, reference_power=(None, 1.0)).power.mean

    assert power(pulse, SETTINGS) == power(pulse, other) > 0  # the settle time does not apply
    assert power(band(), SETTINGS) != power(band(), other)
