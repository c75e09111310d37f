"""Interval estimates over runs x tasks, rliable's definitions in plain numpy.

A benchmark entry (one algorithm on one suite) is a ``(runs, tasks)`` matrix of normalized
scores: one row per training seed, one column per scenario, e.g. a policy's score over the
scenario's best constant. Following Agarwal et al., *Deep Reinforcement Learning at the Edge of
the Statistical Precipice* (NeurIPS 2021; the ``rliable`` library), with no dependency on it:

* **IQM**, the interquartile mean: the mean of the middle 50 % of all ``runs x tasks`` scores
  (``scipy.stats.trim_mean(x, 0.25)`` of the flattened matrix: ``int(0.25 n)`` scores cut at
  each end of the sorted ``n`` scores);
* **mean** of all scores;
* their 95 % **stratified bootstrap** intervals: every replication resamples, for each task on
  its own, ``runs`` rows with replacement (a seed's run on one task is drawn independently of
  its run on the others), and the interval is the percentile interval of the statistic over
  the replications (rliable's ``StratifiedBootstrap`` with its default ``percentile`` method);
* the **performance profile**: the fraction of ``runs x tasks`` scores above each threshold
  ``tau``, with the same bootstrap's percentile bands;
* the **probability of improvement** of X over Y: per task, ``P(X > Y) + 0.5 P(X = Y)`` over
  all pairs of X's and Y's runs (the Mann-Whitney U statistic over ``n m``), averaged over the
  tasks; its interval resamples X's and Y's runs independently within each task (rliable's
  ``StratifiedIndependentBootstrap``);
* the **worst pair**: the (run, task) of the smallest score.

Every function is vectorized over the replications (one ``(reps, runs, tasks)`` array) and seeded
(``seed``, default 0: the same input gives the same interval). Degenerate input (not a 2-D
matrix, an empty axis, a non-finite score, a confidence outside (0, 1), fewer than one
replication) raises ValueError naming the argument.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

#: Bootstrap replications (rliable's default is 50 000; 2 000 keeps a table of many entries fast,
#: and the percentile end points move by about 0.1 % of the width between seeds).
BOOTSTRAP_REPS = 2000
CONFIDENCE = 0.95
#: Fraction cut at each end for the interquartile mean.
IQM_CUT = 0.25


@dataclass(frozen=True)
class Interval:
    """A point estimate and its bootstrap percentile interval."""

    estimate: float
    low: float
    high: float
    confidence: float
    reps: int

    @property
    def width(self) -> float:
        return self.high - self.low

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    def text(self, spec: str = ".3f") -> str:
        """``estimate [low, high]``."""
        return f"{self.estimate:{spec}} [{self.low:{spec}}, {self.high:{spec}}]"


@dataclass(frozen=True)
class Profile:
    """A performance profile: the fraction of scores above each ``tau``, with its bands."""

    taus: np.ndarray
    fraction: np.ndarray
    low: np.ndarray
    high: np.ndarray
    confidence: float

    def as_dict(self) -> dict[str, Any]:
        return {
            "taus": self.taus.tolist(),
            "fraction": self.fraction.tolist(),
            "low": self.low.tolist(),
            "high": self.high.tolist(),
            "confidence": self.confidence,
        }


# ---------------------------------------------------------------------------- checks
def check_scores(scores: Any, name: str = "scores") -> np.ndarray:
    """``scores`` as a float (runs, tasks) matrix; ValueError naming ``name`` unless it is 2-D with
    at least one run and one task and every entry finite."""
    x = np.asarray(scores, dtype=np.float64)
    if x.ndim != 2:
        raise ValueError(f"{name} must be a 2-D (runs, tasks) matrix, got shape {x.shape}")
    if x.shape[0] < 1 or x.shape[1] < 1:
        raise ValueError(f"{name} needs at least 1 run and 1 task, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} must be finite (got NaN or inf)")
    return x


def _check_settings(reps: int, confidence: float) -> None:
    if isinstance(reps, bool) or not isinstance(reps, (int, np.integer)) or reps < 1:
        raise ValueError(f"reps must be an integer >= 1, got {reps!r}")
    if not (isinstance(confidence, (int, float)) and 0.0 < confidence < 1.0):
        raise ValueError(f"confidence must lie in (0, 1), got {confidence!r}")


# ---------------------------------------------------------------------------- statistics
def iqm(scores: Any, axis: int | None = None) -> Any:
    """The interquartile mean of ``scores`` (all entries, or along ``axis`` of a batch): the mean
    of the sorted scores with ``int(0.25 n)`` cut at each end (``scipy.stats.trim_mean(., 0.25)``)."""
    x = np.asarray(scores, dtype=np.float64)
    flat = x.reshape(-1) if axis is None else np.moveaxis(x, axis, -1)
    n = flat.shape[-1]
    if n == 0:
        raise ValueError("scores must not be empty")
    cut = int(IQM_CUT * n)
    middle = np.sort(flat, axis=-1)[..., cut : n - cut]
    out = middle.mean(axis=-1)
    return float(out) if np.ndim(out) == 0 else out


def _batched_iqm(batch: np.ndarray) -> np.ndarray:
    """IQM of each replication of a (reps, runs, tasks) batch."""
    return np.asarray(iqm(batch.reshape(batch.shape[0], -1), axis=-1))


def _batched_mean(batch: np.ndarray) -> np.ndarray:
    return batch.reshape(batch.shape[0], -1).mean(axis=-1)


#: Aggregate statistics by name: function of a (reps, runs, tasks) batch -> (reps,).
STATISTICS: dict[str, Callable[[np.ndarray], np.ndarray]] = {"iqm": _batched_iqm, "mean": _batched_mean}


def stratified_resamples(scores: np.ndarray, reps: int, rng: np.random.Generator) -> np.ndarray:
    """(reps, runs, tasks): per replication and task, ``runs`` rows drawn with replacement."""
    runs, tasks = scores.shape
    rows = rng.integers(0, runs, size=(reps, runs, tasks))
    return scores[rows, np.arange(tasks)[None, None, :]]


def _percentiles(values: np.ndarray, confidence: float) -> tuple[Any, Any]:
    alpha = 100.0 * (1.0 - confidence) / 2.0
    low, high = np.percentile(values, [alpha, 100.0 - alpha], axis=0)
    return low, high


def interval_estimates(
    scores: Any,
    statistics: Sequence[str] = ("iqm", "mean"),
    reps: int = BOOTSTRAP_REPS,
    confidence: float = CONFIDENCE,
    seed: int = 0,
) -> dict[str, Interval]:
    """Each statistic of ``statistics`` (``iqm``, ``mean``) of a (runs, tasks) matrix with its
    stratified bootstrap percentile interval (one set of resamples for all of them)."""
    x = check_scores(scores)
    _check_settings(reps, confidence)
    unknown = [s for s in statistics if s not in STATISTICS]
    if unknown or not statistics:
        raise ValueError(f"statistics must be a non-empty subset of {', '.join(STATISTICS)}, got {list(statistics)}")
    batch = stratified_resamples(x, reps, np.random.default_rng(seed))
    out = {}
    for name in statistics:
        low, high = _percentiles(STATISTICS[name](batch), confidence)
        point = float(STATISTICS[name](x[None])[0])
        out[name] = Interval(point, float(low), float(high), float(confidence), int(reps))
    return out


def performance_profile(
    scores: Any,
    taus: Any,
    reps: int = BOOTSTRAP_REPS,
    confidence: float = CONFIDENCE,
    seed: int = 0,
) -> Profile:
    """The fraction of the (runs, tasks) scores strictly above each of ``taus``, with stratified
    bootstrap percentile bands."""
    x = check_scores(scores)
    _check_settings(reps, confidence)
    t = np.asarray(taus, dtype=np.float64).reshape(-1)
    if t.size == 0 or not np.all(np.isfinite(t)):
        raise ValueError(f"taus must be a non-empty list of finite thresholds, got {taus!r}")
    batch = stratified_resamples(x, reps, np.random.default_rng(seed)).reshape(reps, -1)
    fractions = (batch[:, :, None] > t[None, None, :]).mean(axis=1)  # (reps, taus)
    low, high = _percentiles(fractions, confidence)
    point = (x.reshape(-1, 1) > t[None, :]).mean(axis=0)
    return Profile(t, point, np.asarray(low), np.asarray(high), float(confidence))


def _improvement(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) + 0.5 P(X = Y) per task averaged over tasks, for batches (..., n, tasks), (..., m, tasks)."""
    diff = x[..., :, None, :] - y[..., None, :, :]  # (..., n, m, tasks)
    per_task = (diff > 0).mean(axis=(-3, -2)) + 0.5 * (diff == 0).mean(axis=(-3, -2))
    return per_task.mean(axis=-1)


