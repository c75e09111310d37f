"""Interval statistics over runs x tasks (frictiongym.eval.intervals), on tiny synthetic sets."""

from __future__ import annotations

import numpy as np
import pytest

from frictiongym.eval.intervals import (
    interval_estimates,
    iqm,
    performance_profile,
    probability_of_improvement,
    worst_pair,
)


def test_iqm_of_a_known_set() -> None:
    # 2 seeds x 4 scenarios: 8 scores 1..8; the middle 50 % are 3, 4, 5, 6
    scores = np.array([[1.0, 8.0, 3.0, 6.0], [5.0, 2.0, 7.0, 4.0]])
    assert iqm(scores) == pytest.approx((3 + 4 + 5 + 6) / 4)
    est = interval_estimates(scores, reps=500)
    assert est["iqm"].estimate == pytest.approx(4.5)
    assert est["mean"].estimate == pytest.approx(4.5)
    for name in ("iqm", "mean"):
        assert est[name].low <= 4.5 <= est[name].high
        assert est[name].low < est[name].high


def test_iqm_cuts_a_quarter_at_each_end() -> None:
    # 3 x 4 = 12 scores: int(0.25 * 12) = 3 cut at each end; an outlier moves the mean, not the IQM
    scores = np.arange(12.0).reshape(3, 4)
    scores[0, 0] = -1000.0
    assert iqm(scores) == pytest.approx(np.mean([3, 4, 5, 6, 7, 8]))
    assert np.mean(scores) < 0


def test_stratified_bootstrap_keeps_each_task_in_its_column() -> None:
    # tasks at very different levels, constant within a task: every resample has the same IQM
    scores = np.array([[1.0, 10.0, 100.0, 1000.0]] * 3)
    est = interval_estimates(scores, reps=200)
    assert est["mean"].low == pytest.approx(est["mean"].high) == pytest.approx(1111.0 / 4)


def test_interval_covers_the_truth() -> None:
    # 200 synthetic studies of 8 seeds x 4 scenarios: the 95 % interval of the mean holds the
    # true mean in about 95 % of them (the bootstrap runs a little narrow at 8 seeds)
    rng = np.random.default_rng(1)
    truth = np.array([1.0, 1.1, 0.9, 1.05])  # per-scenario means; noise sd 0.05 per run
    hits = 0
    for k in range(200):
        scores = truth[None, :] + 0.05 * rng.standard_normal((8, truth.size))
        est = interval_estimates(scores, statistics=("mean",), reps=500, seed=k)["mean"]
        hits += est.low <= truth.mean() <= est.high
    assert 0.85 <= hits / 200 <= 0.99


def test_interval_shrinks_with_more_seeds() -> None:
    rng = np.random.default_rng(2)
    truth = np.array([1.0, 1.1, 0.9, 1.05])
    widths = []
    for runs in (4, 16, 64):
        scores = truth[None, :] + 0.05 * rng.standard_normal((runs, truth.size))
        est = interval_estimates(scores, reps=1000)
        widths.append(est["mean"].width)
        assert est["iqm"].low <= est["iqm"].estimate <= est["iqm"].high
    # the width goes as 1 / sqrt(runs): 4x more seeds, about half the width
    assert widths[2] < widths[1] < widths[0]
    assert widths[2] < 0.5 * widths[0]


def test_seeded() -> None:
    scores = np.random.default_rng(0).random((4, 3))
    a = interval_estimates(scores, reps=300, seed=3)["iqm"]
    b = interval_estimates(scores, reps=300, seed=3)["iqm"]
    c = interval_estimates(scores, reps=300, seed=4)["iqm"]
    assert a == b
    assert (a.low, a.high) != (c.low, c.high)


