"""Tuning of baseline gains on the simulator: batched scoring and two derivative-free searches.

A candidate is scored by the mean steady-state contact dissipation it reaches in the native
vector env (:func:`frictiongym.envs.rollout.run_episodes`, the same code path as the
evaluation), over a few episodes with different excitation phases. All candidates of one
search level run as rows of one vector env (one parallel kernel call per control step), and
every candidate sees the same episode seeds (common random numbers), so comparisons between
candidates are not blurred by the phase draw.

* :func:`zoom_search`: a dense grid over a box (linear or log axes), then repeatedly a finer
  grid around the best point. For the one- and two-gain laws this is robust to the
  non-unimodal power curves of stick-slip (a local 1-D method can be trapped by the kinks
  where sticking sets in) and costs a few batched rollouts.
* :func:`cross_entropy_search`: the cross-entropy method (Rubinstein & Kroese, *The
  Cross-Entropy Method*, Springer 2004) with a diagonal Gaussian, for the open-loop schedule's
  Fourier coefficients; each generation is one batched rollout.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..envs.make import make_vec
from ..envs.scenario import Scenario
from .cache import TuningCache, cache_key, default_cache

#: A function building the batched policy for the candidate of every row: rows -> Policy.
PolicyFactory = Callable[[np.ndarray], Callable[[np.ndarray, Any, np.ndarray], tuple[np.ndarray, Any]]]


@dataclass(frozen=True)
class TuningSetup:
    """How candidates are scored on the simulator (part of the cache key).

    Defaults: 4 episodes from rest with random excitation phases (the switching instants fall
    differently on the control grid, which moves the power by a few %), 0.25 s long, the first
    0.1 s not measured (the start-up transient has decayed to below 0.1 % of the power after
    0.1 s at 80 Hz for the constant and switching laws, a one-off measurement that no result
    file holds; the viscous time constant 2m/c of
    Table 1 is 64 ms and friction shortens it). Grid searches use ``grid`` points per axis on
    ``levels`` successively finer grids (a resolution of 1/((grid-1)/2)^(levels-1)/(grid-1)
    of each axis: 1/54 by default).

    ``episode_seeds``: the reset seed of each episode (as many as ``episodes``) instead of
    ``seed, seed + 1, ...``; an excitation other than the single tone is tuned on the very
    realizations it is evaluated on this way (common random numbers with the evaluation, see
    :func:`realization_setup`)."""

    episodes: int = 4
    duration: float = 0.25
    transient: float = 0.1
    seed: int = 0
    grid: int = 7
    levels: int = 3
    episode_seeds: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.episodes, int) and self.episodes >= 1):
            raise ValueError(f"episodes must be an integer >= 1, got {self.episodes!r}")
        if not (isinstance(self.grid, int) and self.grid >= 3):
            raise ValueError(f"grid must be an integer >= 3, got {self.grid!r}")
        if not (isinstance(self.levels, int) and self.levels >= 1):
            raise ValueError(f"levels must be an integer >= 1, got {self.levels!r}")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ValueError(f"duration must lie in (0, inf) s, got {self.duration!r}")
        if not (math.isfinite(self.transient) and 0 <= self.transient < self.duration):
            raise ValueError(f"transient must lie in [0, duration) s, got {self.transient!r}")
        if self.episode_seeds is not None:
            seeds = tuple(self.episode_seeds)
            if len(seeds) != self.episodes or any(
                isinstance(x, bool) or not isinstance(x, (int, np.integer)) or x < 0 for x in seeds
            ):
                raise ValueError(
                    f"episode_seeds must hold {self.episodes} (episodes) non-negative integers, got {list(seeds)!r}"
                )
            object.__setattr__(self, "episode_seeds", tuple(int(x) for x in seeds))

    @property
    def seeds(self) -> list[int]:
        """The reset seed of each scored episode."""
        if self.episode_seeds is not None:
            return list(self.episode_seeds)
        return [self.seed + i for i in range(self.episodes)]

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        if self.episode_seeds is None:
            del d["episode_seeds"]  # (the cache keys of the seeded-by-offset setups stay as they were)
        else:
            d["episode_seeds"] = list(self.episode_seeds)
        return d


def realization_setup(
    seeds: Sequence[int], duration: float, transient: float, grid: int = 7, levels: int = 3
) -> TuningSetup:
    """A setup that scores every candidate on exactly the episodes ``seeds`` of ``duration`` s
    (the first ``transient`` s not measured): the evaluation's own realizations. Tuned this way a
    law's score *is* its evaluation score (in-sample: the best found on these realizations)."""
    return TuningSetup(
        episodes=len(seeds),
        duration=duration,
        transient=transient,
        grid=grid,
        levels=levels,
        episode_seeds=tuple(int(x) for x in seeds),
    )


#: A quick setup for tests and smoke runs (2 episodes of 0.2 s, coarser grids).
QUICK_SETUP = TuningSetup(episodes=2, duration=0.2, transient=0.1, grid=5, levels=2)


def tuning_scenario(scenario: Scenario, setup: TuningSetup) -> Scenario:
    """The env candidates are scored on: the evaluated scenario itself (observation options,
    noise, start, control rate and all), with episodes of ``setup.duration``."""
    return scenario.replace(episode_duration=setup.duration)


