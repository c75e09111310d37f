"""An open-loop periodic normal-force schedule, optimized on the simulator: the upper reference.

The command is a truncated Fourier series of the excitation phase phi (from the observation's
sin/cos entries, :func:`~frictiongym.envs.spaces.excitation_phase`), in action units:

    a(phi) = clip(c_0 + sum_{j=1..K} (c_{2j-1} cos(j phi) + c_{2j} sin(j phi)), -1, 1)

It uses no measurement of the motion, only the excitation's phase, so in steady state it is
the best *periodic* normal-force programme of K harmonics: any feedback policy that locks onto
the periodic steady state (a trained one included) is such a programme, and should approach
this reference. The switching law's normal force, for example, is a square wave at twice the
excitation frequency, which K = 4 harmonics represent well (its 2nd and 4th harmonics).

The coefficients maximize the measured steady-state dissipation by the cross-entropy method
(:func:`~frictiongym.agents.tuning.cross_entropy_search`), each generation one batched rollout
of the vector env. The search starts from the best of three warm starts: the best constant,
and the K-harmonic least-squares fits (:func:`fit_schedule`) of the steady-state actions of
the tuned switching and clipped-optimal laws, so the reference is at least as good as the
periodic programmes those laws settle into (up to the truncation to K harmonics). Cached per
scenario.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from ..envs.make import make_vec
from ..envs.scenario import Scenario
from ..envs.spaces import command_to_action, excitation_phase
from .base import CommandAgent, require_tone
from .best_constant import find_best_constant
from .cache import TuningCache
from .tuning import TuningSetup, cached, cross_entropy_search, score_candidates, tuning_scenario

#: Default number of harmonics K: 8 (17 coefficients). In a trial on the ideal preset at
#: 80 Hz, K = 4 and 6 stayed ~1 % below the tuned clipped-optimal law, K = 8 and 12 beat it.
DEFAULT_HARMONICS = 8
#: Cross-entropy search: population per generation, elites kept, generations, initial std
#: (action units) and the box of every coefficient (beyond +-1 the clipped schedule saturates,
#: which lets it approach a square wave).
POPULATION = 48
ELITES = 8
GENERATIONS = 40
INITIAL_STD = 0.3
#: Episodes per candidate: the schedule is locked to the excitation phase, so two phases
#: suffice to rank candidates (the evaluation then measures the winner on its own seeds).
SEARCH_EPISODES = 2
COEFFICIENT_BOUND = 3.0


def fourier_basis(phase: np.ndarray, harmonics: int) -> np.ndarray:
    """The design matrix [1, cos phi, sin phi, ..., cos K phi, sin K phi], shape (n, 2K+1)."""
    ph = np.asarray(phase, dtype=np.float64).reshape(-1, 1)
    j = np.arange(1, harmonics + 1)[None, :]
    cols = np.empty((ph.shape[0], 2 * harmonics + 1))
    cols[:, 0] = 1.0
    cols[:, 1::2] = np.cos(ph * j)
    cols[:, 2::2] = np.sin(ph * j)
    return cols


def schedule_actions(coefficients: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """Actions in [-1, 1] of the schedule; ``coefficients`` (2K+1,) or one row per phase (n, 2K+1)."""
    c = np.asarray(coefficients, dtype=np.float64)
    ph = np.asarray(phase, dtype=np.float64).reshape(-1)
    basis = fourier_basis(ph, (c.shape[-1] - 1) // 2)
    a = basis @ c if c.ndim == 1 else np.einsum("ij,ij->i", basis, c)
    return np.clip(a, -1.0, 1.0)


class OpenLoopAgent(CommandAgent):
    """The optimized open-loop periodic schedule (see the module docstring).

    ``coefficients`` (2K+1 action-unit Fourier coefficients) fixes the schedule; without them
    they are optimized for the scenario (``harmonics`` K, ``generations`` and ``population``
    of the cross-entropy search; cached)."""

    name = "open-loop"

    def __init__(
        self,
        scenario: Scenario,
        harmonics: int = DEFAULT_HARMONICS,
        coefficients: Any = None,
        setup: TuningSetup | None = None,
        cache: TuningCache | None = None,
        generations: int = GENERATIONS,
        population: int = POPULATION,
    ) -> None:
        require_tone(scenario, self.name, "its schedule is periodic in the excitation's phase")
        super().__init__(scenario)
        if not (isinstance(harmonics, (int, np.integer)) and 0 <= harmonics <= 16):
            raise ValueError(f"open-loop harmonics must be an integer in [0, 16], got {harmonics!r}")
        self.tuned_power: float | None = None
        if coefficients is None:
            result = optimize_schedule(scenario, int(harmonics), setup, cache, generations, population)
            coefficients = result["coefficients"]
            self.tuned_power = float(result["power"])
        c = np.asarray(coefficients, dtype=np.float64)
        if c.ndim not in (1, 2) or c.shape[-1] % 2 != 1 or not np.all(np.isfinite(c)):
            raise ValueError(
                f"open-loop coefficients must be 2K+1 finite numbers (or one such row per observation), got shape {c.shape}"
            )
        self.coefficients = c
        self.harmonics = (c.shape[-1] - 1) // 2
        self.spec = self.name

    def commands(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        a = schedule_actions(self.coefficients, excitation_phase(obs))
        p = self.params
        return p.u_min + 0.5 * (a + 1.0) * (p.u_max - p.u_min), state

    def describe(self) -> dict[str, Any]:
        return {
            **super().describe(),
            "harmonics": self.harmonics,
            "coefficients": self.coefficients.tolist(),
            "tuned_power": self.tuned_power,
        }


def optimize_schedule(
    scenario: Scenario,
    harmonics: int = DEFAULT_HARMONICS,
    setup: TuningSetup | None = None,
    cache: TuningCache | None = None,
    generations: int = GENERATIONS,
    population: int = POPULATION,
) -> dict[str, Any]:
    """Fourier coefficients of the best schedule (cached): ``{"coefficients": [...], "power": W, "evaluations": n}``."""
    s = setup or TuningSetup()
    search_setup = replace(s, episodes=min(s.episodes, SEARCH_EPISODES))
    params = scenario.params
    settings = {
        "harmonics": harmonics,
        "setup": s.as_dict(),
        "population": population,
        "elites": min(ELITES, max(2, population // 6)),
        "generations": generations,
        "std": INITIAL_STD,
        "bound": COEFFICIENT_BOUND,
    }

    def compute() -> dict[str, Any]:
        from .clipped_optimal import ClippedOptimalAgent
        from .switching import SwitchingAgent

        n = 2 * harmonics + 1
        constant = np.zeros(n)
        constant[0] = float(
            command_to_action(find_best_constant(scenario, cache=cache).command, params.u_min, params.u_max)
        )
        starts = [constant] + [
            fit_schedule(cls(scenario, setup=s, cache=cache), harmonics, s)
            for cls in (SwitchingAgent, ClippedOptimalAgent)
        ]

        def score(points: np.ndarray) -> np.ndarray:
            def policy_for_rows(rows: np.ndarray) -> Any:
                agent = OpenLoopAgent(scenario, coefficients=points[rows])
                return lambda o, st, e: agent.predict(o, st, e, deterministic=True)

            return score_candidates(scenario, policy_for_rows, len(points), search_setup)

        start_scores = score(np.array(starts))
        res = cross_entropy_search(
            score,
            starts[int(np.argmax(start_scores))],
            np.full(n, INITIAL_STD),
            np.full(n, -COEFFICIENT_BOUND),
            np.full(n, COEFFICIENT_BOUND),
            population=population,
            elites=min(ELITES, max(2, population // 6)),
            generations=generations,
            seed=s.seed,
        )
        return {"coefficients": res.best.tolist(), "power": res.score, "evaluations": res.evaluations + len(starts)}

    return cached(f"open-loop-{harmonics}", scenario, settings, compute, cache)


def fit_schedule(agent: CommandAgent, harmonics: int, setup: TuningSetup | None = None) -> np.ndarray:
    """Least-squares K-harmonic coefficients of ``agent``'s steady-state actions against the
    excitation phase at which it chose them (one episode of ``setup``, transient skipped)."""
    from ..envs.rollout import episode_steps, run_episodes

    s = setup or TuningSetup()
    p = agent.params
    venv = make_vec(tuning_scenario(agent.scenario, s), 1)
    steps, skip = episode_steps(s.duration, s.transient, agent.control_rate)
    r = run_episodes(
        venv, lambda o, st, e: agent.predict(o, st, e, deterministic=True), steps, skip, [s.seed], trace_rows=[0]
    )
    phase0 = venv.params[0].phase
    venv.close()
    t_start = r.trace["time"][skip:, 0] - 1.0 / agent.control_rate  # the action is chosen at the step's start
    actions = command_to_action(r.trace["u_cmd"][skip:, 0], p.u_min, p.u_max)
    basis = fourier_basis(p.omega * t_start + phase0, harmonics)
    coef, *_ = np.linalg.lstsq(basis, actions, rcond=None)
    return np.clip(coef, -COEFFICIENT_BOUND, COEFFICIENT_BOUND)