def test_performance_profile() -> None:
    scores = np.array([[0.5, 1.5], [1.0, 2.0]])
    prof = performance_profile(scores, taus=[0.0, 1.0, 1.75, 3.0], reps=200)
    np.testing.assert_allclose(prof.fraction, [1.0, 0.5, 0.25, 0.0])
    assert np.all(prof.low <= prof.fraction + 1e-12) and np.all(prof.fraction <= prof.high + 1e-12)
    assert prof.low[0] == prof.high[0] == 1.0


def test_probability_of_improvement() -> None:
    x = np.array([[2.0, 1.0], [3.0, 1.0]])
    y = np.array([[1.0, 1.0]])
    # task 0: X > Y always (1); task 1: ties only (0.5); mean 0.75
    poi = probability_of_improvement(x, y, reps=300)
    assert poi.estimate == pytest.approx(0.75)
    assert poi.low <= 0.75 <= poi.high
    # antisymmetric: P(Y > X) = 1 - P(X > Y)
    assert probability_of_improvement(y, x, reps=10).estimate == pytest.approx(0.25)


def test_worst_pair() -> None:
    scores = np.array([[1.0, 0.9, 1.2], [1.1, 1.0, 0.8]])
    assert worst_pair(scores) == {"run": 1, "task": 2, "score": 0.8}
    named = worst_pair(scores, runs=[0, 1], tasks=["a", "b", "c"])
    assert named["task"] == "c" and named["run"] == 1


@pytest.mark.parametrize(
    ("scores", "word"),
    [
        (np.ones(4), "scores"),
        (np.ones((0, 3)), "scores"),
        (np.array([[1.0, np.nan]]), "scores"),
    ],
)
def test_degenerate_scores_raise(scores: np.ndarray, word: str) -> None:
    with pytest.raises(ValueError, match=word):
        interval_estimates(scores)


def test_degenerate_settings_raise() -> None:
    ok = np.ones((2, 2))
    with pytest.raises(ValueError, match="reps"):
        interval_estimates(ok, reps=0)
    with pytest.raises(ValueError, match="confidence"):
        interval_estimates(ok, confidence=1.0)
    with pytest.raises(ValueError, match="statistics"):
        interval_estimates(ok, statistics=("median",))
    with pytest.raises(ValueError, match="taus"):
        performance_profile(ok, taus=[])
    with pytest.raises(ValueError, match="tasks"):
        probability_of_improvement(ok, np.ones((2, 3)))
    with pytest.raises(ValueError, match="tasks"):
        worst_pair(ok, tasks=["a"])


@pytest.mark.slow  # rliable's bootstrap loops in Python
def test_agrees_with_rliable() -> None:
    """The same definitions as rliable's (where it is installed): equal point estimates, and
    interval end points that differ only by bootstrap noise."""
    pytest.importorskip("rliable")
    from rliable import library as rly
    from rliable import metrics

    rng = np.random.default_rng(3)
    x = 1.0 + 0.1 * rng.standard_normal((5, 7))
    y = 0.98 + 0.1 * rng.standard_normal((5, 7))
    point, ci = rly.get_interval_estimates(
        {"x": x}, lambda s: np.array([metrics.aggregate_iqm(s), metrics.aggregate_mean(s)]), reps=1000
    )
    ours = interval_estimates(x, reps=1000)
    for k, name in enumerate(("iqm", "mean")):
        assert ours[name].estimate == pytest.approx(point["x"][k], rel=1e-12)
        tol = 0.15 * ours[name].width
        assert ours[name].low == pytest.approx(ci["x"][0, k], abs=tol)
        assert ours[name].high == pytest.approx(ci["x"][1, k], abs=tol)
    p, pci = rly.get_interval_estimates({"xy": (x, y)}, metrics.probability_of_improvement, reps=500)
    poi = probability_of_improvement(x, y, reps=500)
    assert poi.estimate == pytest.approx(float(p["xy"]))
    assert poi.low == pytest.approx(float(pci["xy"][0, 0]), abs=0.2 * poi.width)
    assert poi.high == pytest.approx(float(pci["xy"][1, 0]), abs=0.2 * poi.width)
