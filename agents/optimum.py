"""The achievable optimum: the best periodic normal-force programme at the control rate.

:func:`find_optimum` searches, on the project's own batched kernel
(:func:`~frictiongym.envs.core.kernel.advance_schedule_batch`), the command programme that
maximizes the steady-state contact dissipation of a scenario when the command may change
once per control step (the env's timing: ``n_sub`` substeps of a ``dt`` slightly adjusted so
that they fill a control period, derived by :func:`frictiongym.envs.scenario.build_config`).
It is the reference that a feedback law or a trained policy locked onto the periodic steady
state can at best reach.

The programme
-------------
A *phase-locked table*: the command of control step ``j`` is ``table[b]`` where ``b`` is the
bin of the excitation phase at the start of the step. With ``P = control_rate / f`` control
steps per excitation period and ``H = P / 2`` per half-period:

* ``H`` a whole number (e.g. 2 kHz at 100 Hz): ``M = H`` bins over the half-period, the
  normal force repeats every half-period (half-wave symmetric, ``F_N(t + T/2) = F_N(t)``: the
  motion at ``t + T/2`` is the mirror of the motion at ``t`` and the normal force is even in
  it). Each bin is exactly one control step: a free per-step programme of ``H`` commands.
* else ``P`` a whole number (e.g. 2 kHz at 80 Hz, ``P = 25``): ``M = P`` bins over the period,
  one per control step: a free per-step programme over one excitation period (no symmetry
  imposed, since half a period is not a whole number of steps).
* else, when ``q H`` is a whole number ``K <= max_knots`` for some ``q`` (e.g. 2 kHz at
  120 Hz: ``3 H = 25`` steps; 1 kHz at 80 Hz: ``4 H = 25``): a free per-step programme over
  that **common period** of ``q`` half-periods (``M = K`` bins, one per step; the normal force
  repeats every ``q`` half-periods, so the grid may fall differently in each of them).
* else (e.g. 2 kHz at 45 Hz, ``P = 44.4``, ``9 H = 200``): a **phase-locked** half-wave-symmetric programme,
  ``M = ceil(H)`` bins over the half-period; step ``j`` gets the command of the bin its
  excitation phase (mod pi) falls in, so the per-step sequence is periodic only over the common
  period of the grid and the half-period (e.g. 9 half-periods = 200 steps at 45 Hz, 2 kHz), and
  bins are slightly narrower than a step.

In every case the bins are at most one control step wide, so the table can express any
grid-aligned bang-bang programme of the class.

Search
------
1. *Structured*: a half-wave-symmetric bang-bang programme, ``F_N,high`` while the position
   within the half-period (in control steps from the excitation's phase 0, i.e. its
   maximum) lies in ``[on, on + duration)``, ``F_N,low`` otherwise: a grid over (on, duration)
   at the actuator's extreme levels, then a compass search over (on, duration, high, low).
2. *Free*: CMA-ES (Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772; the
   ``cma`` package) over the table, started from the bang-bang table (or, with
   ``start="constant"``, from the best constant). Tables longer than ``max_knots`` bins are
   refined as a clipped bang-bang table plus a periodic piecewise-linear correction on
   ``max_knots`` knots (stated in :attr:`OptimumResult.parameterization`).

Every candidate of a stage (and of each CMA generation) is one row per grid offset of one
batched kernel call.

Power and grid phase
--------------------
Power is the contact dissipation (``O_D_FRIC``: friction work less the rise of bristle
energy) measured in steady state: from rest, a settle window, then a measure window of whole
excitation periods (extended to the smallest whole number of periods that is also a whole
number of control steps, when one exists within 40 periods). The excitation's phase relative
to the control grid (the *grid offset*, in ``[0, 1)`` control step) moves the switching
instants relative to the motion by up to one step; for a fixed table the power varies by a
few % across a step (a sawtooth: the commands lag more and more until they snap back a bin).
A candidate's score is therefore the mean over ``offsets`` equally spaced grid offsets
(midpoints of ``[0, 1)`` step), i.e. the expected power of the phase-locked programme under
a random grid phase, as the env draws it; the final evaluation uses ``final_offsets`` (16 by
default, a midpoint-rule error well below 0.1 % here). The offsets are taken from the whole
control step at or before ``params.phase``, so a fractional excitation phase changes only
the time origin, not the result. The result lists the power at each final offset (a policy
that adapts to the grid offset could reach the per-offset optimum, which is higher than the
mean of one fixed table by at most about half the reported spread).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from frictiongym.agents.cache import TuningCache
from frictiongym.agents.cache import code_fingerprint as shared_fingerprint
from frictiongym.agents.tuning import cached
from frictiongym.envs.core.analytic import power_bound
from frictiongym.envs.core.kernel import advance_schedule_batch, new_state
from frictiongym.envs.core.layout import N_OUT, N_STATE, O_D_FRIC, P_PHASE
from frictiongym.envs.core.params import DamperParams
from frictiongym.envs.scenario import Scenario
from frictiongym.envs.spaces import excitation_phase

from .base import CommandAgent, require_tone

#: Starting points of the CMA-ES stage.
STARTS = ("bang-bang", "constant")
#: Longest schedule chunk per kernel call (control steps): bounds the (rows, steps, N_OUT) output buffer.
CHUNK_STEPS = 2048
#: Measure windows are stretched to whole control steps over at most this many periods.
MAX_COMMON_PERIODS = 40


@dataclass(frozen=True)
class OptimumSettings:
    """Budget and windows of :func:`find_optimum` (part of the cache key).

    ``settle_time`` (s) from rest before measuring; ``measure_cycles`` whole excitation periods
    measured (stretched, see the module docstring); ``offsets`` grid offsets per candidate in
    the search, ``final_offsets`` in the final evaluation; ``grid`` points per axis of the
    (on, duration) grid; ``compass_iterations`` of the structured refinement;
    ``cma_generations`` and ``cma_popsize`` (0: CMA's default 4 + 3 ln n) of the free stage,
    initial step ``cma_sigma`` (fraction of the command range); ``max_knots`` the largest
    number of free CMA variables; ``adapt_offsets`` grid offsets and ``adapt_iterations``
    coordinate-search iterations of the per-offset re-tuning (0: none)."""

    settle_time: float = 0.4
    measure_cycles: int = 10
    offsets: int = 4
    final_offsets: int = 16
    grid: int = 12
    compass_iterations: int = 24
    cma_generations: int = 120
    cma_popsize: int = 0
    cma_sigma: float = 0.15
    max_knots: int = 64
    adapt_offsets: int = 8
    adapt_iterations: int = 6

    def __post_init__(self) -> None:
        if not (math.isfinite(self.settle_time) and self.settle_time >= 0):
            raise ValueError(f"settle_time must lie in [0, inf) s, got {self.settle_time!r}")
        for name, low in (
            ("measure_cycles", 1),
            ("offsets", 1),
            ("final_offsets", 1),
            ("grid", 2),
            ("compass_iterations", 0),
            ("cma_generations", 0),
            ("cma_popsize", 0),
            ("max_knots", 2),
            ("adapt_offsets", 1),
            ("adapt_iterations", 0),
        ):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= low):
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
        if not (math.isfinite(self.cma_sigma) and 0 < self.cma_sigma <= 1):
            raise ValueError(f"cma_sigma must lie in (0, 1] (fraction of the command range), got {self.cma_sigma!r}")

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


#: Quick settings for tests and smoke runs (shorter windows, small budgets).
QUICK_SETTINGS = OptimumSettings(
    settle_time=0.25,
    measure_cycles=4,
    offsets=2,
    final_offsets=4,
    grid=8,
    compass_iterations=8,
    cma_generations=8,
    adapt_offsets=4,
    adapt_iterations=2,
)


@dataclass(frozen=True)
class OptimumResult:
    """The best periodic programme of a scenario (SI units; commands in V or N).

    ``power`` (W): its steady-state contact dissipation, the mean over ``final_offsets`` grid
    offsets, listed in ``power_offsets`` (W) at ``offsets_steps`` (the excitation's phase at
    the start of step 0, in control steps); ``offset_spread`` = (max - min) / mean of those.
    ``structured_power`` (W): the best bang-bang programme's power, evaluated the same way.
    ``table`` (M commands) and ``table_normal_force`` (N): the programme, bin ``b`` covering
    the excitation phase ``[b, b+1) * bin_width_rad`` (phase 0 = the excitation's maximum,
    ``F cos(w t + phase)``), i.e. ``[b, b+1) * bin_width_steps`` control steps; ``span`` is
    ``"half-period"`` (the table repeats every half-period) or ``"period"``. ``mode`` says how
    steps map onto bins (module docstring). ``commands_per_step``: the commands of the first
    ``sequence_steps`` control steps (one period of the per-step sequence), step 0 starting at
    the excitation phase ``floor(phase / (w T_c)) * w T_c``.
    ``bang_bang``: the structured programme (``on_steps``/``off_steps`` in control steps after
    the excitation's phase 0 within the half-period, the same in rad, levels as commands and
    normal forces). Windows: ``settle_time``/``settle_steps``, ``measure_time``/
    ``measure_steps``/``measure_cycles``; ``settle_check``: relative difference of the power in
    the two halves of the measure window (how steady the steady state was).
    ``power_adapted`` (W): the mean over ``adapted_offsets_steps`` of the table re-tuned at
    each grid offset separately (``adapted_tables``, powers ``power_adapted_offsets``, spread
    ``adapted_spread``): what a controller that knows the grid offset (a feedback law does,
    implicitly) can reach; at least ``power`` up to the offsets' sampling.
    """

    power: float
    power_offsets: list[float]
    offsets_steps: list[float]
    offset_spread: float
    structured_power: float
    power_bound: float
    table: list[float]
    table_normal_force: list[float]
    span: str
    mode: str
    bins: int
    bin_width_rad: float
    bin_width_steps: float
    steps_per_period: float
    commands_per_step: list[float]
    sequence_steps: int
    bang_bang: dict[str, float]
    parameterization: str
    source: str  # which stage gave the final programme: "cma" or "bang-bang"
    control_rate: float
    n_sub: int
    dt: float
    settle_time: float
    settle_steps: int
    measure_time: float
    measure_steps: int
    measure_cycles: int
    settle_check: float
    evaluations: int
    structured_evaluations: int
    cma_evaluations: int
    seed: int
    start: str
    settings: dict[str, Any] = field(default_factory=dict)
    fingerprint: str = ""
    wall_time: float = 0.0
    power_adapted: float = math.nan
    power_adapted_offsets: list[float] = field(default_factory=list)
    adapted_offsets_steps: list[float] = field(default_factory=list)
    adapted_spread: float = math.nan
    adapted_tables: list[list[float]] = field(default_factory=list)
    adapt_evaluations: int = 0

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def code_fingerprint() -> str:
    """The fingerprint of the code behind a cached optimum: the simulator's, the envs' and the
    agents' source, this module included (:func:`frictiongym.agents.cache.code_fingerprint`)."""
    return shared_fingerprint()


# ---------------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class _Layout:
    params: DamperParams  # with the control-rate-adjusted dt
    n_sub: int
    control_period: float  # s
    steps_per_period: float  # P
    span_steps: float  # steps covered by the table (H or P)
    bins: int
    span: str
    mode: str
    settle_steps: int
    measure_steps: int
    measure_cycles: int
    sequence_steps: int

    @property
    def half_steps(self) -> float:
        return 0.5 * self.steps_per_period


def _whole(x: float) -> int | None:
    r = round(x)
    return int(r) if abs(x - r) <= 1e-9 * max(1.0, abs(x)) and r > 0 else None


def _layout(scenario: Scenario, s: OptimumSettings) -> _Layout:
    p = scenario.params
    control_rate = scenario.control_rate
    tc = scenario.control_period
    period_steps = 1.0 / (p.frequency * tc)
    half = 0.5 * period_steps
    if period_steps < 2.0:
        raise ValueError(
            f"control_rate must be at least 2 control steps per excitation period ({2 * p.frequency:g} Hz), got {control_rate!r}"
        )
    if _whole(half) is not None:
        span_steps, bins, span, mode = half, int(round(half)), "half-period", "per-step-half-period"
    elif _whole(period_steps) is not None:
        span_steps, bins, span, mode = period_steps, int(round(period_steps)), "period", "per-step-period"
    else:
        common = None
        for q in range(1, 2 * MAX_COMMON_PERIODS + 1):
            common = _whole(q * half)
            if common is not None:
                break
        if common is not None and common <= s.max_knots:
            span_steps, bins, span, mode = float(common), common, "common-period", "per-step-common-period"
        else:
            span_steps, bins, span, mode = half, int(math.ceil(half - 1e-9)), "half-period", "phase-locked"
    cycles = s.measure_cycles
    for c in range(s.measure_cycles, s.measure_cycles + MAX_COMMON_PERIODS + 1):
        if _whole(c * period_steps) is not None:
            cycles = c
            break
    measure_steps = max(1, int(round(cycles * period_steps)))
    seq = None
    for q in range(1, 2 * MAX_COMMON_PERIODS + 1):
        seq = _whole(q * span_steps)
        if seq is not None:
            break
    return _Layout(
        params=p,
        n_sub=scenario.n_sub,
        control_period=tc,
        steps_per_period=period_steps,
        span_steps=span_steps,
        bins=bins,
        span=span,
        mode=mode,
        settle_steps=int(round(s.settle_time / tc)),
        measure_steps=measure_steps,
        measure_cycles=cycles,
        sequence_steps=seq if seq is not None else measure_steps,
    )


def _bin_index(lay: _Layout, n_steps: int, offset_steps: float) -> np.ndarray:
    """Bin of each control step ``j`` whose start lies ``j + offset_steps`` steps after the
    excitation's phase 0 (phase measured in control steps)."""
    pos = np.mod(np.arange(n_steps, dtype=np.float64) + offset_steps, lay.span_steps)
    b = np.floor(pos * (lay.bins / lay.span_steps)).astype(np.int64)
    return np.clip(b, 0, lay.bins - 1)


def bang_bang_table(lay: _Layout, on: float, duration: float, high: float, low: float) -> np.ndarray:
    """The bang-bang table: ``high`` in the bins whose centre lies in ``[on, on + duration)``
    control steps (mod the half-period) after the excitation's phase 0, ``low`` elsewhere."""
    centres = (np.arange(lay.bins) + 0.5) * (lay.span_steps / lay.bins)
    rel = np.mod(centres - on, lay.half_steps)
    return np.where(rel < duration, high, low)


# ---------------------------------------------------------------------------- evaluation
class _Evaluator:
    """Steady-state power of tables, many at once (one batched kernel call per chunk)."""

    def __init__(self, lay: _Layout) -> None:
        self.lay = lay
        self.p_row = lay.params.to_array()
        self.evaluations = 0
        self._index_cache: dict[float, np.ndarray] = {}
        self._memo: dict[tuple[bytes, int], float] = {}
        # The grid offsets are sampled from the whole control step at or before the excitation
        # phase given: a phase that is not a whole number of steps only moves the time origin,
        # so the sampled set of grid offsets (and the result) does not depend on it.
        w_tc = 2.0 * math.pi * lay.params.frequency * lay.control_period
        self.base_steps = float(math.floor(lay.params.phase / w_tc + 1e-9))

    def offsets(self, n: int) -> np.ndarray:
        return (np.arange(n) + 0.5) / n

    def _index(self, offset: float) -> np.ndarray:
        if offset not in self._index_cache:
            lay = self.lay
            base = self.base_steps
            self._index_cache[offset] = _bin_index(lay, lay.settle_steps + lay.measure_steps, base + offset)
        return self._index_cache[offset]

    def power(self, tables: np.ndarray, n_offsets: int, detail: bool = False) -> Any:
        """Mean power (W) over ``n_offsets`` grid offsets of each table row (commands, (n, M)).

        With ``detail``: also the (n, n_offsets) powers and the (n, n_offsets) halves-check."""
        tables = np.atleast_2d(np.asarray(tables, dtype=np.float64))
        if not detail:  # identical tables (e.g. compass moves that cross no bin centre) are scored once
            keys = [(t.tobytes(), n_offsets) for t in tables]
            todo = [i for i, k in enumerate(keys) if k not in self._memo]
            todo = list({keys[i]: i for i in todo}.values())
            if todo:
                fresh = self._power(tables[todo], n_offsets, False)
                for i, v in zip(todo, fresh, strict=True):
                    self._memo[keys[i]] = float(v)
            return np.array([self._memo[k] for k in keys])
        return self._power(tables, n_offsets, True)

    def _power(self, tables: np.ndarray, n_offsets: int, detail: bool) -> Any:
        n = tables.shape[0]
        offs = self.offsets(n_offsets)
        e1, e2 = self.run_rows(np.repeat(tables, n_offsets, axis=0), np.tile(offs, n))
        self.evaluations += n
        return self._reduce(e1, e2, n, n_offsets, detail)

    def run_rows(self, tables: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Contact energy (J) in the two halves of the measure window, row ``r`` running the
        table ``tables[r]`` at the grid offset ``offsets[r]`` (fraction of a step)."""
        lay = self.lay
        rows = tables.shape[0]
        pa = np.repeat(self.p_row[None, :], rows, axis=0)
        w_tc = 2.0 * math.pi * lay.params.frequency * lay.control_period
        pa[:, P_PHASE] = (self.base_steps + offsets) * w_tc
        total = lay.settle_steps + lay.measure_steps
        u_all = np.stack([tables[r, self._index(float(offsets[r]))] for r in range(rows)])
        states = np.empty((rows, N_STATE))
        for r in range(rows):
            states[r] = new_state(self.p_row, u0=float(u_all[r, 0]))
        half = lay.measure_steps // 2
        e1 = np.zeros(rows)
        e2 = np.zeros(rows)
        outs = np.empty((rows, min(CHUNK_STEPS, total), N_OUT))
        for start in range(0, total, CHUNK_STEPS):
            stop = min(start + CHUNK_STEPS, total)
            k = stop - start
            buf = outs[:, :k, :] if k < outs.shape[1] else outs
            advance_schedule_batch(pa, states, np.ascontiguousarray(u_all[:, start:stop]), lay.n_sub, buf)
            d = buf[:, :, O_D_FRIC]
            j = np.arange(start, stop) - lay.settle_steps
            e1 += d[:, (j >= 0) & (j < half)].sum(axis=1)
            e2 += d[:, j >= half].sum(axis=1)
        return e1, e2

    def _reduce(self, e1: np.ndarray, e2: np.ndarray, n: int, n_offsets: int, detail: bool) -> Any:
        lay = self.lay
        half = lay.measure_steps // 2
        t_meas = lay.measure_steps * lay.control_period
        p = ((e1 + e2) / t_meas).reshape(n, n_offsets)
        if not np.all(np.isfinite(p)):
            raise ValueError("a programme scored NaN or inf; the simulator is broken for this scenario")
        mean = p.mean(axis=1)
        if not detail:
            return mean
        t1 = half * lay.control_period
        t2 = t_meas - t1
        p1 = (e1 / t1).reshape(n, n_offsets) if half else p
        p2 = (e2 / t2).reshape(n, n_offsets)
        check = np.abs(p2 - p1) / np.maximum(np.abs(p), 1e-300)
        return mean, p, check


# ---------------------------------------------------------------------------- stages
def _structured(ev: _Evaluator, s: OptimumSettings) -> tuple[np.ndarray, dict[str, float], float]:
    """Grid over (on, duration) at the extreme levels, then a compass search over
    (on, duration, high, low). Returns the table, its parameters and its search power."""
    lay = ev.lay
    p = lay.params
    u_lo, u_hi = p.u_min, p.u_max
    h = lay.half_steps
    ons = np.arange(s.grid) * (h / s.grid)
    durs = (np.arange(1, s.grid + 1)) * (h / s.grid)  # the last = always high (a constant)
    cand = [(on, d, u_hi, u_lo) for on in ons for d in durs[:-1]] + [
        (0.0, h, u, u) for u in np.linspace(u_lo, u_hi, s.grid)
    ]
    tables = np.stack([bang_bang_table(lay, *c) for c in cand])
    scores = ev.power(tables, s.offsets)
    i = int(np.argmax(scores))
    x = np.array(cand[i], dtype=np.float64)
    best = float(scores[i])
    # compass search: steps in (on, duration) of a grid spacing, in levels a quarter range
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
        sc = ev.power(np.stack([bang_bang_table(lay, *t) for t in tr]), s.offsets)
        j = int(np.argmax(sc))
        if sc[j] > best:
            best = float(sc[j])
            x = tr[j]
        else:
            steps = steps * 0.5
            if np.all(steps < min_steps):
                break
    on, dur, hi, lo = (float(v) for v in x)
    on = on % h
    table = bang_bang_table(lay, on, dur, hi, lo)
    info = {"on_steps": on, "duration_steps": dur, "off_steps": (on + dur) % h, "command_high": hi, "command_low": lo}
    return table, info, best


def _interp_periodic(knots: np.ndarray, bins: int) -> np.ndarray:
    """Periodic piecewise-linear interpolation of (n, D) knot values onto ``bins`` bin centres."""
    d = knots.shape[1]
    x = (np.arange(bins) + 0.5) * (d / bins) - 0.5
    i0 = np.floor(x).astype(np.int64)
    t = x - i0
    return knots[:, i0 % d] * (1.0 - t) + knots[:, (i0 + 1) % d] * t


def _free(
    ev: _Evaluator, s: OptimumSettings, start_table: np.ndarray, base_table: np.ndarray, seed: int
) -> tuple[np.ndarray, float, int, str]:
    """CMA-ES over the table (or a knot correction of ``base_table``), from ``start_table``."""
    import cma

    lay = ev.lay
    p = lay.params
    span = p.u_max - p.u_min
    direct = lay.bins <= s.max_knots
    if direct:
        dim = lay.bins
        x0 = (start_table - p.u_min) / span
        lo, hi = 0.0, 1.0
        desc = f"free table of {lay.bins} bins (one command per bin)"

        def to_tables(x: np.ndarray) -> np.ndarray:
            return p.u_min + np.clip(x, 0.0, 1.0) * span
    else:
        dim = s.max_knots
        x0 = np.zeros(dim)
        lo, hi = -1.0, 1.0
        desc = f"bang-bang table of {lay.bins} bins plus a periodic piecewise-linear correction on {dim} knots"

        def to_tables(x: np.ndarray) -> np.ndarray:
            corr = _interp_periodic(np.clip(x, lo, hi), lay.bins) * span
            return np.clip(base_table[None, :] + corr, p.u_min, p.u_max)

    if s.cma_generations == 0:
        return start_table, -math.inf, 0, desc
    opts: dict[str, Any] = {
        "seed": seed + 1,
        "verbose": -9,
        "maxiter": s.cma_generations,
        "tolfun": 0.0,
        "tolx": 1e-6,
        "tolfunhist": 0.0,
        "tolstagnation": 10**9,
    }
    if s.cma_popsize:
        opts["popsize"] = s.cma_popsize
    es = cma.CMAEvolutionStrategy(np.asarray(x0, dtype=np.float64), s.cma_sigma, opts)
    best_x = np.asarray(x0, dtype=np.float64)
    best = -math.inf
    n_eval = 0
    penalty = 10.0 * max(power_bound(p.amplitude, p.damping) if p.damping > 0 else 1.0, 1e-3)
    first = True
    while not es.stop():
        xs = np.asarray(es.ask())
        if first:
            xs[0] = x0  # the start itself is scored (elitism from generation 0)
            first = False
        xs2 = np.atleast_2d(xs)
        tables = to_tables(xs2) if not direct else np.stack([to_tables(x) for x in xs2])
        sc = ev.power(tables, s.offsets)
        n_eval += len(xs2)
        out = np.sum((xs2 - np.clip(xs2, lo, hi)) ** 2, axis=1)
        es.tell(list(xs2), list(-sc + penalty * out))
        j = int(np.argmax(sc))
        if sc[j] > best:
            best = float(sc[j])
            best_x = np.clip(xs2[j], lo, hi)
    final = to_tables(best_x[None, :])[0] if not direct else to_tables(best_x)
    return final, best, n_eval, desc


def _adapt(ev: _Evaluator, s: OptimumSettings, table: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """The table re-tuned separately at each of ``adapt_offsets`` grid offsets: a greedy
    coordinate search (per offset and iteration, the best single-bin move of +-delta, all
    offsets and moves as rows of one kernel call; delta halves when no offset improves). Only
    the bins at the table's largest jumps (at most 32) move when it has more than 32 bins.
    Returns (offsets, per-offset tables, per-offset powers (W), programmes scored)."""
    lay = ev.lay
    p = lay.params
    n_off = s.adapt_offsets
    offs = ev.offsets(n_off)
    span = p.u_max - p.u_min
    tabs = np.repeat(table[None, :], n_off, axis=0)
    e1, e2 = ev.run_rows(tabs, offs)
    t_meas = lay.measure_steps * lay.control_period
    pw = (e1 + e2) / t_meas
    if lay.bins <= 32:
        free = np.arange(lay.bins)
    else:
        jump = np.abs(table - np.roll(table, 1)) + np.abs(table - np.roll(table, -1))
        free = np.sort(np.argsort(-jump, kind="stable")[:32])
    delta = 0.25 * span
    n_eval = n_off
    for _ in range(s.adapt_iterations):
        cand, owner = [], []
        for k in range(n_off):
            for b in free:
                for sgn in (1.0, -1.0):
                    t = tabs[k].copy()
                    t[b] = min(max(t[b] + sgn * delta, p.u_min), p.u_max)
                    if t[b] != tabs[k, b]:
                        cand.append(t)
                        owner.append(k)
        if not cand:
            break
        ct = np.stack(cand)
        ow = np.array(owner)
        e1, e2 = ev.run_rows(ct, offs[ow])
        cp = (e1 + e2) / t_meas
        n_eval += len(ct)
        improved = False
        for k in range(n_off):
            rows = np.flatnonzero(ow == k)
            j = rows[int(np.argmax(cp[rows]))]
            if cp[j] > pw[k]:
                pw[k] = cp[j]
                tabs[k] = ct[j]
                improved = True
        if not improved:
            delta *= 0.5
    return offs, tabs, pw, n_eval


# ---------------------------------------------------------------------------- entry point
def optimum_settings_key(settings: OptimumSettings, seed: int, start: str, fingerprint: str) -> dict[str, Any]:
    """The settings part of the cache key (with this module's fingerprint; the scenario and the
    simulator's source are in the key already)."""
    return {"settings": settings.as_dict(), "seed": int(seed), "start": start, "fingerprint": fingerprint}


def find_optimum(
    scenario: Scenario,
    *,
    cache: TuningCache | None = None,
    quick: bool = False,
    seed: int = 0,
    start: str = "bang-bang",
    settings: OptimumSettings | None = None,
) -> OptimumResult:
    """The best periodic normal-force programme of ``scenario`` (see the module docstring): its
    physics (SI units) at its control rate (Hz, how often the command may change). ``quick`` uses :data:`QUICK_SETTINGS` (unless ``settings`` is given);
    ``seed`` seeds CMA-ES; ``start`` is ``"bang-bang"`` (CMA-ES from the structured optimum) or
    ``"constant"`` (from the best constant command of the structured grid).

    Cached per scenario, settings and :func:`code_fingerprint` (``cache``: a
    :class:`~frictiongym.agents.cache.TuningCache`, default the process-wide one)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"find_optimum needs a Scenario, got {type(scenario).__name__}")
    if scenario.is_randomized:
        raise ValueError(f"{scenario.label} is randomized per episode: it has an optimum per draw (Scenario.draws)")
    params, control_rate = scenario.params, scenario.control_rate
    if start not in STARTS:
        raise ValueError(f"start must be one of {', '.join(STARTS)}, got {start!r}")
    if not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if not params.amplitude > 0:
        raise ValueError(f"amplitude must lie in (0, inf) N for an optimum, got {params.amplitude!r}")
    s = settings or (QUICK_SETTINGS if quick else OptimumSettings())
    lay = _layout(scenario, s)  # validates control_rate against the excitation period
    fp = code_fingerprint()
    key_settings = optimum_settings_key(s, int(seed), start, fp)

    def compute() -> dict[str, Any]:
        t0 = time.perf_counter()
        ev = _Evaluator(lay)
        bb_table, bb_info, _ = _structured(ev, s)
        n_struct = ev.evaluations
        if start == "bang-bang":
            start_table = bb_table
        else:
            consts = np.linspace(lay.params.u_min, lay.params.u_max, s.grid)
            sc = ev.power(np.repeat(consts[:, None], lay.bins, axis=1), s.offsets)
            start_table = np.full(lay.bins, consts[int(np.argmax(sc))])
        free_table, _, n_cma, desc = _free(ev, s, start_table, bb_table, int(seed))
        mean, per, check = ev.power(np.stack([bb_table, free_table]), s.final_offsets, detail=True)
        k = 1 if mean[1] > mean[0] else 0
        table = free_table if k else bb_table
        n_fixed = ev.evaluations
        if s.adapt_iterations:
            a_offs, a_tabs, a_pw, n_adapt = _adapt(ev, s, table)
        else:
            a_offs, a_tabs, a_pw, n_adapt = np.zeros(0), np.zeros((0, lay.bins)), np.array([float(mean[k])]), 0
        p = lay.params
        w_tc = 2.0 * math.pi * p.frequency * lay.control_period
        seq_idx = _bin_index(lay, lay.sequence_steps, ev.base_steps)
        bb = dict(bb_info)
        bb.update(
            on_rad=bb["on_steps"] * w_tc,
            off_rad=bb["off_steps"] * w_tc,
            normal_force_high=float(p.normal_force(bb["command_high"])),
            normal_force_low=float(p.normal_force(bb["command_low"])),
        )
        res = OptimumResult(
            power=float(mean[k]),
            power_offsets=[float(v) for v in per[k]],
            offsets_steps=[float(ev.base_steps + o) for o in ev.offsets(s.final_offsets)],
            offset_spread=float((per[k].max() - per[k].min()) / mean[k]) if mean[k] > 0 else 0.0,
            structured_power=float(mean[0]),
            power_bound=power_bound(p.amplitude, p.damping),
            table=[float(v) for v in table],
            table_normal_force=[float(max(p.normal_force(v), 0.0)) for v in table],
            span=lay.span,
            mode=lay.mode,
            bins=lay.bins,
            bin_width_rad=float(w_tc * lay.span_steps / lay.bins),
            bin_width_steps=float(lay.span_steps / lay.bins),
            steps_per_period=float(lay.steps_per_period),
            commands_per_step=[float(table[b]) for b in seq_idx],
            sequence_steps=lay.sequence_steps,
            bang_bang=bb,
            parameterization=desc,
            source="cma" if k else "bang-bang",
            control_rate=float(control_rate),
            n_sub=lay.n_sub,
            dt=float(p.dt),
            settle_time=lay.settle_steps * lay.control_period,
            settle_steps=lay.settle_steps,
            measure_time=lay.measure_steps * lay.control_period,
            measure_steps=lay.measure_steps,
            measure_cycles=lay.measure_cycles,
            settle_check=float(np.max(check[k])),
            evaluations=n_fixed,
            structured_evaluations=n_struct,
            cma_evaluations=n_cma,
            seed=int(seed),
            start=start,
            settings=s.as_dict(),
            fingerprint=fp,
            wall_time=time.perf_counter() - t0,
            power_adapted=float(np.mean(a_pw)),
            power_adapted_offsets=[float(v) for v in a_pw] if n_adapt else [],
            adapted_offsets_steps=[float(ev.base_steps + o) for o in a_offs],
            adapted_spread=float((a_pw.max() - a_pw.min()) / np.mean(a_pw)) if n_adapt else 0.0,
            adapted_tables=[[float(v) for v in t] for t in a_tabs],
            adapt_evaluations=n_adapt,
        )
        return res.as_dict()

    return OptimumResult(**cached("optimum", scenario, key_settings, compute, cache))


def describe_programme(result: OptimumResult, unit: str) -> str:
    """A compact one-line description: bang-bang phases and levels, and the table."""
    bb = result.bang_bang
    return (
        f"bang-bang: {bb['command_high']:.4g} {unit} from {bb['on_steps']:.2f} to {bb['off_steps']:.2f} control steps "
        f"after the excitation's phase 0 in every half-period ({math.degrees(bb['on_rad']):.1f}-"
        f"{math.degrees(bb['off_rad']):.1f} deg), {bb['command_low']:.4g} {unit} otherwise"
    )


class OptimalAgent(CommandAgent):
    """Plays its scenario's optimum programme (:func:`find_optimum`) from the observed phase.

    The command of a control step is the programme's entry for the excitation phase at the
    step's start (the observation's sin/cos entries): the bin of the phase within the table's
    span, or, for a table over several half-periods (``per-step-common-period``), the step of
    the programme whose phase is nearest. Evaluated like every agent, it shows what the ceiling
    of the ``/ optimum`` column is in the env itself."""

    name = "optimal"

    def __init__(self, scenario: Scenario, cache: TuningCache | None = None, quick: bool = False) -> None:
        require_tone(scenario, self.name, "its programme is periodic in the excitation's phase")
        super().__init__(scenario)
        self.result = find_optimum(scenario, cache=cache, quick=quick)
        r = self.result
        self._w_tc = 2.0 * math.pi * self.params.frequency / self.control_rate  # rad per control step
        self._table = np.asarray(r.table, dtype=np.float64)
        self._span_steps = r.bin_width_steps * r.bins
        if r.mode == "per-step-common-period":
            self._phases = np.mod(np.arange(r.sequence_steps) * self._w_tc, 2.0 * math.pi)
            self._sequence = np.asarray(r.commands_per_step, dtype=np.float64)
        self.spec = self.name

    def commands(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        phi = excitation_phase(obs)
        r = self.result
        if r.mode == "per-step-common-period":
            d = np.abs(np.angle(np.exp(1j * (phi[:, None] - self._phases[None, :]))))
            return self._sequence[np.argmin(d, axis=1)], state
        pos = np.mod(phi / self._w_tc, self._span_steps)
        b = np.clip(np.floor(pos * (r.bins / self._span_steps)).astype(np.int64), 0, r.bins - 1)
        return self._table[b], state

    def describe(self) -> dict[str, Any]:
        r = self.result
        return {**super().describe(), "optimum_power": r.power, "mode": r.mode, "bins": r.bins, "table": list(r.table)}


__all__ = [
    "OptimalAgent",
    "OptimumResult",
    "OptimumSettings",
    "QUICK_SETTINGS",
    "STARTS",
    "bang_bang_table",
    "code_fingerprint",
    "describe_programme",
    "find_optimum",
    "optimum_settings_key",
]