def score_candidates(
    scenario: Scenario,
    policy_for_rows: PolicyFactory,
    n_candidates: int,
    setup: TuningSetup,
) -> np.ndarray:
    """Mean measured score (W, :func:`~frictiongym.envs.rollout.window_score`) of each of ``n_candidates`` candidates.

    ``policy_for_rows(candidate_index_of_each_row)`` returns the batched policy; row ``r`` of the
    vector env runs candidate ``r // episodes`` on episode seed ``setup.seeds[r % episodes]``."""
    from ..envs.rollout import episode_steps, run_episodes

    e = setup.episodes
    rows = np.repeat(np.arange(n_candidates), e)
    venv = make_vec(tuning_scenario(scenario, setup), rows.size)
    steps, skip = episode_steps(setup.duration, setup.transient, scenario.control_rate)
    seeds = [setup.seeds[r % e] for r in range(rows.size)]
    result = run_episodes(venv, policy_for_rows(rows), steps, skip, seeds)
    venv.close()
    return result.score.reshape(n_candidates, e).mean(axis=1)


@dataclass(frozen=True)
class Axis:
    """One search dimension: ``name`` in [``low``, ``high``] (SI units), searched on a log scale if ``log``."""

    name: str
    low: float
    high: float
    log: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low <= self.high):
            raise ValueError(f"axis {self.name!r} needs finite low <= high, got [{self.low!r}, {self.high!r}]")
        if self.log and self.low <= 0:
            raise ValueError(f"axis {self.name!r} is logarithmic and needs low > 0, got {self.low!r}")

    def to_unit(self, x: np.ndarray) -> np.ndarray:
        lo, hi = (math.log(self.low), math.log(self.high)) if self.log else (self.low, self.high)
        v = np.log(x) if self.log else np.asarray(x, dtype=np.float64)
        return (v - lo) / (hi - lo) if hi > lo else np.zeros_like(v)

    def from_unit(self, t: np.ndarray) -> np.ndarray:
        lo, hi = (math.log(self.low), math.log(self.high)) if self.log else (self.low, self.high)
        v = lo + np.clip(t, 0.0, 1.0) * (hi - lo)
        return np.exp(v) if self.log else v


@dataclass(frozen=True)
class SearchResult:
    best: np.ndarray  # the best point (SI units, one entry per axis)
    score: float  # its score
    evaluations: int  # candidates scored


def zoom_search(
    score: Callable[[np.ndarray], np.ndarray], axes: Sequence[Axis], grid: int = 9, levels: int = 3
) -> SearchResult:
    """Maximize ``score`` (candidates (m, d) -> scores (m,)) over the box of ``axes``.

    Level 0 scores a ``grid``^d lattice of the whole box; every further level a lattice of the
    same size over +-1 spacing of the previous lattice around the best point so far."""
    d = len(axes)
    lo = np.zeros(d)
    hi = np.ones(d)
    best_t: np.ndarray | None = None
    best_score = -math.inf
    n_eval = 0
    for _ in range(levels):
        ticks = [np.linspace(lo[i], hi[i], grid) for i in range(d)]
        mesh = np.stack(np.meshgrid(*ticks, indexing="ij"), axis=-1).reshape(-1, d)
        points = np.stack([axes[i].from_unit(mesh[:, i]) for i in range(d)], axis=1)
        scores = np.asarray(score(points), dtype=np.float64).reshape(-1)
        n_eval += len(points)
        if not np.all(np.isfinite(scores)):
            raise ValueError("a tuning candidate scored NaN or inf; the simulator or the law is broken")
        i_best = int(np.argmax(scores))
        if scores[i_best] > best_score:
            best_score = float(scores[i_best])
            best_t = mesh[i_best]
        assert best_t is not None
        span = (hi - lo) / (grid - 1)
        lo = np.clip(best_t - span, 0.0, 1.0)
        hi = np.clip(best_t + span, 0.0, 1.0)
    assert best_t is not None
    best = np.array([axes[i].from_unit(np.array(best_t[i])) for i in range(d)], dtype=np.float64)
    return SearchResult(best=best, score=best_score, evaluations=n_eval)


def cross_entropy_search(
    score: Callable[[np.ndarray], np.ndarray],
    mean: np.ndarray,
    std: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    population: int = 48,
    elites: int = 8,
    generations: int = 20,
    seed: int = 0,
) -> SearchResult:
    """Maximize ``score`` with the cross-entropy method (diagonal Gaussian, samples clipped to
    [low, high]); the incumbent best is carried into every generation (elitism)."""
    if not 1 <= elites < population:
        raise ValueError(f"elites must lie in [1, population), got {elites} of {population}")
    rng = np.random.default_rng(seed)
    mu = np.asarray(mean, dtype=np.float64).copy()
    sd = np.asarray(std, dtype=np.float64).copy()
    best = mu.copy()
    best_score = -math.inf
    n_eval = 0
    for g in range(generations):
        pop = np.clip(mu + sd * rng.standard_normal((population, mu.size)), low, high)
        pop[0] = best if g else mu
        scores = np.asarray(score(pop), dtype=np.float64).reshape(-1)
        n_eval += population
        if not np.all(np.isfinite(scores)):
            raise ValueError("a tuning candidate scored NaN or inf; the simulator or the law is broken")
        order = np.argsort(scores)[::-1]
        if scores[order[0]] > best_score:
            best_score = float(scores[order[0]])
            best = pop[order[0]].copy()
        elite = pop[order[:elites]]
        mu = elite.mean(axis=0)
        sd = np.maximum(elite.std(axis=0), 1e-3 * np.asarray(std))
    return SearchResult(best=best, score=best_score, evaluations=n_eval)


def cached(
    kind: str,
    scenario: Scenario,
    settings: dict[str, Any],
    compute: Callable[[], dict[str, Any]],
    cache: TuningCache | None = None,
) -> dict[str, Any]:
    """``compute()`` once per (kind, scenario, settings, code); later calls return the stored result."""
    store = default_cache() if cache is None else cache
    key = cache_key(kind, scenario, settings)
    hit = store.get(kind, key)
    if hit is not None:
        return hit
    result = compute()
    store.put(kind, key, result)
    return result
