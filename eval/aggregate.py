"""Statistics across the scenarios of an evaluation (a suite), with ``rliable``.

Per agent, each episode's measured score (:func:`~frictiongym.envs.rollout.window_score`) is
divided by its own scenario's reference:

* ``best_constant``: the best constant command found on the simulator for that scenario;
* ``best_classical``: the best classical semi-active law evaluated in that scenario (the
  highest mean power among switching, modulated, lyapunov, clipped-optimal ... that ran); for a
  scenario without the single tone the best of all of them tuned on its evaluation episodes
  (``ScenarioResult.best_classical``), if higher;
* ``best_known``: the best known periodic programme, with ``--optimum`` (``optimum``, its 0.2 name, is accepted);
* ``clairvoyant``: the clairvoyant reference of a scenario without the single tone (a planner
  that knows the coming force, :mod:`frictiongym.agents.clairvoyant`).

The ratios form a (episodes x scenarios) matrix per agent. Following Agarwal et al., *Deep
Reinforcement Learning at the Edge of the Statistical Precipice*, NeurIPS 2021, the suite is
summarized by the **interquartile mean** (IQM) of all ratios and by the **worst case** (the
smallest per-scenario mean ratio), each with a 95 % stratified-bootstrap interval
(``rliable.library.get_interval_estimates``: episodes resampled within each scenario), and by a
performance profile (the fraction of episodes whose ratio exceeds tau).

``rliable`` is in the ``stats`` extra (and in ``train``); without it the aggregate says so in
one line (:class:`MissingStatistics`).
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .evaluate import EvalResult, ScenarioResult

#: Agents counted as "classical laws" for the best_classical reference.
CLASSICAL_LAWS = ("switching", "modulated", "lyapunov", "clipped-optimal", "clipped-optimal-lugre")
REFERENCES = ("best_constant", "best_classical", "best_known", "clairvoyant")
#: Reference names of 0.2, still accepted (one release): old -> new.
REFERENCE_ALIASES = {"optimum": "best_known"}
#: Bootstrap replications of the intervals, and of the performance profile's bands (each of
#: its replications evaluates every tau, so it takes fewer).
BOOTSTRAP_REPS = 2000
PROFILE_REPS = 200


class MissingStatistics(ImportError):
    """rliable is not installed."""


@dataclass(frozen=True)
class Aggregate:
    """One agent's suite statistics against one reference (ratios, dimensionless)."""

    agent: str
    reference: str
    iqm: float
    iqm_low: float
    iqm_high: float
    worst: float
    worst_low: float
    worst_high: float
    worst_scenario: str
    mean: float
    n_scenarios: int
    n_episodes: int

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def _classical_reference(s: ScenarioResult) -> float | None:
    powers = [a.power.mean for a in s.agents if a.kind in CLASSICAL_LAWS]
    if s.best_classical is not None:
        powers.append(float(s.best_classical["power"]))
    return max(powers) if powers else None


def ratio_matrices(result: EvalResult, reference: str) -> dict[str, np.ndarray]:
    """Agent -> (episodes, scenarios) matrix of episode power / the scenario's reference.

    Each agent's matrix spans the scenarios it could act in (an agent left out of a scenario,
    :attr:`ScenarioResult.skipped`, has fewer columns); ``best_classical`` needs a classical law
    in every scenario (ValueError otherwise: there is no valid reference)."""
    reference = REFERENCE_ALIASES.get(reference, reference)
    if reference not in REFERENCES:
        raise ValueError(f"reference must be one of {REFERENCES}, got {reference!r}")
    scenarios = result.scenarios
    refs = []
    for s in scenarios:
        if reference == "best_constant":
            ref: float | None = float(s.best_constant["power"])
        elif reference == "best_known":
            if s.optimum is None:
                raise ValueError(f"no best known programme for {s.label}: evaluate with --optimum")
            ref = float(s.optimum["power"])
        elif reference == "clairvoyant":
            if s.clairvoyant is None:
                raise ValueError(
                    f"no clairvoyant reference for {s.label} (computed for scenarios without the single tone)"
                )
            ref = float(s.clairvoyant["power"])
        else:
            ref = _classical_reference(s)
        if ref is None:
            raise ValueError(
                f"no best classical law in {s.label}: evaluate at least one of {', '.join(CLASSICAL_LAWS)} for this ratio"
            )
        if not ref > 0:
            raise ValueError(f"the {reference} reference of {s.label} is {ref!r} W; its ratios are undefined")
        refs.append(ref)
    names: list[str] = []
    for s in scenarios:
        names += [a.agent for a in s.agents if a.agent not in names]
    out: dict[str, np.ndarray] = {}
    for name in names:
        # each agent over the scenarios it could act in (see ScenarioResult.skipped)
        # the measured score of each episode (window_score), as every ratio of the evaluation
        cols = [a.score / ref for s, ref in zip(scenarios, refs, strict=True) for a in s.agents if a.agent == name]
        out[name] = np.stack(cols, axis=1)
    return out


def _rliable() -> Any:
    try:
        from rliable import library
    except ImportError as exc:
        raise MissingStatistics(
            "the suite statistics (IQM, worst case, bootstrap CIs) need rliable: pip install 'frictiongym[stats]'"
        ) from exc
    return library


