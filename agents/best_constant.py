"""The best constant command, found on the simulator (not from harmonic balance).

With the LuGre law (Stribeck effect, pre-sliding, stick-slip) the simulated power curve
P_dis(U) departs from Eq. (13); its maximum is found numerically by :func:`find_best_constant`:
a dense sweep of the whole command range, then finer sweeps around the best point
(:func:`~frictiongym.agents.tuning.zoom_search`), each sweep one batched call of
:func:`~frictiongym.envs.core.steady_state.steady_state_batch` (the Tables 2-3 measurement:
settle from rest, then whole cycles). A dense first sweep rather than a 1-D local method
(golden section) because the curve has kinks where sticking sets in (e.g. near pi F/(4 mu))
and may have a secondary maximum past them.

An excitation other than the single tone (a sum of tones, noise, a sweep, a transient, a
record; :mod:`frictiongym.envs.excitation`) has no steady state: its best constant is the one
that maximizes the **mean measured dissipation over a given set of episode realizations**
(:func:`find_best_constant_over_realizations`), scored on the native vector env with common
random numbers (every candidate sees the same episode seeds,
:func:`~frictiongym.agents.tuning.score_candidates`). Searched on the evaluation's own episodes
it is in-sample: the best constant *found on those realizations*, not a prediction for others.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..envs.core.analytic import sticking_normal_force
from ..envs.core.steady_state import DEFAULT_MEASURE_CYCLES, DEFAULT_SETTLE_TIME, steady_state_batch
from ..envs.scenario import Scenario
from ..envs.spaces import command_to_action
from .cache import TuningCache
from .constant import ConstantAgent
from .tuning import QUICK_SETUP, Axis, TuningSetup, cached, score_candidates, zoom_search

#: Points of each sweep and number of sweeps: 33 points over the range, then two zooms of
#: +-1 spacing, a resolution of 1/8192 of the command range (0.05 V or 0.03 N).
SWEEP_POINTS = 33
SWEEP_LEVELS = 3
#: The cheap sweep of ``quick`` runs (tests, smoke runs): 17 points, two levels.
QUICK_SWEEP = {"points": 17, "levels": 2}


@dataclass(frozen=True)
class BestConstant:
    """The best constant command of a scenario and its steady state (SI units)."""

    command: float  # V or N
    normal_force: float  # N, mean over the measurement
    power: float  # W, steady-state contact dissipation
    x_rms: float  # m
    friction_force_rms: float  # N
    a_over_f: float  # a/F = 4 mu F_N / (pi F): the normalized normal force of Fig. 13
    evaluations: int  # steady states computed

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def find_best_constant(
    scenario: Scenario,
    settle_time: float = DEFAULT_SETTLE_TIME,
    measure_cycles: int = DEFAULT_MEASURE_CYCLES,
    points: int = SWEEP_POINTS,
    levels: int = SWEEP_LEVELS,
    cache: TuningCache | None = None,
) -> BestConstant:
    """The constant command in ``[u_min, u_max]`` that maximizes the steady-state P_dis.

    Cached per scenario (see :mod:`frictiongym.agents.cache`). A randomized scenario has no
    one best constant: ValueError (take its draws, :meth:`Scenario.draws`)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"find_best_constant needs a Scenario, got {type(scenario).__name__}")
    if not scenario.is_tone:
        raise ValueError(
            f"{scenario.label}: excitation {scenario.excitation.kind!r} has no steady state; "
            "its best constant is found over episode realizations (find_best_constant_over_realizations)"
        )
    if scenario.is_randomized:
        raise ValueError(
            f"{scenario.label} is randomized per episode: it has a best constant per draw (Scenario.draws)"
        )
    params = scenario.params
    if not params.amplitude > 0:
        raise ValueError(f"amplitude must lie in (0, inf) N for a best constant, got {params.amplitude!r}")
    settings = {"settle_time": settle_time, "measure_cycles": measure_cycles, "points": points, "levels": levels}

    def compute() -> dict[str, Any]:
        def score(u: np.ndarray) -> np.ndarray:
            return np.array([s.p_dis for s in steady_state_batch(params, u[:, 0], settle_time, measure_cycles)])

        res = zoom_search(score, [Axis("command", params.u_min, params.u_max)], grid=points, levels=levels)
        ss = steady_state_batch(params, [float(res.best[0])], settle_time, measure_cycles)[0]
        stick = sticking_normal_force(params.amplitude, params.mu_c)
        return BestConstant(
            command=ss.command,
            normal_force=ss.normal_force_mean,
            power=ss.p_dis,
            x_rms=ss.x_rms,
            friction_force_rms=ss.friction_force_rms,
            a_over_f=ss.normal_force_mean / stick,
            evaluations=res.evaluations + 1,
        ).as_dict()

    return BestConstant(**cached("best-constant", scenario, settings, compute, cache))


