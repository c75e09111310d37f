"""Agents x scenarios x seeds: the evaluation benchmark, the API behind ``frictiongym eval``.

Every agent, a baseline or a trained model, is rolled out the same way: through the
registered Gymnasium env's native vector env (``gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")``), one copy per (seed, episode), from rest, for
``episode_duration`` seconds (the scenario's own for a time-indexed excitation:
:func:`evaluation_duration`; evaluation never rewrites a scenario), with the first
``transient`` seconds not measured (:func:`frictiongym.envs.rollout.run_episodes`). Defaults: 0.5 s episodes, 0.1 s transient
(at 80 Hz the start-up transient is over after 0.1 s to better than 0.1 % of the power, see
:class:`~frictiongym.agents.tuning.TuningSetup`), so 0.4 s = 32 periods are measured.

Per agent and scenario: the mean **score** (the window's contact dissipation less any drop of
stored energy across it, :func:`~frictiongym.envs.rollout.window_score`; the raw dissipated
power ``p_dis`` beside it) with its 95 % Student-t interval over the episodes (:mod:`frictiongym.eval.statistics`), its ratio to the analytic
constant optimum (Eq. 16) and to the best constant on the simulator
(:func:`~frictiongym.agents.best_constant.find_best_constant`), x_rms, the friction-force rms
and the mean normal force (a/F = F_N / F_N,stick, the abscissa of the paper's Fig. 13).

Parallelism: the copies of one (agent, scenario) run in one vector env whose every control
step is one ``prange`` call of the jitted kernel, so one process already keeps all cores busy
while the agent (numpy or torch) works on the whole batch at once. ``workers > 1`` spreads
whole scenarios over processes (each then uses its share of the cores), which only pays when
several scenarios need their baselines tuned.

Episode seeds: copy (seed s, episode e) is reset with ``episode_seed(s, e)``, a hash of the pair
(:class:`numpy.random.SeedSequence`), distinct from the seeds 0, 1, ... the tuning uses, so the
tuned baselines are scored on episodes they were not tuned on.

Excitations other than the single tone (sum of tones, band-limited and Ornstein-Uhlenbeck
noise, sweeps, transients, records; :mod:`frictiongym.envs.excitation`) have no steady state,
no analytic optimum and no periodic optimum. Their references are computed on the
evaluation's own realizations (the same episode seeds, durations and unmeasured start: common
random numbers, :func:`realization_setup_of`; an event, the ``transient`` family, is measured
from t = 0, :func:`unmeasured_start`), and are therefore **in-sample**, the best found on these
realizations (:func:`scenario_reference`):

* ``best_constant``: the constant command with the largest mean measured dissipation over the
  episodes (:func:`~frictiongym.agents.best_constant.find_best_constant_over_realizations`);
* ``best_classical``: every classical law that fits such an excitation (switching, modulated,
  lyapunov, clipped-optimal, clipped-optimal-lugre) tuned on the same episodes, and the best;
* ``clairvoyant``: a receding-horizon planner that knows each episode's coming force
  (:mod:`frictiongym.agents.clairvoyant`): a best found, a lower bound on the clairvoyant optimum.

The classical laws evaluated as agents in such a scenario are tuned on these episodes too (their
score is then their tuning score); the agents built from the tone (``analytic``, ``open-loop``,
``optimal``) do not fit and are skipped with a note.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import product
from typing import Any

import numpy as np

from ..agents.adapters import as_agent, is_factory
from ..agents.base import Agent, AgentDoesNotFit
from ..agents.best_constant import QUICK_SWEEP, find_best_constant, find_best_constant_over_realizations
from ..agents.best_constant import SWEEP_LEVELS as BEST_CONSTANT_LEVELS
from ..agents.best_constant import SWEEP_POINTS as BEST_CONSTANT_POINTS
from ..agents.cache import TuningCache
from ..agents.registry import TUNABLE, make_agent, parse_spec
from ..agents.tuning import QUICK_SETUP, TuningSetup, realization_setup
from ..envs.core.analytic import analytic_optimum, sticking_normal_force
from ..envs.core.certificates import passive_ceiling
from ..envs.core.params import DamperParams
from ..envs.core.steady_state import steady_state_batch
from ..envs.make import make_vec
from ..envs.rollout import RolloutResult, episode_steps, run_episodes
from ..envs.scenario import Scenario
from .defaults import (
    DEFAULT_AGENTS,
    DEFAULT_DRAWS,
    DEFAULT_ENV_IDS,
    DEFAULT_EPISODE_DURATION,
    DEFAULT_EPISODES,
    DEFAULT_SEEDS,
    DEFAULT_TRANSIENT,
)
from .statistics import CONFIDENCE, MeanCI, mean_ci

#: Points of the constant-command sweep drawn in the Fig. 13 plot.
SWEEP_POINTS = 17

#: An agent spec, an Agent, a factory ``scenario -> agent`` (a class, or a callable whose first
#: parameter is named ``scenario``), an SB3 model or object with ``predict``, or a law ``obs -> action``.
AgentLike = str | Agent | Callable[..., Any]


def _mean_ci_text(m: MeanCI) -> str:
    return f"{m.mean:.4g}" + ("" if m.half_width is None else f" +- {m.half_width:.2g}")


def episode_seed(seed: int, episode: int) -> int:
    """The reset seed of episode ``episode`` of seed ``seed`` (a 32-bit hash of the pair)."""
    return int(np.random.SeedSequence([int(seed), int(episode)]).generate_state(1)[0])


def episode_seeds(settings: EvalSettings) -> list[int]:
    """The reset seed of every evaluated episode, in the order of the results."""
    return [episode_seed(sd, e) for sd in settings.seeds for e in range(settings.episodes)]


@dataclass(frozen=True)
class EvalSettings:
    """How each agent is evaluated (durations in s)."""

    seeds: tuple[int, ...] = DEFAULT_SEEDS
    episodes: int = DEFAULT_EPISODES
    episode_duration: float = DEFAULT_EPISODE_DURATION
    transient: float = DEFAULT_TRANSIENT
    confidence: float = CONFIDENCE
    deterministic: bool = True
    quick: bool = False  # cheap tuning of the baselines (tests, smoke runs)
    device: str = "cpu"  # torch device of SB3 models
    draws: int = DEFAULT_DRAWS  # fixed draws that stand for a randomized scenario
    draw_seed: int = 0  # seed of those draws
    optimum: bool = False  # also the best known programme per scenario (find_best_known) and "/ best known"
    clairvoyant: bool = True  # the clairvoyant reference of scenarios other than the single tone

    def __post_init__(self) -> None:
        if not self.seeds or len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"seeds must be a non-empty list of distinct integers, got {list(self.seeds)!r}")
        if not (isinstance(self.episodes, int) and self.episodes >= 1):
            raise ValueError(f"episodes must be an integer >= 1, got {self.episodes!r}")
        episode_steps(self.episode_duration, self.transient, 1e6)  # validates both durations
        if not 0.0 < self.confidence < 1.0:
            raise ValueError(f"confidence must lie in (0, 1), got {self.confidence!r}")
        if isinstance(self.draws, bool) or not isinstance(self.draws, int) or self.draws < 1:
            raise ValueError(f"draws must be an integer >= 1, got {self.draws!r}")

    @property
    def n_episodes(self) -> int:
        return len(self.seeds) * self.episodes

    def as_dict(self) -> dict[str, Any]:
        return {
            "seeds": list(self.seeds),
            "episodes": self.episodes,
            "episode_duration_s": self.episode_duration,
            "transient_s": self.transient,
            "confidence": self.confidence,
            "deterministic": self.deterministic,
            "quick": self.quick,
            "draws": self.draws,
            "draw_seed": self.draw_seed,
            "optimum": self.optimum,
            "clairvoyant": self.clairvoyant,
        }


def unmeasured_start(settings: EvalSettings, scenario: Scenario) -> float:
    """The start of each episode that is not measured (s): ``settings.transient`` (the settling
    of a steady state), except for an *event*, the ``transient`` excitation family (a pulse or
    a burst, then free decay), which is measured whole from t = 0: its energy arrives in the
    first tens of ms, and a settle window would measure only the tail of the decay, so a policy
    that damps the event fast would score nothing (in the first broadband run, PPO dissipated
    the 4 ms pulse before 0.1 s and scored 0 W in a window from 0.1 s)."""
    return 0.0 if scenario.is_event else settings.transient


def evaluation_duration(settings: EvalSettings, scenario: Scenario) -> float:
    """The length (s) of the evaluated episodes of ``scenario``: ``settings.episode_duration``
    for a stationary excitation (:attr:`~frictiongym.envs.scenario.Scenario.is_stationary`; a
    longer window only averages more of the same experiment), the scenario's own
    ``episode_duration`` for a time-indexed one (a sweep, a transient, a record), so that the
    evaluation runs the experiment the scenario describes and trains on, never another one."""
    return settings.episode_duration if scenario.is_stationary else scenario.episode_duration


def realization_setup_of(settings: EvalSettings, scenario: Scenario) -> TuningSetup:
    """The tuning setup that scores candidates on exactly the evaluation's episodes of
    ``scenario`` (seeds, duration, unmeasured start: :func:`unmeasured_start`), with the grids
    of the (quick) tuning."""
    grid = QUICK_SETUP if settings.quick else TuningSetup()
    return realization_setup(
        episode_seeds(settings),
        evaluation_duration(settings, scenario),
        unmeasured_start(settings, scenario),
        grid.grid,
        grid.levels,
    )


def _or_none(values: Iterable[float] | None) -> list[float | None]:
    """The values, or ``[None]`` (the scenario's own value) when there are none."""
    return list(values) if values else [None]


def make_scenarios(
    env_ids: Iterable[str] = DEFAULT_ENV_IDS,
    frequencies: Iterable[float] | None = None,
    amplitudes: Iterable[float] | None = None,
    preloads: Iterable[float] | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
) -> list[Scenario]:
    """The product env ids x frequencies (Hz) x amplitudes (N) x preloads (N) as scenarios."""
    bases = [Scenario.from_env_id(env_id, **dict(env_kwargs or {})) for env_id in env_ids]
    return grid_scenarios(bases, frequencies, amplitudes, preloads)


def grid_scenarios(
    bases: Iterable[Scenario],
    frequencies: Iterable[float] | None = None,
    amplitudes: Iterable[float] | None = None,
    preloads: Iterable[float] | None = None,
) -> list[Scenario]:
    """The product ``bases`` x frequencies (Hz) x amplitudes (N) x preloads (N): each base with
    those DamperParams fields merged into its ``params`` (:meth:`Scenario.replace`, the one
    scenario builder); the one grid of :func:`make_scenarios` and ``frictiongym eval --frequency``."""
    out = []
    for base, f, a, pre in product(list(bases), _or_none(frequencies), _or_none(amplitudes), _or_none(preloads)):
        params = {k: float(v) for k, v in (("frequency", f), ("amplitude", a), ("preload", pre)) if v is not None}
        out.append(base.replace(params=params) if params else base)
    return out


def expand_draws(scenarios: Sequence[Scenario], draws: int, seed: int = 0) -> list[tuple[str, Scenario]]:
    """``(group, scenario)`` pairs: a fixed scenario stands for itself, a randomized one for
    ``draws`` fixed scenarios drawn with ``seed`` (each gets its own references)."""
    out: list[tuple[str, Scenario]] = []
    for sc in scenarios:
        if not isinstance(sc, Scenario):
            raise TypeError(f"scenarios must be frictiongym Scenario objects, got {type(sc).__name__}")
        out += [(sc.label, d) for d in sc.draws(draws, seed)]
    return out


@dataclass
class AgentResult:
    """One agent in one scenario (SI units; intervals over the episodes)."""

    agent: str
    kind: str
    description: dict[str, Any]
    seeds: list[int]
    episode_index: list[int]
    p_dis: np.ndarray  # W, per episode: the contact dissipation over the measured window
    p_inj: np.ndarray
    x_rms: np.ndarray  # m
    f_fric_rms: np.ndarray  # N
    f_n_mean: np.ndarray  # N
    saturated_fraction: np.ndarray
    power: MeanCI
    ratio_analytic: MeanCI | None  # None where there is no analytic optimum (not a single tone)
    ratio_best_constant: MeanCI
    a_over_f: float  # mean normal force / F_N,stick (NaN without the single tone: no F_N,stick)
    setup_time: float  # s building (tuning) the agent
    eval_time: float  # s of rollouts
    trace: dict[str, np.ndarray]
    warning: str | None = None
    ratio_optimum: MeanCI | None = None  # / the best known programme (EvalSettings.optimum); the name is kept
    #: / the proved bound F^2/(8c) (single tone; any device, any friction model): at most 1 up to the interval
    ratio_bound: MeanCI | None = None
    ratio_best_classical: MeanCI | None = None  # non-tone scenarios: / the best tuned classical law
    ratio_clairvoyant: MeanCI | None = None  # non-tone scenarios: / the clairvoyant reference
    #: the traced episode at substep resolution (for the figures; see frictiongym.envs.core.trace)
    substeps: dict[str, np.ndarray] = field(default_factory=dict)
    #: W, per episode: the measured score (``p_dis`` less any drop of stored energy over the
    #: window, :func:`~frictiongym.envs.rollout.window_score`); ``power`` is its mean and interval
    score: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: J, per episode: the stored energy the window took out of storage (charged in ``score``)
    stored_energy_drop: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __repr__(self) -> str:  # short: the per-episode arrays and traces are in the fields
        return (
            f"AgentResult(agent={self.agent!r}, score={_mean_ci_text(self.power)} W, "
            f"ratio_best_constant={_mean_ci_text(self.ratio_best_constant)}, episodes={len(self.p_dis)})"
        )

    def summary(self) -> dict[str, Any]:
        return {
            "agent": self.agent,
            "kind": self.kind,
            "score_w": self.power.as_dict(),
            "p_dis_w": float(self.p_dis.mean()),
            "stored_energy_drop_j": float(self.stored_energy_drop.mean()) if self.stored_energy_drop.size else 0.0,
            "ratio_analytic": None if self.ratio_analytic is None else self.ratio_analytic.as_dict(),
            "ratio_best_constant": self.ratio_best_constant.as_dict(),
            "ratio_best_known": None if self.ratio_optimum is None else self.ratio_optimum.as_dict(),
            "ratio_optimum": None if self.ratio_optimum is None else self.ratio_optimum.as_dict(),  # 0.2 name
            "ratio_bound": None if self.ratio_bound is None else self.ratio_bound.as_dict(),
            "ratio_best_classical": None if self.ratio_best_classical is None else self.ratio_best_classical.as_dict(),
            "ratio_clairvoyant": None if self.ratio_clairvoyant is None else self.ratio_clairvoyant.as_dict(),
            "x_rms_m": float(self.x_rms.mean()),
            "f_fric_rms_n": float(self.f_fric_rms.mean()),
            "f_n_mean_n": float(self.f_n_mean.mean()),
            "a_over_f": self.a_over_f if math.isfinite(self.a_over_f) else None,
            "p_inj_w": float(self.p_inj.mean()),
            "saturated_fraction": float(self.saturated_fraction.mean()),
            "setup_time_s": self.setup_time,
            "eval_time_s": self.eval_time,
            "warning": self.warning,
            "description": _jsonable(self.description),
        }


@dataclass
class ScenarioResult:
    """The reference figures of one scenario and the results of every agent in it."""

    scenario: Scenario
    group: str  # the scenario as asked for (a randomized one's label for each of its draws)
    analytic: dict[str, Any]  # AnalyticOptimum fields ({} where there is none: not a single tone)
    best_constant: dict[str, Any]  # BestConstant fields (RealizationBestConstant for other excitations)
    sweep: dict[str, list[float]]  # constant-command steady states (Fig. 13); means over the episodes otherwise
    agents: list[AgentResult] = field(default_factory=list)
    optimum: dict[str, Any] | None = None  # OptimumResult fields (EvalSettings.optimum)
    skipped: list[dict[str, str]] = field(default_factory=list)  # agents that do not fit this scenario
    #: non-tone scenarios: the best classical law tuned on the evaluation realizations, and every law's figure
    best_classical: dict[str, Any] | None = None
    #: non-tone scenarios: the clairvoyant reference (ClairvoyantResult fields, without the plans)
    clairvoyant: dict[str, Any] | None = None

    def __repr__(self) -> str:  # short: the traces and the sweep are in the fields
        return (
            f"ScenarioResult(label={self.label!r}, best_constant={float(self.best_constant['power']):.3f} W, "
            f"agents={[a.agent for a in self.agents]!r})"
        )

    @property
    def is_tone(self) -> bool:
        return self.scenario.is_tone

    @property
    def label(self) -> str:
        return self.scenario.label

    @property
    def params(self) -> DamperParams:
        return self.scenario.params

    @property
    def control_rate(self) -> float:
        return self.scenario.control_rate

    @property
    def sticking_normal_force(self) -> float:
        return sticking_normal_force(self.params.amplitude, self.params.mu_c)

    def reference(self) -> dict[str, Any]:
        import dataclasses

        return {
            "label": self.label,
            "group": self.group,
            "scenario": _jsonable(self.scenario.to_dict()),
            "params": _jsonable(dataclasses.asdict(self.params)),
            "control_rate_hz": self.control_rate,
            "sticking_normal_force_n": self.sticking_normal_force,
            "analytic_optimum": _jsonable(self.analytic),
            "best_constant": _jsonable(self.best_constant),
            "constant_sweep": self.sweep,
            "best_known": None if self.optimum is None else _jsonable(self.optimum),
            "optimum": None if self.optimum is None else _jsonable(self.optimum),  # its name before 0.3
            "best_classical": None if self.best_classical is None else _jsonable(self.best_classical),
            "clairvoyant": None if self.clairvoyant is None else _jsonable(self.clairvoyant),
            "skipped_agents": list(self.skipped),
        }


@dataclass
class EvalResult:
    settings: EvalSettings
    scenarios: list[ScenarioResult]
    wall_time: float
    #: the suite statistics once computed (frictiongym.eval.aggregate.Aggregate rows)
    aggregates: list[Any] | None = None

    def __repr__(self) -> str:  # short: each scenario's results are in ``scenarios``
        agents: list[str] = []
        for sc in self.scenarios:
            agents += [a.agent for a in sc.agents if a.agent not in agents]
        return (
            f"EvalResult(scenarios={[sc.label for sc in self.scenarios]!r}, agents={agents!r}, "
            f"episodes_per_agent={self.settings.n_episodes}, wall_time={self.wall_time:.1f} s)"
        )

    def as_dict(self) -> dict[str, Any]:
        return {
            "settings": self.settings.as_dict(),
            "wall_time_s": self.wall_time,
            "scenarios": [{**s.reference(), "agents": [a.summary() for a in s.agents]} for s in self.scenarios],
        }


def _jsonable(obj: Any) -> Any:
    """Plain JSON types; non-finite floats become None."""
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if obj is None or isinstance(obj, str):
        return obj
    return str(obj)


# ---------------------------------------------------------------------------- evaluation
def evaluate_agent(
    agent: Agent,
    scenario: Scenario,
    settings: EvalSettings | None = None,
    reference_power: tuple[float | None, ...] | None = None,
    references: Mapping[str, float] | None = None,
) -> AgentResult:
    """Roll ``agent`` out in ``scenario`` (one vector-env copy per seed and episode) and measure.

    ``reference_power`` = (analytic optimum, best constant[, best known programme]) in W for the
    ratios; the first two computed from the scenario if not given (the analytic optimum is
    ``None`` for an excitation other than the single tone: no ratio). ``references``: further
    references by name, ``best_classical`` and ``clairvoyant`` (W), for their ratios."""
    s = settings or EvalSettings()
    if scenario.is_randomized:
        raise ValueError(
            f"{scenario.label} is randomized per episode, so no reference fits all its episodes; "
            "evaluate its draws (Scenario.draws, or evaluate(), which expands them)"
        )
    params = scenario.params
    if reference_power is None:
        reference_power = _default_reference_power(scenario, s)
    r, eval_time = _roll_out(agent, scenario, s)
    power = mean_ci(r.score, s.confidence)
    p_an, p_best = reference_power[0], reference_power[1]
    p_opt = reference_power[2] if len(reference_power) > 2 else None
    if p_best is None:
        raise ValueError("reference_power needs the best constant's power (W) as its second entry")
    extra = dict(references or {})
    unknown = set(extra) - {"best_classical", "clairvoyant"}
    if unknown:
        raise ValueError(f"references must be among best_classical, clairvoyant; got {sorted(unknown)}")
    stick = sticking_normal_force(params.amplitude, params.mu_c)
    return AgentResult(
        agent=agent.spec,
        kind=agent.name,
        description=agent.describe(),
        seeds=[sd for sd in s.seeds for _ in range(s.episodes)],
        episode_index=[e for _ in s.seeds for e in range(s.episodes)],
        p_dis=r.p_dis,
        p_inj=r.p_inj,
        x_rms=r.x_rms,
        f_fric_rms=r.f_fric_rms,
        f_n_mean=r.f_n_mean,
        saturated_fraction=r.saturated_fraction,
        power=power,
        ratio_analytic=None if p_an is None else power.scaled(1.0 / p_an),
        ratio_best_constant=power.scaled(1.0 / p_best),
        ratio_optimum=None if p_opt is None else power.scaled(1.0 / p_opt),
        ratio_bound=power.scaled(1.0 / passive_ceiling(params)) if scenario.is_tone and params.damping > 0 else None,
        ratio_best_classical=_ratio(power, extra.get("best_classical")),
        ratio_clairvoyant=_ratio(power, extra.get("clairvoyant")),
        # a/F needs the tone's sticking force; NaN (None in the JSON) for the other excitations
        a_over_f=float(r.f_n_mean.mean() / stick) if stick > 0 else math.nan,
        setup_time=0.0,
        eval_time=eval_time,
        trace=r.trace,
        substeps=r.substeps,
        warning=agent.warning,
        score=r.score,
        stored_energy_drop=r.stored_energy_drop,
    )


def _default_reference_power(scenario: Scenario, s: EvalSettings) -> tuple[float | None, float]:
    """(analytic optimum, best constant) in W: the tone's, or for another excitation no analytic
    optimum and the best constant over the evaluation's realizations."""
    if scenario.is_tone:
        return (analytic_optimum(scenario.params).power, find_best_constant(scenario).power)
    points, levels = _sweep(s)
    best = find_best_constant_over_realizations(scenario, realization_setup_of(s, scenario), points, levels)
    return (None, best.power)


def _roll_out(agent: Agent, scenario: Scenario, s: EvalSettings) -> tuple[RolloutResult, float]:
    """The episodes of ``agent`` (one vector-env copy per seed and episode, trace of the first)
    and their wall time (s)."""
    duration = evaluation_duration(s, scenario)
    steps, skip = episode_steps(duration, unmeasured_start(s, scenario), scenario.control_rate)
    seeds = episode_seeds(s)
    venv = make_vec(scenario_seen_by(agent, scenario, duration), len(seeds))
    t0 = time.perf_counter()
    try:
        r = run_episodes(
            venv,
            lambda o, st, e: agent.predict(o, st, e, deterministic=s.deterministic),
            steps,
            skip,
            seeds,
            trace_rows=[0],
        )
    finally:
        venv.close()
    return r, time.perf_counter() - t0


def scenario_seen_by(agent: Agent, scenario: Scenario, duration: float) -> Scenario:
    """``scenario`` with episodes of ``duration`` s and the observation ``agent`` was trained on
    (a trained model's options, e.g. ``obs_frequency``): the physics unchanged."""
    observe = getattr(agent, "observation_options", None)
    obs_kw = observe() if callable(observe) else {}
    if not obs_kw and duration == scenario.episode_duration:
        return scenario
    return scenario.replace(episode_duration=duration, **obs_kw)


def _ratio(power: MeanCI, reference: float | None) -> MeanCI | None:
    return None if reference is None or not reference > 0 else power.scaled(1.0 / reference)


def _sweep(settings: EvalSettings) -> tuple[int, int]:
    """(points, levels) of the best-constant search."""
    return (
        (QUICK_SWEEP["points"], QUICK_SWEEP["levels"])
        if settings.quick
        else (BEST_CONSTANT_POINTS, BEST_CONSTANT_LEVELS)
    )


def scenario_reference(
    scenario: Scenario,
    quick: bool = False,
    cache: TuningCache | None = None,
    group: str | None = None,
    with_optimum: bool = False,
    settings: EvalSettings | None = None,
) -> ScenarioResult:
    """The scenario's analytic optimum, best constant and constant sweep (no agents yet), and
    with ``with_optimum`` its best known programme (:func:`~frictiongym.agents.optimum.find_best_known`).

    An excitation other than the single tone gets the references over the realizations of
    ``settings`` (default ``EvalSettings(quick=quick)``; see the module docstring): best
    constant, best classical law and (``settings.clairvoyant``) the clairvoyant reference, all
    in-sample; it has no analytic optimum and no periodic optimum (``with_optimum`` is ignored)."""
    import dataclasses

    params = scenario.params
    if not scenario.is_tone:
        return broadband_reference(scenario, settings or EvalSettings(quick=quick), cache, group)
    if not params.amplitude > 0:
        raise ValueError(f"scenario {scenario.label}: amplitude must lie in (0, inf) N to evaluate dissipation")
    best = find_best_constant(scenario, cache=cache, **(QUICK_SWEEP if quick else {}))
    n = 9 if quick else SWEEP_POINTS
    commands = np.linspace(params.u_min, params.u_max, n)
    ss = steady_state_batch(params, commands)
    stick = sticking_normal_force(params.amplitude, params.mu_c)
    sweep = {
        "command": commands.tolist(),
        "normal_force_n": [x.normal_force_mean for x in ss],
        "a_over_f": [x.normal_force_mean / stick for x in ss],
        "p_dis_w": [x.p_dis for x in ss],
        "x_rms_m": [x.x_rms for x in ss],
        "f_fric_rms_n": [x.friction_force_rms for x in ss],
    }
    optimum = None
    if with_optimum:
        from ..agents.optimum import find_best_known

        optimum = find_best_known(scenario, cache=cache, quick=quick).as_dict()
    return ScenarioResult(
        scenario=scenario,
        group=group or scenario.label,
        analytic=dataclasses.asdict(analytic_optimum(params)),
        best_constant=best.as_dict(),
        sweep=sweep,
        optimum=optimum,
    )


def broadband_reference(
    scenario: Scenario,
    settings: EvalSettings,
    cache: TuningCache | None = None,
    group: str | None = None,
) -> ScenarioResult:
    """The references of a scenario driven by anything but the single tone, over the
    evaluation's realizations (in-sample, see the module docstring): the best constant, every
    classical law that fits (tuned; those that need the tone are listed with the reason) and
    the best of them, and with ``settings.clairvoyant`` the clairvoyant reference."""
    from ..agents.clairvoyant import DEFAULT_CLAIRVOYANT, QUICK_CLAIRVOYANT, clairvoyant_reference

    if scenario.is_randomized:
        raise ValueError(f"{scenario.label} is randomized per episode: take its draws (Scenario.draws)")
    setup = realization_setup_of(settings, scenario)
    points, levels = _sweep(settings)
    best = find_best_constant_over_realizations(scenario, setup, points, levels, cache)
    params = scenario.params
    sweep = {
        "command": list(best.sweep_command),
        "normal_force_n": [float(params.normal_force(u)) for u in best.sweep_command],
        "p_dis_w": list(best.sweep_power),
    }
    laws: dict[str, Any] = {}
    for name, cls in TUNABLE.items():
        try:
            tuned = cls.tuned_gains(scenario, setup, cache)
        except AgentDoesNotFit as exc:
            laws[name] = {"fits": False, "reason": str(exc)}
            continue
        laws[name] = {"fits": True, **tuned}
    fitting = {k: v for k, v in laws.items() if v["fits"]}
    classical: dict[str, Any] | None = None
    if fitting:
        law = max(fitting, key=lambda k: float(fitting[k]["power"]))
        classical = {
            "law": law,
            "power": float(fitting[law]["power"]),
            "gains": {g: fitting[law][g] for g in TUNABLE[law].gain_names},
            "laws": laws,
            "in_sample": True,
            "note": "best classical law, each tuned on the evaluation realizations (in-sample)",
        }
    clairvoyant = None
    if settings.clairvoyant:
        plan = QUICK_CLAIRVOYANT if settings.quick else DEFAULT_CLAIRVOYANT
        clairvoyant = clairvoyant_reference(
            scenario, setup, best.command, plan["block"], plan["levels"], plan["passes"], cache
        ).as_dict()
        del clairvoyant["plans"]
    return ScenarioResult(
        scenario=scenario,
        group=group or scenario.label,
        analytic={},
        best_constant=best.as_dict(),
        sweep=sweep,
        best_classical=classical,
        clairvoyant=clairvoyant,
    )


def build_agent(agent: AgentLike, scenario: Scenario, settings: EvalSettings, cache: TuningCache | None) -> Agent:
    """An agent for the scenario: a spec is built (and tuned) for it, a factory called, an
    :class:`Agent` instance used as it is. For an excitation other than the single tone a
    baseline is tuned on the evaluation's own episodes (:func:`realization_setup_of`)."""
    if isinstance(agent, Agent):
        check = getattr(agent, "check_scenario", None)
        if callable(check):
            check(scenario)
        return agent
    if isinstance(agent, str):
        setup = None if scenario.is_tone else realization_setup_of(settings, scenario)
        return make_agent(agent, scenario, cache=cache, quick=settings.quick, device=settings.device, setup=setup)
    check = getattr(agent, "check_scenario", None)
    if callable(check):  # an agent object of a trained model: does it fit this scenario?
        check(scenario)
    if is_factory(agent):
        return as_agent(agent(scenario))
    # a controller of the user's: an SB3 model, an object with predict, or an obs -> action law
    return as_agent(agent)


def evaluate_scenario(
    agents: Sequence[AgentLike],
    scenario: Scenario,
    settings: EvalSettings | None = None,
    cache: TuningCache | None = None,
    progress: Callable[[str], None] | None = None,
    group: str | None = None,
    skip_unfit: bool = False,
) -> ScenarioResult:
    """Every agent in one (fixed) scenario; ``progress(label)`` is called after each agent.
    ``skip_unfit``: an agent that cannot act here (:class:`AgentDoesNotFit`) is left out with a
    note in ``skipped`` instead of failing the evaluation."""
    s = settings or EvalSettings()
    result = scenario_reference(scenario, s.quick, cache, group, with_optimum=s.optimum, settings=s)
    p_an = float(result.analytic["power"]) if result.analytic else None
    refs: tuple[float | None, ...] = (p_an, float(result.best_constant["power"]))
    if result.optimum is not None:
        refs += (float(result.optimum["power"]),)
    extra: dict[str, float] = {}
    if result.best_classical is not None:
        extra["best_classical"] = float(result.best_classical["power"])
    if result.clairvoyant is not None:
        extra["clairvoyant"] = float(result.clairvoyant["power"])
    for a in agents:
        t0 = time.perf_counter()
        try:
            agent = build_agent(a, scenario, s, cache)
        except AgentDoesNotFit as exc:
            if not skip_unfit:
                raise
            result.skipped.append(
                {"agent": a if isinstance(a, str) else str(getattr(a, "spec", type(a).__name__)), "reason": str(exc)}
            )
            if progress is not None:
                progress(f"{result.label} skipped")
            continue
        setup = time.perf_counter() - t0
        res = evaluate_agent(agent, scenario, s, refs, extra)
        res.setup_time = setup
        res.agent = _unique_label(res.agent, [r.agent for r in result.agents])
        result.agents.append(res)
        if progress is not None:
            progress(f"{result.label} {res.agent}")
    return result


def _unique_label(label: str, taken: list[str]) -> str:
    """``label``, or ``label (2)``, ``label (3)`` ... where an earlier agent has it (two
    unnamed lambdas): every row, legend entry and CSV line names one agent."""
    if label not in taken:
        return label
    k = 2
    while f"{label} ({k})" in taken:
        k += 1
    return f"{label} ({k})"


def _scenario_job(
    agents: list[str], group: str, scenario: Scenario, settings: EvalSettings, cache_dir: str | None, threads: int
) -> ScenarioResult:
    """Worker-process entry: one scenario with its share of the cores."""
    import numba

    numba_config: Any = numba.config  # its settings are module attributes set from the environment
    numba.set_num_threads(max(1, min(threads, numba_config.NUMBA_NUM_THREADS)))
    cache = TuningCache(cache_dir) if cache_dir else TuningCache()
    return evaluate_scenario(agents, scenario, settings, cache, group=group, skip_unfit=True)


def evaluate(
    agents: Sequence[AgentLike] = DEFAULT_AGENTS,
    scenarios: Sequence[Scenario] | None = None,
    settings: EvalSettings | None = None,
    cache: TuningCache | None = None,
    progress: bool = False,
    workers: int = 1,
) -> EvalResult:
    """Evaluate ``agents`` (specs such as ``"switching"`` or ``"ppo:runs/x"``, Agent instances,
    or factories ``scenario -> Agent``) in every scenario (default: the ideal and the paper
    preset at 80 Hz). A randomized scenario is evaluated on ``settings.draws`` fixed draws, each
    with its own references (:func:`expand_draws`). ``progress`` shows a tqdm bar on stderr;
    ``workers`` > 1 runs scenarios in that many processes (specs only)."""
    s = settings or EvalSettings()
    scen = expand_draws(list(scenarios) if scenarios is not None else make_scenarios(), s.draws, s.draw_seed)
    if not scen:
        raise ValueError("evaluate needs at least one scenario")
    if not agents:
        raise ValueError("evaluate needs at least one agent")
    for a in agents:
        if isinstance(a, str):
            parse_spec(a)  # fail before any work
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    t0 = time.perf_counter()
    bar = _progress_bar(len(scen) * len(agents), progress)
    try:
        if workers == 1 or len(scen) == 1:
            tick = (lambda _: bar.update(1)) if bar is not None else None
            results = [
                evaluate_scenario(agents, sc, s, cache, tick, group, skip_unfit=len(scen) > 1) for group, sc in scen
            ]
        else:
            results = _evaluate_in_processes(list(agents), scen, s, cache, workers, bar)
    finally:
        if bar is not None:
            bar.close()
    everywhere = set.intersection(*({x["agent"] for x in r.skipped} for r in results))
    if everywhere:  # an agent that fits no scenario at all is the user's mistake, not a gap
        name = sorted(everywhere)[0]
        reason = next(x["reason"] for x in results[0].skipped if x["agent"] == name)
        raise AgentDoesNotFit(f"{name} fits none of the scenarios: {reason}")
    return EvalResult(settings=s, scenarios=results, wall_time=time.perf_counter() - t0)


def _evaluate_in_processes(
    agents: list[AgentLike],
    scen: list[tuple[str, Scenario]],
    s: EvalSettings,
    cache: TuningCache | None,
    workers: int,
    bar: Any,
) -> list[ScenarioResult]:
    import multiprocessing as mp
    import os
    from concurrent.futures import ProcessPoolExecutor

    if not all(isinstance(a, str) for a in agents):
        raise ValueError("workers > 1 needs the agents as spec strings (instances cannot be sent to other processes)")
    n = min(workers, len(scen))
    threads = max(1, (os.cpu_count() or 1) // n)
    cache_dir = str(cache.directory) if cache is not None and cache.directory is not None else None
    with ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context("spawn")) as pool:
        futures = [pool.submit(_scenario_job, list(agents), g, sc, s, cache_dir, threads) for g, sc in scen]  # type: ignore[arg-type]
        results = []
        for f in futures:
            results.append(f.result())
            if bar is not None:
                bar.update(len(agents))
    return results


def _progress_bar(total: int, enabled: bool) -> Any:
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is in the train extra
        return None
    import sys

    return tqdm(total=total, desc="frictiongym eval", unit="run", file=sys.stderr, leave=False)
