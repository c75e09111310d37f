"""A clairvoyant reference: the best command programme found for excitations known in advance.

A causal controller sees the force up to now; this reference sees each episode's whole
realization (the samples ``StepCore.forcing`` of :meth:`~frictiongym.envs.scenario.Scenario.episode`,
drawn from the episode seed exactly as the evaluation draws them) and plans the command
against it. It answers "how much more could *any* controller take out of this record?", the
question a best constant or a tuned feedback law cannot answer for noise, sweeps and
transients, where no periodic optimum exists (:mod:`frictiongym.agents.optimum` is for the tone).

Method: a **rollout algorithm** (Bertsekas, *Dynamic Programming and Optimal Control*, vol. I,
4th ed., Athena 2017, sect. 6.4; *Rollout, Policy Iteration, and Distributed Reinforcement
Learning*, Athena 2020, ch. 2) on the project's batched kernel, one open-loop plan per episode:

1. The plan starts as the base programme, the constant ``base_command`` (the best constant
   over the same realizations, :func:`~frictiongym.agents.best_constant.find_best_constant_over_realizations`).
2. The episode is cut into blocks of ``block`` control steps. At the start of each block, from
   a copy of the true state (every kernel row: parameters, state, ledger), every candidate is
   simulated **to the end of the episode**: candidate 0 is the plan itself; candidate j holds
   one of ``levels`` commands evenly spaced over ``[u_min, u_max]`` (the extremes included)
   for the block, then follows the plan's tail. Its score is the measured score of the
   window (the steps from ``transient`` on: the contact dissipation less any drop of stored
   energy, as :func:`~frictiongym.envs.rollout.run_episodes` measures). The best candidate's block is
   written into the plan (candidate 0 on ties) and the true state advances by the block.
3. ``passes`` > 1 repeats 2 with the improved plan as the base (policy iteration on plans).

Because candidate 0 is the plan and every candidate is simulated to the end, the plan's
score never decreases from one block to the next (the cost-improvement property of rollout):
the result is at least the base programme's, on every episode, to round-off. It is then
replayed through :func:`~frictiongym.envs.rollout.run_episodes` (the evaluation's code path),
whose mean is the reported power, and checked against the planner's own score.

What it is: a **best found**, a lower bound on the clairvoyant optimum of these realizations
(a finer block, more levels or more passes can only find more), and it uses the future, so
it is not an upper bound on causal policies in the strict sense either; it is the yardstick
of "how much is left" with perfect preview. It is in-sample like the other references: planned
on the very realizations it is scored on.

A **true upper bound** comes with it, ``ceiling`` (:func:`~frictiongym.envs.core.certificates.record_ceiling`):
the finite-record form of the passive ceiling ``F^2 / (8 c)``, ``(E0 + int f^2 / (4 c) dt) / window``
per episode, which no controller of any kind (clairvoyant, active) and no friction model
(Coulomb or LuGre) can exceed. It is loose (it assumes the motion can follow ``v = f / (2 c)``),
so the clairvoyant optimum lies between ``power`` and ``ceiling``.

Cost: per pass and episode about ``(levels + 1) * steps^2 / (2 block)`` kernel row-steps
(steps per episode), e.g. 1000 steps, ``block = 10``, 5 levels: 3e5 row-steps; all episodes and
candidates of a block run as rows of one kernel call per control step. A pass is a rollout of
the previous plan, so the score grows with the passes until a plan is a fixed point of the
block-wise improvement; ``benchmarks/broadband_references.py`` records how much each pass adds. The measured wall time
is in the result (``compute_wall_s``, ``seconds_per_episode``) and in
``benchmarks/results/broadband_references.json``.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..envs.core.certificates import record_ceiling
from ..envs.core.kernel import stored_energy
from ..envs.info_schema import I_P_DIS, L_E
from ..envs.make import make_vec
from ..envs.rollout import episode_steps, run_episodes
from ..envs.scenario import Scenario
from ..envs.spaces import command_to_action
from ..envs.step_core import StepCore
from .cache import TuningCache
from .tuning import TuningSetup, cached, tuning_scenario

#: Control steps per decision block (5 ms at the default 2 kHz, about a quarter period at 45 Hz).
DEFAULT_BLOCK = 10
#: Command levels tried for each block (evenly over the range, the extremes included).
DEFAULT_LEVELS = 5
#: Passes of policy iteration on the plans: the second and third still add much, later ones
#: little (the ``passes`` section of ``benchmarks/results/broadband_references.json``).
DEFAULT_PASSES = 3
#: The cheap settings of ``quick`` runs (tests, smoke runs).
QUICK_CLAIRVOYANT = {"block": 20, "levels": 3, "passes": 2}
#: The defaults as one mapping (what ``frictiongym eval`` uses without ``--quick``).
DEFAULT_CLAIRVOYANT = {"block": DEFAULT_BLOCK, "levels": DEFAULT_LEVELS, "passes": DEFAULT_PASSES}
#: What every result says it is.
CLAIRVOYANT_NOTE = (
    "best found with the excitation known in advance (a lower bound on the clairvoyant optimum of "
    "these realizations, not an upper bound on causal policies); planned on the evaluation realizations"
)
#: Largest relative gap tolerated between the planner's score and the replay (round-off only).
REPLAY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class ClairvoyantResult:
    """The clairvoyant reference of a set of realizations (SI units)."""

    power: float  # W, mean measured contact dissipation of the plans (replayed)
    power_per_episode: list[float]  # W
    base_command: float  # V or N, the constant the plans started from
    base_power: float  # W, the base programme's mean power on the same realizations
    episode_seeds: list[int]
    duration: float  # s
    transient: float  # s
    block: int  # control steps per decision
    levels: int
    passes: int
    row_steps: int  # kernel row-steps simulated (the cost)
    compute_wall_s: float  # s, measured when computed (not on a cache hit)
    seconds_per_episode: float  # s, compute_wall_s / episodes
    mean_command: float  # V or N, mean of the plans
    ceiling: float | None  # W, mean of the per-episode upper bounds (record_ceiling; None for the tone)
    ceiling_per_episode: list[float] | None  # W
    kind: str = "receding-horizon rollout of open-loop plans on the kernel, the excitation known"
    bound: str = "best found (lower bound on the clairvoyant optimum)"
    ceiling_bound: str = (
        "upper bound for every controller and friction model (Coulomb, LuGre): (E0 + int f^2/(4c) dt) / window"
    )
    note: str = CLAIRVOYANT_NOTE
    in_sample: bool = True
    plans: list[list[float]] = field(default_factory=list)  # V or N, one command per control step

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def _check_int(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def _copy_rows(src: StepCore, dst: StepCore, k: int) -> None:
    """Row i of ``src`` into rows ``i*k .. i*k + k - 1`` of ``dst`` (everything a step reads)."""
    for name in ("p", "s", "out", "ledger", "scale", "divisor", "obs", "info"):
        np.copyto(getattr(dst, name), np.repeat(getattr(src, name), k, axis=0))


def realization_ceilings(scenario: Scenario, setup: TuningSetup) -> list[float] | None:
    """Each episode's :func:`~frictiongym.envs.core.certificates.record_ceiling` (W) on the
    realizations of ``setup`` (``None`` for the single tone: its bound is ``passive_ceiling``)."""
    from gymnasium.utils import seeding

    sc = tuning_scenario(scenario, setup)
    if sc.is_tone:
        return None
    steps, skip = episode_steps(setup.duration, setup.transient, sc.control_rate)
    core = StepCore(sc, 1)
    assert core.forcing is not None
    out = []
    for sd in setup.seeds:
        core.start_episode(0, seeding.np_random(int(sd))[0], None)
        e0 = stored_energy(core.p[0], core.s[0])
        out.append(record_ceiling(core.forcing[0, : steps + 1], sc.control_rate, core.params[0].damping, skip, e0))
    return out


def plan_episodes(
    scenario: Scenario,
    setup: TuningSetup,
    base_command: float,
    block: int = DEFAULT_BLOCK,
    levels: int = DEFAULT_LEVELS,
    passes: int = DEFAULT_PASSES,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """The rollout planner (uncached): ``(plans (episodes, steps) of commands, their planned
    scores (W), the base programme's scores (W), row-steps simulated)`` on the episodes of ``setup``."""
    from gymnasium.utils import seeding

    block = _check_int("block", block, 1)
    levels = _check_int("levels", levels, 2)
    passes = _check_int("passes", passes, 1)
    sc = tuning_scenario(scenario, setup)
    params = sc.params
    if not (math.isfinite(base_command) and params.u_min <= base_command <= params.u_max):
        raise ValueError(f"base_command must lie in [{params.u_min:g}, {params.u_max:g}], got {base_command!r}")
    steps, skip = episode_steps(setup.duration, setup.transient, sc.control_rate)
    seeds = setup.seeds
    n = len(seeds)
    level_values = np.linspace(params.u_min, params.u_max, levels)
    k = levels + 1  # candidate 0: the plan itself
    start = StepCore(sc, n)
    for i, sd in enumerate(seeds):
        start.start_episode(i, seeding.np_random(int(sd))[0], None)
    true = StepCore(sc, n)
    cand = StepCore(sc, n * k)
    if start.forcing is not None:
        assert cand.forcing is not None and true.forcing is not None
        true.forcing[:] = start.forcing
        cand.forcing[:] = np.repeat(start.forcing, k, axis=0)

    def to_action(u: np.ndarray) -> np.ndarray:
        return np.clip(command_to_action(u, params.u_min, params.u_max), -1.0, 1.0)

    plan = np.full((n, steps), float(base_command))
    row_steps = 0
    base_score: np.ndarray | None = None
    score = np.zeros(n)
    window = (steps - skip) / float(sc.control_rate)
    for _ in range(passes):
        _copy_rows(start, true, 1)
        booked = np.zeros(n)  # the true rows' per-step dissipation (W) summed over the measured steps so far
        # stored energy (J) of the true rows at the measured window's start (the score's charge)
        e_start_true = true.ledger[:, L_E].copy()
        for k0 in range(0, steps, block):
            k1 = min(k0 + block, steps)
            _copy_rows(true, cand, k)
            acts = to_action(np.repeat(plan[:, k0:], k, axis=0))  # (n k, steps - k0)
            acts.reshape(n, k, -1)[:, 1:, : k1 - k0] = to_action(level_values)[None, :, None]
            total = np.zeros(n * k)
            e_start = np.repeat(e_start_true, k)
            for j in range(k0, steps):
                cand.step(acts[:, j - k0], np.full(n * k, j))
                if j == skip - 1:
                    e_start = cand.ledger[:, L_E].copy()
                if j >= skip:
                    total += cand.info[:, I_P_DIS]
            row_steps += n * k * (steps - k0)
            # the measured score (window_score): the window's stored-energy drop is charged
            drop = np.maximum(0.0, e_start - cand.ledger[:, L_E]).reshape(n, k) / window
            total = (total.reshape(n, k) + booked[:, None]) / (steps - skip) - drop
            if base_score is None:
                base_score = total[:, 0].copy()
            best = np.argmax(total, axis=1)  # the first maximum: the plan itself on ties
            for row in np.flatnonzero(best > 0):
                plan[row, k0:k1] = level_values[best[row] - 1]
            score = total[np.arange(n), best]
            for j in range(k0, k1):
                true.step(to_action(plan[:, j]), np.full(n, j))
                if j == skip - 1:
                    e_start_true = true.ledger[:, L_E].copy()
                if j >= skip:
                    booked += true.info[:, I_P_DIS]
            row_steps += n * (k1 - k0)
    assert base_score is not None
    return plan, score, base_score, row_steps


def replay_plans(scenario: Scenario, setup: TuningSetup, plans: np.ndarray) -> np.ndarray:
    """Each episode's measured score (W, ``window_score``) under its open-loop plan, through
    :func:`~frictiongym.envs.rollout.run_episodes` on the native vector env (the evaluation's path)."""
    sc = tuning_scenario(scenario, setup)
    p = sc.params
    steps, skip = episode_steps(setup.duration, setup.transient, sc.control_rate)
    if plans.shape != (len(setup.seeds), steps):
        raise ValueError(f"plans must have shape ({len(setup.seeds)}, {steps}), got {plans.shape}")
    actions = np.clip(command_to_action(plans, p.u_min, p.u_max), -1.0, 1.0).astype(np.float32)

    def policy(obs: np.ndarray, state: Any, start: np.ndarray) -> tuple[np.ndarray, Any]:
        j = 0 if state is None else int(state)
        return actions[:, j : j + 1], j + 1

    venv = make_vec(sc, len(setup.seeds))
    try:
        return run_episodes(venv, policy, steps, skip, setup.seeds).score
    finally:
        venv.close()


def clairvoyant_reference(
    scenario: Scenario,
    setup: TuningSetup,
    base_command: float,
    block: int = DEFAULT_BLOCK,
    levels: int = DEFAULT_LEVELS,
    passes: int = DEFAULT_PASSES,
    cache: TuningCache | None = None,
    keep_plans: bool = False,
) -> ClairvoyantResult:
    """The clairvoyant reference of the episodes of ``setup`` (see the module docstring), cached
    per (scenario, setup, base command, block, levels, passes). ``keep_plans`` keeps the command
    programmes in the result (one command per control step and episode)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"clairvoyant_reference needs a Scenario, got {type(scenario).__name__}")
    if scenario.is_randomized:
        raise ValueError(f"{scenario.label} is randomized per episode: plan its draws (Scenario.draws)")
    settings = {
        "setup": setup.as_dict(),
        "base_command": float(base_command),
        "block": block,
        "levels": levels,
        "passes": passes,
    }

    def compute() -> dict[str, Any]:
        t0 = time.perf_counter()
        plans, planned, base, row_steps = plan_episodes(scenario, setup, base_command, block, levels, passes)
        wall = time.perf_counter() - t0
        replayed = replay_plans(scenario, setup, plans)
        gap = np.abs(replayed - planned) / np.maximum(np.abs(planned), 1e-300)
        if not np.all(gap <= REPLAY_TOLERANCE):
            raise RuntimeError(
                f"the clairvoyant plans replay to {replayed.tolist()} W but were planned at {planned.tolist()} W: "
                "the kernel rows were not copied exactly"
            )
        ceilings = realization_ceilings(scenario, setup)
        if ceilings is not None and not np.all(replayed <= np.asarray(ceilings) * (1 + 1e-9)):
            raise RuntimeError(f"a plan's power {replayed.tolist()} W exceeds its ceiling {ceilings} W")
        return ClairvoyantResult(
            ceiling=None if ceilings is None else float(np.mean(ceilings)),
            ceiling_per_episode=ceilings,
            power=float(replayed.mean()),
            power_per_episode=replayed.tolist(),
            base_command=float(base_command),
            base_power=float(base.mean()),
            episode_seeds=setup.seeds,
            duration=setup.duration,
            transient=setup.transient,
            block=int(block),
            levels=int(levels),
            passes=int(passes),
            row_steps=int(row_steps),
            compute_wall_s=wall,
            seconds_per_episode=wall / len(setup.seeds),
            mean_command=float(plans.mean()),
            plans=plans.tolist(),
        ).as_dict()

    out = cached("clairvoyant", scenario, settings, compute, cache)
    if not keep_plans:
        out = {**out, "plans": []}
    return ClairvoyantResult(**out)
