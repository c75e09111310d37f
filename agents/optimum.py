"""The best known periodic normal-force programme at the control rate (a lower bound on the optimum).

:func:`find_best_known` searches, on the project's own batched kernel
(:func:`~frictiongym.envs.core.kernel.advance_schedule_batch`), the command programme that
maximizes the steady-state **measured score** of a single-tone scenario (the contact
dissipation less any drop of stored energy over the window,
:func:`~frictiongym.envs.rollout.window_score`) when the command may change once per control
step (the env's timing: ``n_sub`` substeps of a ``dt`` adjusted so that they fill a control
period, :func:`frictiongym.envs.scenario.build_config`). What it returns is **best known**: a
programme that was found, hence a lower bound on the optimum of the class, never a proof that
nothing scores more. The proved upper bounds are in :mod:`frictiongym.envs.core.certificates`.

The programme
-------------
A *half-period table* of ``S`` bins: the command of a control step is ``table[b]`` with ``b``
the bin of the excitation phase (mod pi) at the step's start, bins of width ``pi / S`` (phase
0 = the excitation's maximum, ``F cos(w t + phase)``). The normal force is half-wave
symmetric (``F_N(t + T/2) = F_N(t)``): the motion at ``t + T/2`` mirrors that at ``t`` and the
normal force is even in it.

* **per-step** mode: when ``q`` half-periods are a whole number ``S`` of control steps for
  some ``q <= 80`` (2 kHz: 80 Hz ``q = 2, S = 25``; 120 Hz ``q = 3, S = 25``; 44 Hz
  ``q = 11, S = 250``; 100 Hz ``q = 1, S = 10``), the grid repeats every ``S`` steps and the
  steps' phases (mod pi) fall one in each bin (``gcd(q, S) = 1`` for the smallest ``q``): the
  table is a free command per control step over the whole grid period, whatever the number of
  steps per excitation period (an integer or not). Step ``j`` after a grid-aligned start plays
  ``table[(q j) mod S]``.
* **phase-locked** mode otherwise: ``S = ceil(H)`` bins (``H`` control steps per half-period),
  each step plays the bin its phase falls in; the per-step sequence is not periodic.

The grid phase
--------------
Where the control instants fall inside the bins, ``theta = frac(S (phase mod pi) / pi)`` in
``[0, 1)`` (the *grid phase*; the env draws it at random with the excitation phase), shifts
every switching instant by up to one bin against the motion. A policy sees the phase, so it
can play a programme tuned to the grid phase of its episode: the search re-optimizes one table
per grid phase ``theta_k = (k + 1/2) / K`` (``offsets = K``), and the **best known power** is
the mean of the ``K`` re-optimized programmes' scores (the midpoint rule over ``theta``; the
spread over ``theta`` is reported). The best *single* table played at every grid phase (the
"fixed-table mean") is reported beside it. In phase-locked mode ``theta`` has no exact meaning
(the grid does not repeat): one table, averaged over ``K`` grid offsets of the start.

Search
------
1. *Structured*: a half-wave-symmetric bang-bang programme, ``high`` while the position within
   the half-period (in control steps from the excitation's phase 0) lies in
   ``[on, on + duration)``, ``low`` otherwise: a grid over (on, duration) at the actuator's
   extreme levels and a line of constants, then a compass search over (on, duration, high,
   low); scored as the mean over two grid phases, from rest.
2. *Per grid phase*: from each ``theta_k``'s steady state under the bang-bang table (the
   *anchor*), CMA-ES (Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772; the
   ``cma`` package, box-constrained by its bound transform) over one command per bin (tables of
   at most ``max_knots`` bins) or over a periodic piecewise-linear correction on ``max_knots``
   knots added to the bang-bang table (longer tables); all ``K`` strategies advance together,
   every candidate of every grid phase a row of one batched kernel call. A candidate is scored
   from its grid phase's anchor over ``warm_settle_cycles`` periods of settling and
   ``warm_measure_cycles`` measured (whole grid periods), a fraction of a run from rest; the
   anchor moves to the steady state of each new best. A coordinate search (each bin +- a step
   that halves when nothing improves) polishes the result. Then ``rounds - 1`` more rounds:
   every grid phase starts from the best of all phases' tables (each as it is and rolled by one
   bin either way), with half the generations and a third of the step. In phase-locked mode
   one CMA-ES run (no anchors, polish or further rounds) searches one table, scored from rest
   over short windows as the mean over every other grid offset.
3. *Final*: every grid phase's best table and the bang-bang table are scored at every grid
   phase from rest over the full windows (``settle_time``, then at least ``measure_cycles``
   periods of whole grid periods); each grid phase keeps the best of them (so the result is
   never below the bang-bang table, nor below any one table played at every phase), and the
   best single table over all phases is the fixed-table figure.

Every score is the measured score, so a programme cannot gain by spending stored energy; in
these whole-period steady-state windows it equals the contact dissipation to the steady state's
accuracy (``settle_check``: the relative difference of the two halves of the window).

In code: :func:`find_best_known` (validation, the shipped table and the cache) calls
``_compute_best_known`` (the three stages above: ``_structured``, ``_search_per_step`` or
``_phase_locked_search``, ``_final_scores``) and returns a :class:`BestKnownResult`;
:class:`BestKnownSettings` (and :data:`QUICK_SETTINGS`) hold the budget, :class:`BestKnownAgent`
(``best-known``) plays the programme in the env. The 0.2 names (``find_optimum``,
``OptimumResult``, ``OptimumSettings``, ``OptimalAgent``) are aliases kept for one release.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..envs.core.analytic import power_bound
from ..envs.core.kernel import advance_schedule_batch, new_state, stored_energy
from ..envs.core.layout import N_OUT, N_STATE, O_D_FRIC, P_PHASE
from ..envs.scenario import Scenario
from ..envs.spaces import excitation_phase
from .base import CommandAgent, require_tone
from .best_known_table import shipped_best_known
from .cache import TuningCache
from .cache import code_fingerprint as shared_fingerprint
from .tuning import cached

#: Starting points of the CMA-ES stage.
STARTS = ("bang-bang", "constant")
#: Longest schedule chunk per kernel call (control steps): bounds the (rows, steps, N_OUT) output buffer.
CHUNK_STEPS = 1024
#: The grid period may span at most this many half-periods (per-step mode).
MAX_HALF_PERIODS = 80
#: ... and at most this many control steps (a longer one is played phase-locked).
MAX_SEQUENCE_STEPS = 2000
#: Measure windows are stretched to whole control steps over at most this many periods (phase-locked mode).
MAX_COMMON_PERIODS = 40


@dataclass(frozen=True)
class BestKnownSettings:
    """Budget and windows of :func:`find_best_known` (part of the cache key).

    ``settle_time`` (s) from rest before the final measure window of at least
    ``measure_cycles`` excitation periods (whole grid periods); ``offsets`` grid phases, each
    with its own re-optimized table; ``grid`` points per axis of the bang-bang (on, duration)
    grid and ``compass_iterations`` of its refinement, scored after ``search_settle_time`` (s)
    from rest; ``cma_generations`` and ``cma_popsize`` (0: CMA's default ``4 + 3 ln n``) of the
    per-grid-phase CMA-ES, initial step ``cma_sigma`` (fraction of the command range), at most
    ``max_knots`` free variables; candidates scored from the anchor over ``warm_settle_cycles``
    + ``warm_measure_cycles`` periods; ``polish_iterations`` of the coordinate search;
    ``rounds`` of CMA-ES (the later ones from tables shared between phases, half the
    generations, a third of the step). ``stage_row_steps`` caps each CMA-ES round and the polish
    at that many simulated control steps (rows x steps), so that scenarios with many steps per
    period (low frequencies) cost about as much as the others: the generations (iterations) are
    cut to fit."""

    settle_time: float = 0.4
    measure_cycles: int = 10
    offsets: int = 8
    grid: int = 12
    compass_iterations: int = 24
    search_settle_time: float = 0.2
    cma_generations: int = 200
    cma_popsize: int = 16
    cma_sigma: float = 0.1
    max_knots: int = 64
    warm_settle_cycles: int = 4
    warm_measure_cycles: int = 4
    polish_iterations: int = 30
    rounds: int = 2
    stage_row_steps: int = 6_000_000

    def __post_init__(self) -> None:
        for name in ("settle_time", "search_settle_time"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must lie in [0, inf) s, got {value!r}")
        for name, low in (
            ("measure_cycles", 1),
            ("offsets", 1),
            ("grid", 2),
            ("compass_iterations", 0),
            ("cma_generations", 0),
            ("cma_popsize", 0),
            ("max_knots", 2),
            ("warm_settle_cycles", 0),
            ("warm_measure_cycles", 1),
            ("polish_iterations", 0),
            ("rounds", 1),
            ("stage_row_steps", 1),
        ):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= low):
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
        if not (math.isfinite(self.cma_sigma) and 0 < self.cma_sigma <= 1):
            raise ValueError(f"cma_sigma must lie in (0, 1] (fraction of the command range), got {self.cma_sigma!r}")

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


#: Quick settings for tests and smoke runs (shorter windows, small budgets).
QUICK_SETTINGS = BestKnownSettings(
    settle_time=0.25,
    measure_cycles=4,
    offsets=4,
    grid=8,
    compass_iterations=8,
    search_settle_time=0.15,
    cma_generations=12,
    warm_settle_cycles=3,
    warm_measure_cycles=2,
    polish_iterations=3,
)


@dataclass(frozen=True)
class BestKnownResult:
    """The best known periodic programme of a scenario (SI units; commands in V or N).

    ``power`` (W): the **best known power**, the mean over the grid phases ``offsets`` (``[0, 1)``
    of a bin, :mod:`module docstring <frictiongym.agents.optimum>`) of the measured score of
    each grid phase's own table (``tables``), listed in ``power_offsets``; ``offset_spread`` =
    (max - min) / mean of those. ``power_fixed`` (W): the best single table (``table``) played
    at every grid phase, its per-phase scores ``power_fixed_offsets``. ``structured_power`` (W):
    the bang-bang table at every grid phase. ``power_bound`` (W): ``F^2 / (8 c)``.
    Tables: ``bins`` commands, bin ``b`` covering the excitation phase ``[b, b+1) pi / bins``;
    ``half_periods`` (``q``) and ``sequence_steps`` (``S``) the grid period in per-step mode
    (0 and the measure window in phase-locked mode). ``commands_per_step``: the fixed table's
    commands over one grid period from a grid-aligned start. ``bang_bang``: the structured
    programme (``on_steps``/``off_steps`` in control steps after the excitation's phase 0
    within the half-period, the same in rad, levels as commands and normal forces).
    ``source_offsets``: per grid phase, ``"search"`` or ``"bang-bang"`` (which table won the
    final scoring). Windows: ``settle_time``/``settle_steps``, ``measure_time``/
    ``measure_steps``/``measure_cycles`` (periods); ``settle_check``: largest relative
    difference of the score in the window's two halves."""

    power: float
    power_offsets: list[float]
    offsets: list[float]
    offset_spread: float
    power_fixed: float
    power_fixed_offsets: list[float]
    structured_power: float
    power_bound: float
    tables: list[list[float]]
    table: list[float]
    table_normal_force: list[float]
    mode: str
    bins: int
    half_periods: int
    bin_width_rad: float
    steps_per_period: float
    commands_per_step: list[float]
    sequence_steps: int
    bang_bang: dict[str, float]
    parameterization: str
    source_offsets: list[str]
    control_rate: float
    n_sub: int
    dt: float
    settle_time: float
    settle_steps: int
    measure_time: float
    measure_steps: int
    measure_cycles: float
    settle_check: float
    evaluations: int
    structured_evaluations: int
    search_evaluations: int
    row_steps: int
    seed: int
    start: str
    settings: dict[str, Any] = field(default_factory=dict)
    fingerprint: str = ""
    wall_time: float = 0.0

    @property
    def power_adapted(self) -> float:
        """Alias of :attr:`power` (its name before 0.3)."""
        return self.power

    @property
    def source(self) -> str:
        """``"search"`` where any grid phase's table came from the search, else ``"bang-bang"``."""
        return "search" if "search" in self.source_offsets else "bang-bang"

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def code_fingerprint() -> str:
    """The fingerprint of the code behind a cached result: the simulator's, the envs' and the
    agents' source, this module included (:func:`frictiongym.agents.cache.code_fingerprint`)."""
    return shared_fingerprint()


# ---------------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class _Layout:
    params: Any  # DamperParams with the control-rate-adjusted dt
    n_sub: int
    control_period: float  # s
    steps_per_period: float  # P
    bins: int  # S
    half_periods: int  # q (0: phase-locked)
    mode: str
    sequence_steps: int  # S in per-step mode; the measure window otherwise
    settle_steps: int
    measure_steps: int
    search_settle_steps: int
    warm_settle_steps: int
    warm_measure_steps: int

    @property
    def half_steps(self) -> float:
        return 0.5 * self.steps_per_period

    @property
    def w_tc(self) -> float:
        """Excitation phase advance per control step (rad)."""
        return 2.0 * math.pi * self.params.frequency * self.control_period


def _whole(x: float) -> int | None:
    r = round(x)
    return int(r) if abs(x - r) <= 1e-9 * max(1.0, abs(x)) and r > 0 else None


def _grid_period(half: float) -> tuple[int, int] | None:
    """``(q, S)``: the fewest half-periods ``q`` that are a whole number ``S`` of control steps."""
    for q in range(1, MAX_HALF_PERIODS + 1):
        s = _whole(q * half)
        if s is not None:
            return (q, s) if s <= MAX_SEQUENCE_STEPS else None
    return None


def _layout(scenario: Scenario, s: BestKnownSettings) -> _Layout:
    p = scenario.params
    tc = scenario.control_period
    period_steps = 1.0 / (p.frequency * tc)
    if period_steps < 2.0:
        raise ValueError(
            f"control_rate must be at least 2 control steps per excitation period ({2 * p.frequency:g} Hz), "
            f"got {scenario.control_rate!r}"
        )
    half = 0.5 * period_steps
    grid = _grid_period(half)

    def whole_sequences(cycles: float, seq: int, per_seq_periods: float) -> int:
        return max(1, math.ceil(cycles / per_seq_periods - 1e-9)) * seq

    if grid is not None:
        q, seq = grid
        mode, bins = "per-step", seq
        per_seq = 0.5 * q  # periods per grid period
        measure = whole_sequences(s.measure_cycles, seq, per_seq)
        settle = whole_sequences(s.settle_time / (tc * period_steps), seq, per_seq) if s.settle_time > 0 else 0
        search_settle = (
            whole_sequences(s.search_settle_time / (tc * period_steps), seq, per_seq) if s.search_settle_time > 0 else 0
        )
        warm_settle = whole_sequences(s.warm_settle_cycles, seq, per_seq) if s.warm_settle_cycles else 0
        warm_measure = whole_sequences(s.warm_measure_cycles, seq, per_seq)
    else:
        q, mode, bins = 0, "phase-locked", int(math.ceil(half - 1e-9))
        cycles = s.measure_cycles
        for c in range(s.measure_cycles, s.measure_cycles + MAX_COMMON_PERIODS + 1):
            if _whole(c * period_steps) is not None:
                cycles = c
                break
        measure = max(1, int(round(cycles * period_steps)))
        seq = measure
        settle = int(round(s.settle_time / tc))
        search_settle = int(round(s.search_settle_time / tc))
        warm_settle = int(round(s.warm_settle_cycles * period_steps))
        warm_measure = max(1, int(round(s.warm_measure_cycles * period_steps)))
    return _Layout(
        params=p,
        n_sub=scenario.n_sub,
        control_period=tc,
        steps_per_period=period_steps,
        bins=bins,
        half_periods=q,
        mode=mode,
        sequence_steps=seq,
        settle_steps=settle,
        measure_steps=measure,
        search_settle_steps=search_settle,
        warm_settle_steps=warm_settle,
        warm_measure_steps=warm_measure,
    )


def start_phase(lay: _Layout, theta: float) -> float:
    """The excitation phase (rad) at step 0 of a run at grid phase ``theta`` (fraction of a bin
    in per-step mode, of a control step in phase-locked mode)."""
    if lay.mode == "per-step":
        return theta * math.pi / lay.bins
    return theta * lay.w_tc


def step_bins(lay: _Layout, first: int, n_steps: int, theta: float) -> np.ndarray:
    """The table bin of control steps ``first .. first + n_steps - 1`` of a run started at grid
    phase ``theta``: ``(q j) mod S`` per step (per-step mode), the bin of the step's phase
    (mod pi) otherwise."""
    j = np.arange(first, first + n_steps, dtype=np.int64)
    if lay.mode == "per-step":
        return (lay.half_periods * j) % lay.bins
    phase = np.mod(start_phase(lay, theta) + j * lay.w_tc, math.pi)
    return np.clip(np.floor(phase * (lay.bins / math.pi)).astype(np.int64), 0, lay.bins - 1)


def bang_bang_table(lay: _Layout, on: float, duration: float, high: float, low: float) -> np.ndarray:
    """The bang-bang table: ``high`` in the bins whose centre lies in ``[on, on + duration)``
    control steps (mod the half-period) after the excitation's phase 0, ``low`` elsewhere."""
    centres = (np.arange(lay.bins) + 0.5) * (lay.half_steps / lay.bins)
    rel = np.mod(centres - on, lay.half_steps)
    return np.where(rel < duration, high, low)


# ---------------------------------------------------------------------------- evaluation
@dataclass
class _Runs:
    """Outcome of :meth:`_Evaluator.run` per row: score (W), end states, end step, halves check."""

    score: np.ndarray
    states: np.ndarray
    end_step: np.ndarray
    check: np.ndarray


class _Evaluator:
    """Measured scores of tables, many at once (one batched kernel call per chunk)."""

    def __init__(self, lay: _Layout) -> None:
        self.lay = lay
        self.p_row = lay.params.to_array()
        self.evaluations = 0
        self.row_steps = 0

    def params_rows(self, thetas: np.ndarray) -> np.ndarray:
        pa = np.repeat(self.p_row[None, :], thetas.size, axis=0)
        pa[:, P_PHASE] = [start_phase(self.lay, float(t)) for t in thetas]
        return pa

    def run(
        self,
        tables: np.ndarray,
        thetas: np.ndarray,
        settle: int,
        measure: int,
        states: np.ndarray | None = None,
        first: np.ndarray | None = None,
    ) -> _Runs:
        """Run row ``r`` (table ``tables[r]`` at grid phase ``thetas[r]``) for ``settle`` then
        ``measure`` control steps, from rest at step 0 or from ``states[r]`` at step ``first[r]``
        (a state reached by an earlier run of the same grid phase), and score the measured part."""
        lay = self.lay
        tables = np.atleast_2d(np.asarray(tables, dtype=np.float64))
        rows = tables.shape[0]
        thetas = np.asarray(thetas, dtype=np.float64).reshape(rows)
        pa = self.params_rows(thetas)
        total = settle + measure
        start = np.zeros(rows, dtype=np.int64) if first is None else np.asarray(first, dtype=np.int64).copy()
        u_all = np.empty((rows, total))
        for r in range(rows):
            u_all[r] = tables[r, step_bins(lay, int(start[r]), total, float(thetas[r]))]
        if states is None:
            st = np.stack([new_state(pa[r], u0=float(u_all[r, 0])) for r in range(rows)])
        else:
            st = np.array(states, dtype=np.float64, copy=True).reshape(rows, N_STATE)
        half = measure // 2
        e1 = np.zeros(rows)
        e2 = np.zeros(rows)
        e_start = self.energy(pa, st) if settle == 0 else np.zeros(rows)
        e_mid = np.zeros(rows)
        buf = np.empty((rows, min(CHUNK_STEPS, total), N_OUT))
        # chunks end at the window's start and middle, so the stored energy there can be read
        edges = sorted({0, total, *range(0, total, CHUNK_STEPS), settle, settle + half})
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            out = buf[:, : b - a, :]
            advance_schedule_batch(pa, st, np.ascontiguousarray(u_all[:, a:b]), lay.n_sub, out)
            d = out[:, :, O_D_FRIC].sum(axis=1)
            if a >= settle + half:
                e2 += d
            elif a >= settle:
                e1 += d
            if b == settle:
                e_start = self.energy(pa, st)
            if b == settle + half:
                e_mid = self.energy(pa, st)
        e_end = self.energy(pa, st)
        tc = lay.control_period
        t_meas = measure * tc
        score = (e1 + e2 - np.maximum(0.0, e_start - e_end)) / t_meas
        if not np.all(np.isfinite(score)):
            raise ValueError("a programme scored NaN or inf; the simulator is broken for this scenario")
        if half:
            s1 = (e1 - np.maximum(0.0, e_start - e_mid)) / (half * tc)
            s2 = (e2 - np.maximum(0.0, e_mid - e_end)) / ((measure - half) * tc)
            check = np.abs(s2 - s1) / np.maximum(np.abs(score), 1e-300)
        else:
            check = np.zeros(rows)
        self.evaluations += rows
        self.row_steps += rows * total
        return _Runs(score=score, states=st, end_step=start + total, check=check)

    @staticmethod
    def energy(pa: np.ndarray, st: np.ndarray) -> np.ndarray:
        return np.array([stored_energy(pa[r], st[r]) for r in range(st.shape[0])])

    def mean_score(self, tables: np.ndarray, thetas: np.ndarray, settle: int, measure: int) -> np.ndarray:
        """Mean score (W) of each table over the grid phases ``thetas``, from rest."""
        tables = np.atleast_2d(tables)
        n, k = tables.shape[0], thetas.size
        r = self.run(np.repeat(tables, k, axis=0), np.tile(thetas, n), settle, measure)
        return r.score.reshape(n, k).mean(axis=1)


def grid_phases(n: int) -> np.ndarray:
    """The ``n`` grid phases of the search: midpoints of ``[0, 1)``."""
    return (np.arange(n) + 0.5) / n


# ---------------------------------------------------------------------------- stages
def _structured(ev: _Evaluator, s: BestKnownSettings) -> tuple[np.ndarray, dict[str, float]]:
    """Grid over (on, duration) at the extreme levels and a line of constants, then a compass
    search over (on, duration, high, low). Returns the table and its parameters."""
    lay = ev.lay
    p = lay.params
    u_lo, u_hi = p.u_min, p.u_max
    h = lay.half_steps
    thetas = grid_phases(2)
    settle, measure = lay.search_settle_steps, lay.warm_measure_steps
    ons = np.arange(s.grid) * (h / s.grid)
    durs = (np.arange(1, s.grid + 1)) * (h / s.grid)
    cand = [(on, d, u_hi, u_lo) for on in ons for d in durs[:-1]] + [
        (0.0, h, u, u) for u in np.linspace(u_lo, u_hi, s.grid)
    ]
    scores = ev.mean_score(np.stack([bang_bang_table(lay, *c) for c in cand]), thetas, settle, measure)
    i = int(np.argmax(scores))
    x = np.array(cand[i], dtype=np.float64)
    best = float(scores[i])
    steps = np.array([h / s.grid, h / s.grid, 0.25 * (u_hi - u_lo), 0.25 * (u_hi - u_lo)])
    lo_b = np.array([-math.inf, 0.0, u_lo, u_lo])
    hi_b = np.array([math.inf, h, u_hi, u_hi])
    min_steps = np.array([0.02, 0.02, 1e-3 * (u_hi - u_lo), 1e-3 * (u_hi - u_lo)])
    for _ in range(s.compass_iterations):
        trials = []
        for d in range(4):
            for sgn in (1.0, -1.0):
                y = x.copy()
                y[d] = min(max(y[d] + sgn * steps[d], lo_b[d]), hi_b[d])
                if y[d] != x[d]:
                    trials.append(y)
        if not trials:
            break
        tr = np.stack(trials)
        sc = ev.mean_score(np.stack([bang_bang_table(lay, *t) for t in tr]), thetas, settle, measure)
        j = int(np.argmax(sc))
        if sc[j] > best:
            best, x = float(sc[j]), tr[j]
        else:
            steps = steps * 0.5
            if np.all(steps < min_steps):
                break
    on, dur, hi, lo = (float(v) for v in x)
    on = on % h
    info = {"on_steps": on, "duration_steps": dur, "off_steps": (on + dur) % h, "command_high": hi, "command_low": lo}
    return bang_bang_table(lay, on, dur, hi, lo), info


def _interp_periodic(knots: np.ndarray, bins: int) -> np.ndarray:
    """Periodic piecewise-linear interpolation of (n, D) knot values onto ``bins`` bin centres."""
    d = knots.shape[1]
    x = (np.arange(bins) + 0.5) * (d / bins) - 0.5
    i0 = np.floor(x).astype(np.int64)
    t = x - i0
    return knots[:, i0 % d] * (1.0 - t) + knots[:, (i0 + 1) % d] * t


class _Anchors:
    """Per grid phase: the state (and its step) of the steady state of the incumbent table,
    from which candidates are scored."""

    def __init__(self, states: np.ndarray, steps: np.ndarray) -> None:
        self.states = states.copy()
        self.steps = steps.copy()

    def move(self, k: int, state: np.ndarray, step: int) -> None:
        self.states[k] = state
        self.steps[k] = step


def _warm(ev: _Evaluator, tables: np.ndarray, owner: np.ndarray, thetas: np.ndarray, anchors: _Anchors) -> _Runs:
    lay = ev.lay
    return ev.run(
        tables,
        thetas[owner],
        lay.warm_settle_steps,
        lay.warm_measure_steps,
        states=anchors.states[owner],
        first=anchors.steps[owner],
    )


def _parameterization(
    lay: _Layout, s: BestKnownSettings, starts: np.ndarray
) -> tuple[int, str, Callable[[np.ndarray, int], np.ndarray], list[np.ndarray], list[float]]:
    """What CMA-ES searches: ``(dim, description, to_tables, x0s, bounds)``: a free command per
    bin (tables of at most ``max_knots`` bins) or a periodic piecewise-linear correction on
    ``max_knots`` knots of each phase's start table; ``to_tables(x, k)`` maps a candidate of grid
    phase ``k`` to its (S,) table of commands (V or N)."""
    p = lay.params
    span = p.u_max - p.u_min
    k_n = starts.shape[0]
    if lay.bins <= s.max_knots:
        desc = f"a free command per bin ({lay.bins} bins), re-optimized per grid phase"

        def to_tables(x: np.ndarray, k: int) -> np.ndarray:
            return p.u_min + np.clip(x, 0.0, 1.0) * span

        return lay.bins, desc, to_tables, [(starts[k] - p.u_min) / span for k in range(k_n)], [0.0, 1.0]
    dim = s.max_knots
    desc = (
        f"a table of {lay.bins} bins (the bang-bang one, then the first round's) plus a periodic "
        f"piecewise-linear correction on {dim} knots, re-optimized per grid phase"
    )

    def to_correction_tables(x: np.ndarray, k: int) -> np.ndarray:
        corr = _interp_periodic(np.clip(np.atleast_2d(x), -1.0, 1.0), lay.bins) * span
        return np.clip(starts[k][None, :] + corr, p.u_min, p.u_max)[0]

    # a correction of each phase's start table (the bang-bang one, then the first round's)
    return dim, desc, to_correction_tables, [np.zeros(dim) for _ in range(k_n)], [-1.0, 1.0]


def _cma_strategies(
    s: BestKnownSettings, x0s: list[np.ndarray], sigma: float, generations: int, bounds: list[float], seed: int
) -> list[Any]:
    """One box-constrained CMA-ES strategy per grid phase, seeded ``seed * 1000 + k + 1``."""
    import cma

    opts: dict[str, Any] = {
        "verbose": -9,
        "maxiter": generations,
        "tolfun": 0.0,
        "tolx": 1e-7,
        "tolfunhist": 0.0,
        "tolstagnation": 10**9,
        "bounds": bounds,
    }
    if s.cma_popsize:
        opts["popsize"] = s.cma_popsize
    strategies = []
    for k in range(len(x0s)):
        strategies.append(cma.CMAEvolutionStrategy(x0s[k], sigma, {**opts, "seed": seed * 1000 + k + 1}))
    return strategies


def _cma_generations(
    ev: _Evaluator,
    strategies: list[Any],
    generations: int,
    to_tables: Callable[[np.ndarray, int], np.ndarray],
    thetas: np.ndarray,
    anchors: _Anchors,
    best: np.ndarray,
    best_tables: np.ndarray,
) -> None:
    """Advance every grid phase's strategy together, every candidate a row of one kernel call
    per generation; ``best`` (W), ``best_tables`` and the anchors follow each new best in place."""
    k_n = thetas.size
    for _ in range(generations):
        live = [k for k in range(k_n) if not strategies[k].stop()]
        if not live:
            break
        asks = {k: np.asarray(strategies[k].ask()) for k in live}
        tables, owner = [], []
        for k in live:
            for x in asks[k]:
                tables.append(to_tables(x, k))
                owner.append(k)
        own = np.array(owner)
        res = _warm(ev, np.stack(tables), own, thetas, anchors)
        for k in live:
            rows = np.flatnonzero(own == k)
            strategies[k].tell(list(asks[k]), list(-res.score[rows]))
            j = rows[int(np.argmax(res.score[rows]))]
            if res.score[j] > best[k]:
                best[k] = res.score[j]
                best_tables[k] = tables[j]
                anchors.move(k, res.states[j], int(res.end_step[j]))


def _search(
    ev: _Evaluator,
    s: BestKnownSettings,
    starts: np.ndarray,
    thetas: np.ndarray,
    anchors: _Anchors,
    seed: int,
    second: bool = False,
) -> tuple[np.ndarray, str]:
    """CMA-ES per grid phase (all phases' candidates in one kernel call per generation), then a
    coordinate polish. ``starts``: (K, S) start tables. Returns the (K, S) best tables. The
    ``second`` round starts from refined tables: half the generations, a third of the step."""
    lay = ev.lay
    k_n = thetas.size
    dim, desc, to_tables, x0s, bounds = _parameterization(lay, s, starts)
    best_tables = np.array(starts, dtype=np.float64, copy=True)
    first = _warm(ev, best_tables, np.arange(k_n), thetas, anchors)
    best = first.score.copy()
    for k in range(k_n):
        anchors.move(k, first.states[k], int(first.end_step[k]))
    generations = s.cma_generations // 2 if second else s.cma_generations
    lam = s.cma_popsize or 4 + int(3 * math.log(dim))
    per_generation = k_n * lam * (lay.warm_settle_steps + lay.warm_measure_steps)
    generations = min(generations, max(1, s.stage_row_steps // per_generation))
    sigma = s.cma_sigma / 3.0 if second else s.cma_sigma
    if generations:
        strategies = _cma_strategies(s, x0s, sigma, generations, bounds, seed)
        _cma_generations(ev, strategies, generations, to_tables, thetas, anchors, best, best_tables)
    best_tables = _polish(ev, s, best_tables, best, thetas, anchors)
    return best_tables, desc


def _share(ev: _Evaluator, tables: np.ndarray, thetas: np.ndarray, anchors: _Anchors) -> np.ndarray:
    """Every grid phase tries every phase's table, as it is and shifted by one bin either way
    (a table tuned at ``theta`` is the same programme at ``theta + 1`` rolled by one bin, so the
    phases near 1 learn from those near 0), and keeps the best."""
    k_n = thetas.size
    pool = np.concatenate([tables, np.roll(tables, 1, axis=1), np.roll(tables, -1, axis=1)])
    cand = np.tile(pool, (k_n, 1))
    own = np.repeat(np.arange(k_n), pool.shape[0])
    res = _warm(ev, cand, own, thetas, anchors)
    out = tables.copy()
    for k in range(k_n):
        rows = np.flatnonzero(own == k)
        j = rows[int(np.argmax(res.score[rows]))]
        out[k] = cand[j]
        anchors.move(k, res.states[j], int(res.end_step[j]))
    return out


def _polish(
    ev: _Evaluator, s: BestKnownSettings, tables: np.ndarray, best: np.ndarray, thetas: np.ndarray, anchors: _Anchors
) -> np.ndarray:
    """Coordinate search per grid phase: each free bin +- delta (the bins at the table's
    largest jumps, at most 32, when it has more), the best move per phase kept; delta halves
    when no phase improves."""
    lay = ev.lay
    p = lay.params
    span = p.u_max - p.u_min
    k_n = thetas.size
    tables = tables.copy()
    delta = 0.1 * span
    per_iteration = k_n * 2 * min(lay.bins, 32) * (lay.warm_settle_steps + lay.warm_measure_steps)
    for _ in range(min(s.polish_iterations, max(1, s.stage_row_steps // per_iteration))):
        cand, owner = [], []
        for k in range(k_n):
            t0 = tables[k]
            if lay.bins <= 32:
                free = np.arange(lay.bins)
            else:
                jump = np.abs(t0 - np.roll(t0, 1)) + np.abs(t0 - np.roll(t0, -1))
                free = np.sort(np.argsort(-jump, kind="stable")[:32])
            for b in free:
                for sgn in (1.0, -1.0):
                    t = t0.copy()
                    t[b] = min(max(t[b] + sgn * delta, p.u_min), p.u_max)
                    if t[b] != t0[b]:
                        cand.append(t)
                        owner.append(k)
        if not cand:
            break
        own = np.array(owner)
        ct = np.stack(cand)
        res = _warm(ev, ct, own, thetas, anchors)
        improved = False
        for k in range(k_n):
            rows = np.flatnonzero(own == k)
            if rows.size == 0:
                continue
            j = rows[int(np.argmax(res.score[rows]))]
            if res.score[j] > best[k]:
                best[k] = res.score[j]
                tables[k] = ct[j]
                anchors.move(k, res.states[j], int(res.end_step[j]))
                improved = True
        if not improved:
            delta *= 0.5
    return tables


# ---------------------------------------------------------------------------- entry point
def best_known_settings_key(settings: BestKnownSettings, seed: int, start: str, fingerprint: str) -> dict[str, Any]:
    """The settings part of the cache key (with this module's fingerprint; the scenario and the
    simulator's source are in the key already)."""
    return {"settings": settings.as_dict(), "seed": int(seed), "start": start, "fingerprint": fingerprint}


def _check_best_known_request(scenario: Scenario, start: str, seed: int) -> None:
    """Raise on what :func:`find_best_known` cannot search: not a scenario, randomized, not a
    single tone, an unknown start, a bad seed, no excitation."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"find_best_known needs a Scenario, got {type(scenario).__name__}")
    if scenario.is_randomized:
        raise ValueError(
            f"{scenario.label} is randomized per episode: it has a best programme per draw (Scenario.draws)"
        )
    require_tone(scenario, "best-known", "its programme is periodic in the excitation's phase")
    params = scenario.params
    if start not in STARTS:
        raise ValueError(f"start must be one of {', '.join(STARTS)}, got {start!r}")
    if not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if not params.amplitude > 0:
        raise ValueError(f"amplitude must lie in (0, inf) N for a best programme, got {params.amplitude!r}")


def find_best_known(
    scenario: Scenario,
    *,
    cache: TuningCache | None = None,
    quick: bool = False,
    seed: int = 0,
    start: str = "bang-bang",
    settings: BestKnownSettings | None = None,
    shipped: bool = True,
) -> BestKnownResult:
    """The best known periodic normal-force programme of ``scenario`` (module docstring): its
    physics (SI units) at its control rate (Hz, how often the command may change). ``quick``
    uses :data:`QUICK_SETTINGS` (unless ``settings`` is given); ``seed`` seeds CMA-ES; ``start``
    is ``"bang-bang"`` (the search starts from the structured programme) or ``"constant"``
    (from the best constant command of the structured grid).

    Cached per scenario, settings and :func:`code_fingerprint` (``cache``: a
    :class:`~frictiongym.agents.cache.TuningCache`, default the process-wide one). With
    ``shipped`` a suite scenario searched with the default settings is read from the packaged
    table (:mod:`frictiongym.agents.best_known_table`) instead of searched."""
    _check_best_known_request(scenario, start, seed)
    s = settings or (QUICK_SETTINGS if quick else BestKnownSettings())
    lay = _layout(scenario, s)  # validates control_rate against the excitation period
    fp = code_fingerprint()

    def compute() -> dict[str, Any]:
        return _compute_best_known(scenario, lay, s, start, int(seed), fp)

    key = best_known_settings_key(s, int(seed), start, fp)
    entry = shipped_best_known(scenario, key) if shipped else None
    if entry is not None:  # a suite scenario: the packaged table (benchmarks/best_known_table.py)
        return BestKnownResult(**entry)
    return BestKnownResult(**cached("best-known", scenario, key, compute, cache))


def _start_tables(
    ev: _Evaluator, s: BestKnownSettings, start: str, bb_table: np.ndarray, thetas: np.ndarray
) -> np.ndarray:
    """The (K, S) tables the search starts from: the bang-bang table, or the best constant
    command of the structured grid (scored at the first grid phase from rest)."""
    lay = ev.lay
    p = lay.params
    k_n = thetas.size
    if start == "bang-bang":
        return np.repeat(bb_table[None, :], k_n, axis=0)
    consts = np.linspace(p.u_min, p.u_max, s.grid)
    sc = ev.mean_score(
        np.repeat(consts[:, None], lay.bins, axis=1), thetas[:1], lay.settle_steps, lay.warm_measure_steps
    )
    return np.full((k_n, lay.bins), consts[int(np.argmax(sc))])


def _search_per_step(
    ev: _Evaluator, s: BestKnownSettings, start: str, starts: np.ndarray, base: _Runs, thetas: np.ndarray, seed: int
) -> tuple[np.ndarray, str]:
    """Per-step mode: ``s.rounds`` rounds of :func:`_search` from the anchors ``base`` (each grid
    phase's steady state under the bang-bang table), sharing the tables between rounds."""
    anchors = _Anchors(base.states, base.end_step)
    # from a constant the search has far to go: a wider first step
    first = s if start == "bang-bang" else dataclasses.replace(s, cma_sigma=max(s.cma_sigma, 0.3))
    tables, desc = _search(ev, first, starts, thetas, anchors, seed)
    # further rounds from the best of every phase's tables (each phase's own included)
    for r in range(1, s.rounds):
        tables = _share(ev, tables, thetas, anchors)
        tables, _ = _search(ev, s, tables, thetas, anchors, seed + r, second=True)
    return tables, desc


@dataclass
class _FinalScores:
    """The final scoring from rest over the full windows (scores in W, per grid phase)."""

    power_k: np.ndarray  # (K,) the score each grid phase keeps
    check: np.ndarray  # (K,) its settle check
    win: np.ndarray  # (K,) whether a searched table (not the bang-bang one) won the phase
    tables: np.ndarray  # (K, S) the table each grid phase keeps
    fixed_table: np.ndarray  # (S,) the best single table over every phase
    fixed_k: np.ndarray  # (K,) its scores
    structured_k: np.ndarray  # (K,) the bang-bang table's scores


def _final_scores(ev: _Evaluator, tables: np.ndarray, bb_table: np.ndarray, thetas: np.ndarray) -> _FinalScores:
    """Every phase's table at every phase from rest over the full windows (the bang-bang table
    among them), so each phase keeps the best of all and the best single table over every phase
    is known."""
    lay = ev.lay
    k_n = thetas.size
    pool = np.concatenate([tables, bb_table[None, :]])
    n_pool = pool.shape[0]
    cross = ev.run(np.repeat(pool, k_n, axis=0), np.tile(thetas, n_pool), lay.settle_steps, lay.measure_steps)
    cross_k = cross.score.reshape(n_pool, k_n)
    check_k = cross.check.reshape(n_pool, k_n)
    pick = np.argmax(cross_k, axis=0)
    power_k = cross_k[pick, np.arange(k_n)]
    check = check_k[pick, np.arange(k_n)]
    win = pick < k_n  # a searched table, not the bang-bang one
    tables = pool[pick]
    fixed_i = int(np.argmax(cross_k.mean(axis=1)))
    fixed_table, fixed_k = pool[fixed_i], cross_k[fixed_i]
    if lay.mode != "per-step":  # one table: the per-phase tables are that table
        power_k, tables = fixed_k, np.repeat(fixed_table[None, :], k_n, axis=0)
        check = check_k[fixed_i]
    return _FinalScores(power_k, check, win, tables, fixed_table, fixed_k, cross_k[-1])


def _bang_bang_summary(lay: _Layout, bb_info: dict[str, float]) -> dict[str, float]:
    """The structured programme's figures with its switching angles (rad) and forces (N)."""
    p = lay.params
    w_tc = lay.w_tc
    bb = dict(bb_info)
    bb.update(
        on_rad=bb["on_steps"] * w_tc,
        off_rad=bb["off_steps"] * w_tc,
        normal_force_high=float(p.normal_force(bb["command_high"])),
        normal_force_low=float(p.normal_force(bb["command_low"])),
    )
    return bb


def _compute_best_known(
    scenario: Scenario, lay: _Layout, s: BestKnownSettings, start: str, seed: int, fp: str
) -> dict[str, Any]:
    """The search of :func:`find_best_known` (module docstring: structured, per grid phase,
    final), as the fields of a :class:`BestKnownResult`."""
    t0 = time.perf_counter()
    ev = _Evaluator(lay)
    p = lay.params
    bb_table, bb_info = _structured(ev, s)
    n_struct = ev.evaluations
    thetas = grid_phases(s.offsets)
    k_n = thetas.size
    # the anchors: each grid phase's steady state under the bang-bang table, from rest
    base = ev.run(np.repeat(bb_table[None, :], k_n, axis=0), thetas, lay.settle_steps, lay.measure_steps)
    starts = _start_tables(ev, s, start, bb_table, thetas)
    n_search0 = ev.evaluations
    if lay.mode == "per-step":
        tables, desc = _search_per_step(ev, s, start, starts, base, thetas, seed)
    else:  # no grid period: one table, searched at every grid offset from rest
        tables, desc = _phase_locked_search(ev, s, starts[0], bb_table, thetas, seed)
    n_search = ev.evaluations - n_search0
    final = _final_scores(ev, tables, bb_table, thetas)
    power_k, fixed_table = final.power_k, final.fixed_table
    mean = float(np.mean(power_k))
    seq = step_bins(lay, 0, min(lay.sequence_steps, MAX_SEQUENCE_STEPS), 0.5)
    res = BestKnownResult(
        power=mean,
        power_offsets=[float(v) for v in power_k],
        offsets=[float(t) for t in thetas],
        offset_spread=float((power_k.max() - power_k.min()) / mean) if mean > 0 else 0.0,
        power_fixed=float(np.mean(final.fixed_k)),
        power_fixed_offsets=[float(v) for v in final.fixed_k],
        structured_power=float(np.mean(final.structured_k)),
        power_bound=power_bound(p.amplitude, p.damping),
        tables=[[float(v) for v in t] for t in final.tables],
        table=[float(v) for v in fixed_table],
        table_normal_force=[float(max(p.normal_force(v), 0.0)) for v in fixed_table],
        mode=lay.mode,
        bins=lay.bins,
        half_periods=lay.half_periods,
        bin_width_rad=float(math.pi / lay.bins),
        steps_per_period=float(lay.steps_per_period),
        commands_per_step=[float(fixed_table[b]) for b in seq],
        sequence_steps=lay.sequence_steps,
        bang_bang=_bang_bang_summary(lay, bb_info),
        parameterization=desc,
        source_offsets=["search" if w else "bang-bang" for w in final.win],
        control_rate=float(scenario.control_rate),
        n_sub=lay.n_sub,
        dt=float(p.dt),
        settle_time=lay.settle_steps * lay.control_period,
        settle_steps=lay.settle_steps,
        measure_time=lay.measure_steps * lay.control_period,
        measure_steps=lay.measure_steps,
        measure_cycles=float(lay.measure_steps / lay.steps_per_period),
        settle_check=float(np.max(final.check)),
        evaluations=ev.evaluations,
        structured_evaluations=n_struct,
        search_evaluations=n_search,
        row_steps=ev.row_steps,
        seed=seed,
        start=start,
        settings=s.as_dict(),
        fingerprint=fp,
        wall_time=time.perf_counter() - t0,
    )
    return res.as_dict()


def _phase_locked_search(
    ev: _Evaluator, s: BestKnownSettings, start: np.ndarray, base_table: np.ndarray, thetas: np.ndarray, seed: int
) -> tuple[np.ndarray, str]:
    """Phase-locked mode (no grid period): CMA-ES over one table scored as the mean over the grid
    offsets from rest (short windows); returns that table for every grid offset."""
    import cma

    lay = ev.lay
    p = lay.params
    span = p.u_max - p.u_min
    direct = lay.bins <= s.max_knots
    dim = lay.bins if direct else s.max_knots
    lo, hi = (0.0, 1.0) if direct else (-1.0, 1.0)

    def to_tables(xs: np.ndarray) -> np.ndarray:
        xs = np.clip(np.atleast_2d(xs), lo, hi)
        if direct:
            return p.u_min + xs * span
        return np.clip(base_table[None, :] + _interp_periodic(xs, lay.bins) * span, p.u_min, p.u_max)

    x0 = (start - p.u_min) / span if direct else np.zeros(dim)
    best_x, best = np.asarray(x0, dtype=np.float64), -math.inf
    if s.cma_generations:
        opts = {"seed": seed + 1, "verbose": -9, "maxiter": s.cma_generations, "bounds": [lo, hi], "tolfun": 0.0}
        if s.cma_popsize:
            opts["popsize"] = s.cma_popsize
        es = cma.CMAEvolutionStrategy(np.asarray(x0, dtype=np.float64), s.cma_sigma, opts)
        sub = thetas[:: max(1, thetas.size // 2)]
        while not es.stop():
            xs = np.asarray(es.ask())
            sc = ev.mean_score(to_tables(xs), sub, lay.search_settle_steps, lay.warm_measure_steps)
            es.tell(list(xs), list(-sc))
            j = int(np.argmax(sc))
            if sc[j] > best:
                best, best_x = float(sc[j]), xs[j]
    desc = f"one phase-locked table of {lay.bins} bins" + ("" if direct else f" (bang-bang plus {dim} knots)")
    return np.repeat(to_tables(best_x), thetas.size, axis=0), desc


def describe_programme(result: BestKnownResult, unit: str) -> str:
    """A compact one-line description: bang-bang phases and levels."""
    bb = result.bang_bang
    return (
        f"bang-bang: {bb['command_high']:.4g} {unit} from {bb['on_steps']:.2f} to {bb['off_steps']:.2f} control steps "
        f"after the excitation's phase 0 in every half-period ({math.degrees(bb['on_rad']):.1f}-"
        f"{math.degrees(bb['off_rad']):.1f} deg), {bb['command_low']:.4g} {unit} otherwise"
    )


class BestKnownAgent(CommandAgent):
    """Plays its scenario's best known programme (:func:`find_best_known`) from the observed phase.

    Per-step mode: the observed excitation phase ``phi`` at the step's start gives the bin
    position ``x = S (phi mod pi) / pi``; its fractional part is the episode's grid phase, the
    nearest of the search's grid phases ``theta_k`` (circularly) picks that phase's table and
    ``round(x - theta_k) mod S`` its bin, so every step plays exactly the command the finder
    scored for it. Phase-locked mode: the bin the phase falls in. Evaluated like every agent, it
    shows in the env itself where the ``/ best known`` column's reference lies."""

    name = "best-known"

    def __init__(self, scenario: Scenario, cache: TuningCache | None = None, quick: bool = False) -> None:
        require_tone(scenario, self.name, "its programme is periodic in the excitation's phase")
        super().__init__(scenario)
        self.result = find_best_known(scenario, cache=cache, quick=quick)
        r = self.result
        self._tables = np.asarray(r.tables, dtype=np.float64)
        self._thetas = np.asarray(r.offsets, dtype=np.float64)
        self._fixed = np.asarray(r.table, dtype=np.float64)
        self.spec = self.name

    def commands(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        r = self.result
        x = np.mod(excitation_phase(obs), math.pi) * (r.bins / math.pi)
        if r.mode != "per-step":
            b = np.clip(np.floor(x).astype(np.int64), 0, r.bins - 1)
            return self._fixed[b], state
        frac = x - np.floor(x)
        d = np.abs(frac[:, None] - self._thetas[None, :])
        k = np.argmin(np.minimum(d, 1.0 - d), axis=1)
        b = np.mod(np.rint(x - self._thetas[k]).astype(np.int64), r.bins)
        return self._tables[k, b], state

    def describe(self) -> dict[str, Any]:
        r = self.result
        return {
            **super().describe(),
            "best_known_power": r.power,
            "mode": r.mode,
            "bins": r.bins,
            "table": list(r.table),
        }


# ---------------------------------------------------------------------------- names before 0.3
#: Aliases kept for one release: the reference was called the "achievable optimum" before 0.3;
#: it is best known (a lower bound), so the new names say so.
OptimumSettings = BestKnownSettings
OptimumResult = BestKnownResult
find_optimum = find_best_known
optimum_settings_key = best_known_settings_key


class OptimalAgent(BestKnownAgent):
    """The agent ``optimal`` of 0.2, now :class:`BestKnownAgent` (``best-known``); kept for one release."""

    name = "optimal"


__all__ = [
    "BestKnownAgent",
    "BestKnownResult",
    "BestKnownSettings",
    "OptimalAgent",
    "OptimumResult",
    "OptimumSettings",
    "QUICK_SETTINGS",
    "STARTS",
    "bang_bang_table",
    "best_known_settings_key",
    "code_fingerprint",
    "describe_programme",
    "find_best_known",
    "find_optimum",
    "grid_phases",
    "optimum_settings_key",
    "start_phase",
    "step_bins",
]