def probability_of_improvement(
    x: Any,
    y: Any,
    reps: int = BOOTSTRAP_REPS,
    confidence: float = CONFIDENCE,
    seed: int = 0,
) -> Interval:
    """P(X > Y) of the (n, tasks) scores ``x`` over the (m, tasks) scores ``y`` (same tasks, in the
    same column order; n and m may differ), with its independent stratified bootstrap interval."""
    a, b = check_scores(x, "x"), check_scores(y, "y")
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"x and y must have the same tasks (columns), got {a.shape[1]} and {b.shape[1]}")
    _check_settings(reps, confidence)
    rng = np.random.default_rng(seed)
    ra, rb = stratified_resamples(a, reps, rng), stratified_resamples(b, reps, rng)
    low, high = _percentiles(_improvement(ra, rb), confidence)
    return Interval(float(_improvement(a, b)), float(low), float(high), float(confidence), int(reps))


def worst_pair(scores: Any, runs: Sequence[Any] | None = None, tasks: Sequence[Any] | None = None) -> dict[str, Any]:
    """The smallest score and where it is: ``{"run", "task", "score"}`` (the labels of ``runs`` and
    ``tasks`` where given, else the indices; the first in row-major order on a tie)."""
    x = check_scores(scores)
    for name, labels, size in (("runs", runs, x.shape[0]), ("tasks", tasks, x.shape[1])):
        if labels is not None and len(labels) != size:
            raise ValueError(f"{name} must have {size} labels (one per {name[:-1]}), got {len(labels)}")
    i, j = np.unravel_index(int(np.argmin(x)), x.shape)
    return {
        "run": int(i) if runs is None else runs[int(i)],
        "task": int(j) if tasks is None else tasks[int(j)],
        "score": float(x[i, j]),
    }