#: How the best constant over realizations is labelled in every result that holds it.
IN_SAMPLE_NOTE = "best found on the evaluation realizations (in-sample)"


@dataclass(frozen=True)
class RealizationBestConstant:
    """The best constant command over a set of episode realizations (SI units; means over the
    episodes of the measured window, as :func:`~frictiongym.envs.rollout.run_episodes` measures)."""

    command: float  # V or N
    normal_force: float  # N, F_N of the command (the actuator's static map)
    power: float  # W, mean measured contact dissipation over the episodes
    evaluations: int  # candidate commands scored
    episode_seeds: list[int]  # the realizations (reset seeds) it was found on
    duration: float  # s, episode length
    transient: float  # s, not measured
    sweep_command: list[float]  # the first, full-range grid of the search (V or N) ...
    sweep_power: list[float]  # ... and the mean power of each of its commands (W)
    in_sample: bool = True
    note: str = IN_SAMPLE_NOTE

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def find_best_constant_over_realizations(
    scenario: Scenario,
    setup: TuningSetup,
    points: int = SWEEP_POINTS,
    levels: int = SWEEP_LEVELS,
    cache: TuningCache | None = None,
) -> RealizationBestConstant:
    """The constant command in ``[u_min, u_max]`` that maximizes the mean measured contact
    dissipation over the episodes of ``setup`` (its ``episode_seeds``, ``duration``,
    ``transient``; :func:`~frictiongym.agents.tuning.realization_setup` builds the evaluation's),
    by :func:`~frictiongym.agents.tuning.zoom_search` (``points`` per sweep, ``levels`` sweeps),
    every candidate on the same realizations. Any excitation family, the single tone included
    (then it is the best constant over those phases, not of the steady state). Cached."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"find_best_constant_over_realizations needs a Scenario, got {type(scenario).__name__}")
    if scenario.is_randomized:
        raise ValueError(
            f"{scenario.label} is randomized per episode: it has a best constant per draw (Scenario.draws)"
        )
    params = scenario.params
    settings = {"setup": setup.as_dict(), "points": points, "levels": levels}

    def compute() -> dict[str, Any]:
        first: list[tuple[np.ndarray, np.ndarray]] = []

        def score(u: np.ndarray) -> np.ndarray:
            cmd = u[:, 0]

            def policy_for_rows(rows: np.ndarray) -> Any:
                a = np.clip(command_to_action(cmd[rows], params.u_min, params.u_max), -1.0, 1.0)
                actions = a.astype(np.float32).reshape(-1, 1)
                return lambda o, s, e: (actions, s)

            p = score_candidates(scenario, policy_for_rows, len(cmd), setup)
            if not first:
                first.append((cmd.copy(), p.copy()))
            return p

        res = zoom_search(score, [Axis("command", params.u_min, params.u_max)], grid=points, levels=levels)
        u = float(res.best[0])
        return RealizationBestConstant(
            command=u,
            normal_force=float(params.normal_force(u)),
            power=res.score,
            evaluations=res.evaluations,
            episode_seeds=setup.seeds,
            duration=setup.duration,
            transient=setup.transient,
            sweep_command=first[0][0].tolist(),
            sweep_power=first[0][1].tolist(),
        ).as_dict()

    return RealizationBestConstant(**cached("best-constant-realizations", scenario, settings, compute, cache))


class BestConstantAgent(ConstantAgent):
    """``u(t) = U*``, the maximizer of the simulated steady-state power over constant commands
    (see :func:`find_best_constant`); ``result`` holds its steady state. For an excitation other
    than the single tone the maximizer of the mean power over the episodes of ``setup``
    (:func:`find_best_constant_over_realizations`)."""

    name = "best-constant"

    def __init__(
        self,
        scenario: Scenario,
        cache: TuningCache | None = None,
        quick: bool = False,
        setup: TuningSetup | None = None,
    ) -> None:
        sweep = QUICK_SWEEP if quick else {}
        self.result: BestConstant | RealizationBestConstant
        if scenario.is_tone:
            self.result = find_best_constant(scenario, cache=cache, **sweep)
        else:  # no steady state: over the realizations of ``setup`` (the evaluation's, from eval)
            tuning = setup or (QUICK_SETUP if quick else TuningSetup())
            self.result = find_best_constant_over_realizations(scenario, tuning, cache=cache, **sweep)
        super().__init__(scenario, self.result.command)
        self.spec = self.name

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), **{f"search_{k}": v for k, v in self.result.as_dict().items()}}
