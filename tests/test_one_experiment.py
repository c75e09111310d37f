"""A scenario means one experiment in training, tuning and evaluation: evaluation never rewrites it.

A sweep's time base is its own ``duration`` (fixed when the scenario is built), so an episode of
another length runs the same sweep; a time-indexed excitation (sweep, transient, record) is
evaluated over its scenario's own ``episode_duration``, a stationary one may be evaluated over
longer episodes than it is trained on.
"""

from __future__ import annotations

import numpy as np
import pytest

from frictiongym.envs.excitation import Sweep
from frictiongym.envs.scenario import Scenario
from frictiongym.eval.evaluate import EvalSettings, evaluate_agent, evaluation_duration

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
SWEEP = {"kind": "sweep", "f_start": 20.0, "f_end": 120.0, "amplitude": 60.0, "law": "linear"}


def test_a_sweep_keeps_its_own_duration():
    sc = Scenario.from_env_id(IDEAL, episode_duration=1.0, excitation=SWEEP)
    assert isinstance(sc.excitation, Sweep) and sc.excitation.duration == 1.0
    longer = sc.replace(episode_duration=0.5)
    assert longer.excitation == sc.excitation  # the same sweep, whatever the episode length
    # the first 0.5 s of the forcing are the same in both: one experiment, cut shorter
    rng = np.random.default_rng(0)
    a = sc.excitation.realize(np.random.default_rng(0), 2000.0, 2000)
    b = longer.excitation.realize(rng, 2000.0, 1000)
    assert np.array_equal(a[:1001], b)
    # the instantaneous frequency reaches f_end at the sweep's end and holds it after
    assert sc.excitation.frequency(np.array([1.0, 1.5]), 1.0).tolist() == [120.0, 120.0]
    with pytest.raises(ValueError, match="duration"):
        Sweep(duration=-1.0)


def test_stationary_or_time_indexed():
    tone = Scenario.from_env_id(IDEAL)
    band = Scenario.from_env_id(IDEAL, excitation={"kind": "band", "centre": 45.0, "bandwidth": 20.0, "rms": 40.0})
    sweep = Scenario.from_env_id(IDEAL, excitation=SWEEP)
    pulse = Scenario.from_env_id(IDEAL, excitation={"kind": "transient", "shape": "pulse", "peak": 400.0})
    assert tone.is_stationary and band.is_stationary
    assert not sweep.is_stationary and not pulse.is_stationary
    s = EvalSettings(episode_duration=0.5)
    assert evaluation_duration(s, tone) == 0.5
    assert evaluation_duration(s, sweep.replace(episode_duration=0.3)) == 0.3


def test_evaluation_runs_the_sweep_as_trained():
    # the scenario says 0.3 s; the evaluation's 0.5 s episodes would have been another sweep
    sc = Scenario.from_env_id(IDEAL, episode_duration=0.3, excitation=SWEEP)
    from frictiongym.agents.registry import make_agent

    settings = EvalSettings(seeds=(0,), episodes=2, episode_duration=0.5, transient=0.1, quick=True)
    agent = make_agent("constant:50", scenario=sc)
    res = evaluate_agent(agent, sc, settings, reference_power=(None, 1.0))
    assert res.trace["time"].shape[0] == round(0.3 * sc.control_rate)
    assert sc.excitation.duration == 0.3