def aggregate(
    result: EvalResult, reference: str = "best_constant", reps: int = BOOTSTRAP_REPS, seed: int = 0
) -> list[Aggregate]:
    """IQM and worst case (with 95 % stratified-bootstrap intervals) of each agent's ratios."""
    library = _rliable()
    matrices = ratio_matrices(result, reference)
    labels = {name: [s.label for s in result.scenarios if any(a.agent == name for a in s.agents)] for name in matrices}

    def stats(x: np.ndarray) -> np.ndarray:
        flat = np.sort(x.reshape(-1))
        n = flat.size
        lo, hi = int(np.floor(0.25 * n)), int(np.ceil(0.75 * n))
        iqm = float(np.mean(flat[lo:hi])) if hi > lo else float(np.mean(flat))
        return np.array([iqm, float(np.min(np.mean(x, axis=0)))])

    with warnings.catch_warnings():
        # arch, under rliable, warns that RandomState is deprecated; the seed still fixes the CIs
        warnings.simplefilter("ignore", FutureWarning)
        point, intervals = library.get_interval_estimates(
            matrices, stats, reps=reps, random_state=np.random.RandomState(seed)
        )
    out = []
    for name, x in matrices.items():
        ci = np.asarray(intervals[name])
        means = x.mean(axis=0)
        out.append(
            Aggregate(
                agent=name,
                reference=reference,
                iqm=float(point[name][0]),
                iqm_low=float(ci[0, 0]),
                iqm_high=float(ci[1, 0]),
                worst=float(point[name][1]),
                worst_low=float(ci[0, 1]),
                worst_high=float(ci[1, 1]),
                worst_scenario=labels[name][int(np.argmin(means))],
                mean=float(x.mean()),
                n_scenarios=x.shape[1],
                n_episodes=x.shape[0],
            )
        )
    return out


def performance_profile(result: EvalResult, reference: str = "best_constant", points: int = 51) -> dict[str, Any]:
    """Fraction of episodes with ratio > tau for tau on a grid spanning every agent's ratios,
    with 95 % bootstrap bands (``rliable.library.create_performance_profile``)."""
    library = _rliable()
    matrices = ratio_matrices(result, reference)
    allv = np.concatenate([m.reshape(-1) for m in matrices.values()])
    taus = np.linspace(max(0.0, float(allv.min()) * 0.95), float(allv.max()) * 1.02, points)
    profiles, cis = library.create_performance_profile(matrices, taus, reps=PROFILE_REPS)
    return {"tau": taus, "profiles": profiles, "cis": cis, "reference": reference}


def format_aggregate(rows: list[Aggregate]) -> str:
    """The suite table: one line per agent and reference."""
    aw = max(28, *(len(r.agent) for r in rows)) if rows else 28
    head = f"  {'agent':<{aw}} {'ratio to':<15} {'IQM [95% CI]':>24} {'worst [95% CI]':>24}  worst scenario"
    lines = [head, "  " + "-" * (len(head) - 2)]
    for r in rows:
        lines.append(
            f"  {r.agent:<{aw}} {r.reference:<15} {r.iqm:>7.3f} [{r.iqm_low:.3f}, {r.iqm_high:.3f}] "
            f"{r.worst:>7.3f} [{r.worst_low:.3f}, {r.worst_high:.3f}]  {r.worst_scenario}"
        )
    return "\n".join(lines)


def ratio_table(result: EvalResult) -> str:
    """Per scenario (rows), each agent's mean ratio to the best constant (columns), plus the
    best constant's power: the compact table of a suite."""
    agents: list[str] = []
    for s in result.scenarios:
        agents += [a.agent for a in s.agents if a.agent not in agents]
    width = max(10, *(len(a) for a in agents))
    # scenarios without the single tone also have the best tuned classical law and the clairvoyant reference
    extra = any(s.clairvoyant is not None or s.best_classical is not None for s in result.scenarios)
    ref_head = f" {'classical (W)':>13} {'clairv. (W)':>11} {'clairv./const':>13}" if extra else ""
    sw = max(34, *(len(s.label) for s in result.scenarios)) if result.scenarios else 34
    head = f"  {'scenario':<{sw}} {'best const (W)':>14}{ref_head} " + " ".join(f"{a:>{width}}" for a in agents)
    lines = ["mean P_dis / best constant per scenario:", head, "  " + "-" * (len(head) - 2)]
    for s in result.scenarios:
        by = {a.agent: a for a in s.agents}
        cells = " ".join(
            f"{by[a].ratio_best_constant.mean:>{width}.3f}" if a in by else f"{'-':>{width}}" for a in agents
        )
        refs = ""
        if extra:
            bc = float(s.best_constant["power"])
            cl = "-" if s.best_classical is None else f"{float(s.best_classical['power']):.3f}"
            cv = "-" if s.clairvoyant is None else f"{float(s.clairvoyant['power']):.3f}"
            ratio = "-" if s.clairvoyant is None or not bc > 0 else f"{float(s.clairvoyant['power']) / bc:.3f}"
            refs = f" {cl:>13} {cv:>11} {ratio:>13}"
        lines.append(f"  {s.label:<{sw}} {float(s.best_constant['power']):>14.3f}{refs} {cells}")
    return "\n".join(lines)
