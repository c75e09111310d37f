"""Sweeps on Ray Tune: study files, one training per trial, Optuna search, results as ``eval``'s.

A *study* (a YAML file, :func:`load_study`) is scenarios x algorithms x seeds x a
hyperparameter grid, or an Optuna search space; or a list of ``entries`` (:class:`Entry`), each
with its scenarios or suite, algorithms, seeds and frame budget (per algorithm, rl-zoo3's manner),
an entry with ``train: suite`` training what ``frictiongym compare --suite`` trains (the suite's
generalists, evaluated on its scenarios). :func:`format_plan` is ``--dry-run``'s trial list and
wall-time estimate. :func:`run_study` runs every combination as a
Ray Tune trial; a trial is one :func:`frictiongym.train.trainer.train` call (its held-out
evaluations reported to Tune as they are logged, so ASHA or median stopping can end it early)
and, when the study asks for it, one :func:`frictiongym.eval.evaluate.evaluate` of the trained
model next to baselines.

Layout under ``storage/<study name>/`` (Tune's experiment folder, ``storage`` being Tune's
``storage_path``: a local folder, or a shared one on a cluster)::

    <trial>/run/            the trial's run folder (``frictiongym eval --agents ppo:<trial>/run``)
    <trial>/eval/           its own evaluation (results.csv/json, when the study evaluates)
    trials.csv              one row per trial: its settings and held-out P_dis
    sweep.json              the study, the trials and the best one
    results.csv ...         every trial's evaluation merged, as ``frictiongym eval`` writes them
    report.txt              the table of that evaluation
    best_hyperparams.yml    the best trial's hyperparameters, rl-zoo format (``train --hyperparams``)

Trial configs hold only plain data (scenario dicts, zoo entries, numbers): no path of the
machine that launched the study, so a trial runs the same on any node of a cluster. Ray and
Optuna are imported lazily (the ``ray`` extra); the study parser works without them.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import pickle
import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from ..envs.config_files import STUDY_FILE, check_config, load_config
from ..envs.io import atomic_write_json, atomic_write_text
from ..envs.scenario import Scenario
from ..envs.userfiles import load_user_data, short
from .config import ALGOS, TrainConfig, check_algo, resolve_config

#: Keys of a study file (its schema: :data:`frictiongym.envs.config_files.STUDY_FILE`).
STUDY_KEYS = tuple(STUDY_FILE.keys)
SEARCH_KEYS = ("space", "num_samples", "scheduler", "grace_period", "seed")
EVALUATE_KEYS = ("agents", "seeds", "episodes", "episode_duration", "transient", "quick", "optimum", "shared_cache")
#: Keys of one entry of a study's ``entries`` (:class:`Entry`).
ENTRY_KEYS = ("name", "scenarios", "suite", "train", "algos", "seeds", "timesteps")
#: ``train`` of an entry: one specialist per scenario (the study's hyperparameters), or what
#: ``frictiongym compare --suite`` trains (the suite's ``train:`` section and hyperparameter files).
ENTRY_TRAIN = ("specialists", "suite")
#: Training frames per second of one trial (one core) by algorithm, for the ``--dry-run`` estimate:
#: measured on this project's 2-core machine (SAC about 0.7k, TD3 1.3k, RecurrentPPO 2.4k, PPO
#: 10-25k: the slow end, the generalists' [256, 256] net); a study's ``frames_per_s`` overrides them.
FRAMES_PER_S = {"ppo": 10_000.0, "ppo_lstm": 2_400.0, "sac": 700.0, "td3": 1_300.0}
#: Seconds per evaluated scenario and trial that the estimate adds when the study evaluates: an
#: allowance; the benchmark study's four baselines, 3 seeds x 2 episodes, took 6 s (ideal 80 Hz)
#: and 4 s (the broadband tones) once their references were cached, on the 2-core machine at load 5.
EVAL_S_PER_SCENARIO = 10.0
#: Seconds the estimate adds for the references of each evaluated scenario (best constant, tuned
#: classical laws, the best known programme with ``optimum``): once per scenario with
#: ``shared_cache``, else once per trial. An allowance: 292 s (ideal 80 Hz) and 140 s (tones)
#: measured there, cold cache.
REFERENCE_S_PER_SCENARIO = 300.0
SCHEDULERS = ("asha", "median", "none")
#: Distributions of a search-space entry (``{loguniform: [lo, hi]}`` ...).
DISTRIBUTIONS = ("uniform", "loguniform", "int", "choice")
#: The metric every trial reports: the held-out mean dissipated power (W) of its last evaluation.
METRIC = "score_w"
#: The run folder's name inside a trial folder.
RUN_NAME = "run"
#: Thread counts every trial runs with (one trial per core).
THREAD_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1"}
#: Columns of trials.csv.
TRIAL_COLUMNS = (
    "trial_id",
    "status",
    "entry",
    "suite",
    "role",
    "algo",
    "seed",
    "scenario",
    "overrides",
    METRIC,
    "best_score_w",
    "timesteps",
    "wall_s",
    "node",
    "run",
)
NEEDS_EXTRA = (
    "this command needs Ray Tune and Optuna, which the core install does not include: pip install 'frictiongym[ray]'"
)


class MissingRay(ImportError):
    """Ray Tune (or Optuna) is not installed: the message names the extra to install."""


def require_ray(optuna: bool = False) -> None:
    """Raise :class:`MissingRay` unless ``ray.tune`` (and ``optuna`` if asked) can be imported."""
    import importlib.util

    names = ("ray", "optuna") if optuna else ("ray",)
    for name in names:
        if importlib.util.find_spec(name) is None:
            raise MissingRay(NEEDS_EXTRA)


# ---------------------------------------------------------------------- the study
@dataclass(frozen=True)
class SearchSpec:
    """An Optuna search over hyperparameters, with an early-stopping scheduler."""

    space: dict[str, dict[str, Any]]
    num_samples: int = 10
    scheduler: str = "asha"
    #: frames before ASHA/median may stop a trial (default: two evaluation periods)
    grace_period: int | None = None
    seed: int = 0


@dataclass(frozen=True)
class EvaluateSpec:
    """The evaluation after training: the trained model and ``agents`` (baseline specs)."""

    agents: tuple[str, ...] = ("best-constant",)
    seeds: tuple[int, ...] = (0,)
    episodes: int = 2
    episode_duration: float | None = None
    transient: float | None = None
    quick: bool = True
    #: also the best known programme per scenario (the "/ best known" ratios)
    optimum: bool = False
    #: the tuning cache of the user (``frictiongym eval``'s, shared by the trials of a node) instead of one per trial
    shared_cache: bool = False

    def as_dict(self) -> dict[str, Any]:
        out = {
            "agents": list(self.agents),
            "seeds": list(self.seeds),
            "episodes": self.episodes,
            "episode_duration": self.episode_duration,
            "transient": self.transient,
            "quick": self.quick,
        }
        # the later keys only where set: the study.json of an earlier sweep still matches on resume
        out.update({k: True for k in ("optimum", "shared_cache") if getattr(self, k)})
        return out


#: Frames per trial: one number for every algorithm, or one per algorithm (rl-zoo3's manner).
Timesteps = int | dict[str, int] | None


def frames_of(timesteps: Timesteps, algo: str) -> int | None:
    """The frames ``timesteps`` gives ``algo`` (None: the zoo entry's ``n_timesteps``)."""
    return timesteps.get(algo) if isinstance(timesteps, dict) else timesteps


@dataclass(frozen=True)
class TrialSpec:
    """One training of a study: what a trial trains, for how long, and where it is evaluated."""

    entry: str
    algo: str
    seed: int
    scenario: Scenario  # the training scenario
    timesteps: int | None = None  # None: the zoo entry's n_timesteps
    #: zoo entries of its algo by env id (empty: the packaged file)
    zoo: dict[str, dict[str, Any]] = field(default_factory=dict)
    suite: str | None = None
    #: "specialist" (evaluated on its own scenario) or "generalist" (on every scenario of ``evaluate_on``)
    role: str = "specialist"
    evaluate_on: tuple[Scenario, ...] = ()
    #: frames between held-out evaluations (None: the study's)
    eval_freq: int | None = None

    @property
    def frames(self) -> int:
        """The frames it trains: ``timesteps``, else its zoo entry's ``n_timesteps``."""
        if self.timesteps is not None:
            return self.timesteps
        from .config import load_hyperparams

        env_id = str(self.scenario.env_id)
        entry = self.zoo[env_id] if env_id in self.zoo else load_hyperparams(self.algo, env_id)
        return int(float(entry.get("n_timesteps", 0)))

    def as_config(self) -> dict[str, Any]:
        """Plain data for a trial config (the zoo as JSON text: env ids hold a "/", which Tune's
        search algorithms read as a nesting delimiter)."""
        return {
            "entry": self.entry,
            "algo": self.algo,
            "seed": self.seed,
            "scenario": self.scenario.to_dict(),
            "timesteps": self.timesteps,
            "zoo": json.dumps(self.zoo, sort_keys=True),
            "suite": self.suite,
            "role": self.role,
            "evaluate_on": [s.to_dict() for s in self.evaluate_on] or None,
            **({} if self.eval_freq is None else {"eval_freq": self.eval_freq}),
        }


@dataclass(frozen=True)
class Entry:
    """One entry of a study's ``entries``: algorithms x seeds x training scenarios, with its budget."""

    name: str
    algos: tuple[str, ...]
    seeds: tuple[int, ...]
    #: the training scenarios (a suite's ``train:`` section for generalists)
    scenarios: tuple[Scenario, ...]
    timesteps: Timesteps = None
    suite: str | None = None
    #: True: each policy is evaluated on every scenario of ``evaluate_on`` (it fits), as ``compare --suite``
    generalist: bool = False
    evaluate_on: tuple[Scenario, ...] = ()
    #: zoo entries by algo, then env id
    zoo: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)

    def trials(self) -> list[TrialSpec]:
        """Its trainings, scenario-major: every algo and seed of the first scenario, then the next."""
        role = "generalist" if self.generalist else "specialist"
        return [
            TrialSpec(
                self.name,
                algo,
                seed,
                sc,
                frames_of(self.timesteps, algo),
                self.zoo.get(algo, {}),
                self.suite,
                role,
                self.evaluate_on if self.generalist else (),
            )
            for sc in self.scenarios
            for algo in self.algos
            for seed in self.seeds
        ]

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "algos": list(self.algos),
            "seeds": list(self.seeds),
            "scenarios": [s.to_dict() for s in self.scenarios],
            "timesteps": self.timesteps,
            "suite": self.suite,
            "generalist": self.generalist,
            "evaluate_on": [s.to_dict() for s in self.evaluate_on],
            "zoo": self.zoo,
        }


@dataclass(frozen=True)
class Study:
    """A parsed study file (see the module docstring and README "Sweeps on Ray"): scenarios x
    algos x seeds, or a list of :class:`Entry` (each with its scenarios, algos, seeds, budget)."""

    name: str
    scenarios: tuple[Scenario, ...]
    algos: tuple[str, ...] = ("ppo",)
    seeds: tuple[int, ...] = (0,)
    timesteps: Timesteps = None
    n_envs: int | None = None
    eval_freq: Timesteps = None
    eval_episodes: int | None = None
    #: zoo entries by algo, then env id (from the study's ``hyperparams`` file or mapping); empty: packaged files
    zoo: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    grid: dict[str, list[Any]] = field(default_factory=dict)
    search: SearchSpec | None = None
    evaluate: EvaluateSpec | None = None
    suite: str | None = None
    entries: tuple[Entry, ...] = ()
    #: training frames per second of one trial by algo (the estimate's; default :data:`FRAMES_PER_S`)
    frames_per_s: dict[str, float] = field(default_factory=dict)

    def trials(self) -> list[TrialSpec]:
        """Every training of the study, before the grid (a search varies the one training)."""
        entries = self.entries or (
            Entry(
                self.suite or self.name,
                self.algos,
                self.seeds,
                self.scenarios,
                self.timesteps,
                self.suite,
                zoo=self.zoo,
            ),
        )
        trials = [t for e in entries for t in e.trials()]
        if isinstance(self.eval_freq, dict):  # a period per algorithm
            trials = [replace(t, eval_freq=self.eval_freq.get(t.algo)) for t in trials]
        return trials

    @property
    def n_grid(self) -> int:
        """Combinations of the grid's values (1 without a grid)."""
        return math.prod(len(v) for v in self.grid.values())

    @property
    def n_trials(self) -> int:
        """Trials of a grid study (a search runs ``search.num_samples``)."""
        if self.search is not None:
            return self.search.num_samples
        return len(self.trials()) * self.n_grid

    def as_dict(self) -> dict[str, Any]:
        """Plain data (scenarios as :meth:`Scenario.to_dict`)."""
        out: dict[str, Any] = {
            "name": self.name,
            "scenarios": [s.to_dict() for s in self.scenarios],
            "suite": self.suite,
            "algos": list(self.algos),
            "seeds": list(self.seeds),
            "timesteps": self.timesteps,
            "n_envs": self.n_envs,
            "eval_freq": self.eval_freq,
            "eval_episodes": self.eval_episodes,
            "zoo": self.zoo,
            "grid": self.grid,
            "search": None if self.search is None else {**self.search.__dict__},
            "evaluate": None if self.evaluate is None else self.evaluate.as_dict(),
        }
        # the later keys only where used: the study.json of an earlier sweep still matches on resume
        if self.entries:
            out["entries"] = [e.as_dict() for e in self.entries]
        if self.frames_per_s:
            out["frames_per_s"] = dict(self.frames_per_s)
        return out


def _int(data: Mapping[str, Any], key: str, where: str, minimum: int = 1) -> int | None:
    value = data.get(key)
    if value is None:
        return None
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{where}: {key} must be an integer >= {minimum}, got {value!r}")
    return value


def _unknown(data: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    bad = sorted(set(map(str, data)) - set(allowed))
    if bad:
        raise ValueError(f"{where}: unknown keys {bad}; expected a subset of {list(allowed)}")


def _scenario(entry: Any, where: str) -> Scenario:
    if isinstance(entry, str):
        try:
            return Scenario.from_env_id(entry)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{where}: {exc}") from None
    if isinstance(entry, Mapping):
        try:
            return Scenario.from_dict(entry)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{where}: {exc}") from None
    raise ValueError(f"{where}: a scenario must be an env id or a Scenario dict, got {entry!r}")


def _zoo(value: Any, algos: Sequence[str], base: Path | None, where: str) -> dict[str, dict[str, dict[str, Any]]]:
    """The study's ``hyperparams``: a zoo file (path relative to the study file), or a mapping
    ``{env_id: entry}`` (every algo) or ``{algo: {env_id: entry}}``, read now so that trials
    carry the entries themselves."""
    if value is None:
        return {}
    if isinstance(value, str):
        path = Path(value)
        if not path.is_absolute() and base is not None:
            path = base / path
        if not path.is_file():
            raise ValueError(f"{where}: hyperparams file {str(path)!r} does not exist")
        value = load_user_data(path, f"{where}: hyperparams file")
    if not isinstance(value, Mapping) or not value:
        raise ValueError(f"{where}: hyperparams must be a zoo file or a mapping of env ids to zoo entries")
    if set(map(str, value)) <= set(ALGOS):
        out = {str(a): dict(v) for a, v in value.items()}
    else:
        out = {a: dict(value) for a in algos}
    for algo, entries in out.items():
        for env_id, entry in entries.items():
            if not isinstance(entry, Mapping):
                raise ValueError(f"{where}: hyperparams entry {algo}/{env_id} must be a mapping")
        out[algo] = {str(k): dict(v) for k, v in entries.items()}
    return out


def _search(data: Any, where: str) -> SearchSpec:
    if not isinstance(data, Mapping):
        raise ValueError(f"{where}: search must be a mapping with a space")
    _unknown(data, SEARCH_KEYS, f"{where}: search")
    space = data.get("space")
    if not isinstance(space, Mapping) or not space:
        raise ValueError(f"{where}: search.space must map hyperparameters to distributions")
    parsed: dict[str, dict[str, Any]] = {}
    for key, dist in space.items():
        if not isinstance(dist, Mapping) or len(dist) != 1 or next(iter(dist)) not in DISTRIBUTIONS:
            raise ValueError(
                f"{where}: search.space.{key} must be one of {{{', '.join(d + ': ...' for d in DISTRIBUTIONS)}}}, got {dist!r}"
            )
        kind, args = next(iter(dist.items()))
        if not isinstance(args, list) or not args:
            raise ValueError(f"{where}: search.space.{key}.{kind} must be a list")
        if kind != "choice":
            if (
                len(args) != 2
                or not all(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args)
                or not args[0] < args[1]
            ):
                raise ValueError(
                    f"{where}: search.space.{key}.{kind} must be [low, high] with low < high, got {args!r}"
                )
            if kind == "loguniform" and args[0] <= 0:
                raise ValueError(f"{where}: search.space.{key}.loguniform needs low > 0, got {args!r}")
        parsed[str(key)] = {str(kind): list(args)}
    scheduler = str(data.get("scheduler", "asha"))
    if scheduler not in SCHEDULERS:
        raise ValueError(f"{where}: search.scheduler must be one of {', '.join(SCHEDULERS)}, got {scheduler!r}")
    return SearchSpec(
        space=parsed,
        num_samples=_int(data, "num_samples", f"{where}: search") or 10,
        scheduler=scheduler,
        grace_period=_int(data, "grace_period", f"{where}: search"),
        seed=_int(data, "seed", f"{where}: search", minimum=0) or 0,
    )


def _evaluate(data: Any, where: str) -> EvaluateSpec | None:
    if data is None or data is False:
        return None
    if data is True:
        return EvaluateSpec()
    if not isinstance(data, Mapping):
        raise ValueError(f"{where}: evaluate must be true or a mapping")
    _unknown(data, EVALUATE_KEYS, f"{where}: evaluate")
    agents = data.get("agents", ["best-constant"])
    seeds = data.get("seeds", [0])
    if not isinstance(agents, list) or not all(isinstance(a, str) for a in agents):
        raise ValueError(f"{where}: evaluate.agents must be a list of agent specs")
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) for s in seeds):
        raise ValueError(f"{where}: evaluate.seeds must be a list of integers")
    from ..agents.registry import parse_spec

    for spec in agents:
        parse_spec(spec)
    return EvaluateSpec(
        agents=tuple(agents),
        seeds=tuple(seeds),
        episodes=_int(data, "episodes", f"{where}: evaluate") or 2,
        episode_duration=None if data.get("episode_duration") is None else float(data["episode_duration"]),
        transient=None if data.get("transient") is None else float(data["transient"]),
        quick=bool(data.get("quick", True)),
        optimum=bool(data.get("optimum", False)),
        shared_cache=bool(data.get("shared_cache", False)),
    )


def _at(lines: Mapping[Any, int] | None, *keys: Any) -> str:
    """``, line N`` of the entry ``keys`` of a study file, where known (else empty)."""
    line = (lines or {}).get(keys)
    return "" if line is None else f", line {line}"


def _suite_scenarios(ref: str, base: Path | None, where: str) -> Any:
    """The suite named ``ref`` (a packaged name, or a file relative to the study's folder)."""
    from ..eval.suites import load_suite

    if base is not None and not Path(ref).is_absolute() and (base / ref).is_file():
        ref = str(base / ref)
    try:
        return load_suite(ref)
    except (ValueError, FileNotFoundError) as exc:
        raise ValueError(f"{where}: suite: {exc}") from None


def _scenario_list(
    data: Mapping[str, Any], source: str, base: Path | None, lines: Any, at: tuple = (), where: str = ""
) -> tuple:
    """``(scenarios, suite name)`` of a study or entry (``at``: its key path; ``where``: how its
    errors name it) that gives ``scenarios`` or ``suite``."""
    if "suite" in data:
        loaded = _suite_scenarios(str(data["suite"]), base, where or source)
        _registered(loaded.scenarios, source, "scenarios")
        return tuple(loaded.scenarios), loaded.name
    entries = data["scenarios"]
    key = f"{at[0]}[{at[1]}].scenarios" if at else "scenarios"
    if not isinstance(entries, list) or not entries:
        raise ValueError(f"{source}: {key} must be a non-empty list")
    scenarios = tuple(
        _scenario(e, f"{source}{_at(lines, *at, 'scenarios', i)}: {key}[{i}]") for i, e in enumerate(entries)
    )
    _registered(scenarios, source, key)
    return scenarios, None


def _registered(scenarios: Sequence[Scenario], source: str, key: str) -> None:
    for i, sc in enumerate(scenarios):
        if sc.env_id is None:
            raise ValueError(f"{source}: {key}[{i}] must come from a registered env id")


def _check_algo(name: str, where: str) -> None:
    try:
        check_algo(name)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def _algos(value: Any, where: str) -> tuple[str, ...]:
    algos = [value] if isinstance(value, str) else value
    if not isinstance(algos, list) or not algos:
        raise ValueError(f"{where}: algos must be a non-empty list")
    for a in algos:
        _check_algo(str(a), f"{where}: algos")
    return tuple(str(a) for a in algos)


def _seeds(value: Any, where: str) -> tuple[int, ...]:
    seeds = [value] if isinstance(value, int) and not isinstance(value, bool) else value
    if (
        not isinstance(seeds, list)
        or not seeds
        or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds)
    ):
        raise ValueError(f"{where}: seeds must be a list of integers >= 0")
    return tuple(int(s) for s in seeds)


def _timesteps(data: Mapping[str, Any], where: str, key: str = "timesteps") -> Timesteps:
    """``timesteps`` (or ``eval_freq``): frames per trial, or ``{algo: frames}`` (an algo left
    out: its zoo entry's n_timesteps, or the default evaluation period)."""
    value = data.get(key)
    if not isinstance(value, Mapping):
        return _int(data, key, where)
    out: dict[str, int] = {}
    for algo in value:
        _check_algo(str(algo), f"{where}: {key}")
        frames = _int(value, algo, f"{where}: {key}")
        if frames is not None:
            out[str(algo)] = frames
    return out


def _frames_per_s(value: Any, where: str) -> dict[str, float]:
    if not value:
        return {}
    out = {}
    for algo, rate in value.items():
        _check_algo(str(algo), f"{where}: frames_per_s")
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not rate > 0:
            raise ValueError(f"{where}: frames_per_s.{algo} must be a number > 0, got {rate!r}")
        out[str(algo)] = float(rate)
    return out


def _suite_entry(suite_ref: str, algos: Sequence[str], base: Path | None, where: str) -> dict[str, Any]:
    """What ``compare --suite`` trains for each algo (:func:`~.suite_compare.suite_training_configs`,
    the one code that decides it): its training scenarios, the zoo entry of each (the suite's
    hyperparameter file where it names one, else the packaged one), and whether they are generalists."""
    from .suite_compare import suite_training_configs

    suite = _suite_scenarios(suite_ref, base, where)
    scenarios: tuple[Scenario, ...] = ()
    zoo: dict[str, dict[str, dict[str, Any]]] = {}
    for algo in algos:
        try:
            configs = suite_training_configs(suite, algo)
        except (ValueError, FileNotFoundError) as exc:
            raise ValueError(f"{where}: {exc}") from None
        scenarios = tuple(c.scenario for c in configs)
        zoo[algo] = {str(c.scenario.env_id): zoo_entry(c) for c in configs}
    return {
        "scenarios": scenarios,
        "suite": suite.name,
        "generalist": not suite.train_each,
        "evaluate_on": tuple(suite.scenarios),
        "zoo": zoo,
    }


def _entry(data: Any, i: int, study: Mapping[str, Any], source: str, base: Path | None, lines: Any) -> Entry:
    """``entries[i]`` of a study file (algos, seeds and timesteps default to the study's)."""
    where = f"{source}{_at(lines, 'entries', i)}: entries[{i}]"
    if not isinstance(data, Mapping):
        raise ValueError(f"{where} must be a mapping with scenarios or suite")
    _unknown(data, ENTRY_KEYS, where)
    if ("scenarios" in data) == ("suite" in data):
        raise ValueError(f"{where}: give scenarios or suite, one of them")
    train = str(data.get("train", "specialists"))
    if train not in ENTRY_TRAIN:
        raise ValueError(f"{where}: train must be one of {', '.join(ENTRY_TRAIN)}, got {train!r}")
    if train == "suite" and "suite" not in data:
        raise ValueError(f"{where}: train: suite trains a suite's train: section and needs suite")
    algos = _algos(data.get("algos", study.get("algos", ["ppo"])), where)
    seeds = _seeds(data.get("seeds", study.get("seeds", [0])), where)
    timesteps = _timesteps(data, where) if "timesteps" in data else _timesteps(study, source)
    if train == "suite":
        parts = _suite_entry(str(data["suite"]), algos, base, where)
    else:
        scenarios, suite = _scenario_list(data, source, base, lines, ("entries", i), where)
        parts = {"scenarios": scenarios, "suite": suite, "zoo": _zoo(study.get("hyperparams"), algos, base, source)}
    name = str(data.get("name") or parts["suite"] or f"entry{i}")
    if not name.replace("-", "").replace("_", "").replace(".", "").isalnum():
        raise ValueError(f"{where}: name must be letters, digits, '-', '_' or '.', got {name!r}")
    return Entry(name=name, algos=algos, seeds=seeds, timesteps=timesteps, **parts)


def _entries(data: Mapping[str, Any], source: str, base: Path | None, lines: Any) -> tuple[Entry, ...]:
    value = data["entries"]
    if not isinstance(value, list) or not value:
        raise ValueError(f"{source}: entries must be a non-empty list")
    return tuple(_entry(e, i, data, source, base, lines) for i, e in enumerate(value))


def study_from_dict(
    data: Mapping[str, Any], source: str = "<dict>", base: Path | None = None, lines: Mapping[Any, int] | None = None
) -> Study:
    """A :class:`Study` from a study file's mapping (errors name ``source``, the key and, from
    ``lines`` (:attr:`frictiongym.envs.config_files.ConfigFile.lines`), a scenario's line)."""
    check_config(data, STUDY_FILE, source)
    name = str(data.get("name") or (Path(source).stem if source != "<dict>" else "study"))
    if not name.replace("-", "").replace("_", "").replace(".", "").isalnum():
        raise ValueError(f"{source}: name must be letters, digits, '-', '_' or '.', got {name!r}")
    if sum(k in data for k in ("scenarios", "suite", "entries")) != 1:
        raise ValueError(
            f"{source}: give scenarios (env ids or Scenario dicts), suite (a suite name or file) or entries, one of them"
        )
    entries = _entries(data, source, base, lines) if "entries" in data else ()
    scenarios, suite = (entries[0].scenarios, None) if entries else _scenario_list(data, source, base, lines)
    algos = _algos(data.get("algos", ["ppo"]), source)
    seeds = _seeds(data.get("seeds", [0]), source)
    grid = data.get("grid") or {}
    if not isinstance(grid, Mapping) or not all(isinstance(v, list) and v for v in grid.values()):
        raise ValueError(f"{source}: grid must map hyperparameters to non-empty lists of values")
    for a in sorted({a for e in entries for a in e.algos} | set(algos)):
        check_hyperparameter_names(a, [str(k) for k in grid], f"{source}: grid")
    search = None if data.get("search") is None else _search(data["search"], source)
    if search is not None:  # a misspelt name would fail every trial of the search
        for a in sorted({a for e in entries for a in e.algos} | set(algos)):
            check_hyperparameter_names(a, list(search.space), f"{source}: search.space")
    study = Study(
        name=name,
        scenarios=scenarios,
        algos=algos,
        seeds=seeds,
        timesteps=_timesteps(data, source),
        n_envs=_int(data, "n_envs", source),
        eval_freq=_timesteps(data, source, "eval_freq"),
        eval_episodes=_int(data, "eval_episodes", source),
        zoo=_zoo(data.get("hyperparams"), list(algos), base, source),
        grid={str(k): list(v) for k, v in grid.items()},
        search=search,
        evaluate=_evaluate(data.get("evaluate"), source),
        suite=suite,
        entries=entries,
        frames_per_s=_frames_per_s(data.get("frames_per_s"), source),
    )
    if search is not None:
        if grid:
            raise ValueError(f"{source}: give a grid or a search, not both")
        if len(study.trials()) != 1:
            raise ValueError(
                f"{source}: a search tunes one scenario, one algo and one seed (it has {len(scenarios)}, {len(algos)}, {len(seeds)})"
            )
    return study


#: The zoo keys a grid may set besides the algorithm's constructor arguments.
GRID_ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "frame_stack", "noise_type", "noise_std")


def hyperparameter_names(algo: str) -> set[str] | None:
    """The hyperparameters a zoo entry for ``algo`` may set: the algorithm's constructor
    arguments (read from its signature) and the zoo keys; None where the class cannot be
    imported here (then nothing is checked)."""
    import importlib
    import inspect

    from ..agents.sb3_loader import ALGORITHMS

    spec = ALGORITHMS.get(algo)
    if spec is None:
        return None
    module, _, name = spec.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module or "stable_baselines3"), name)
    except (ImportError, AttributeError):
        return None
    params = {n for n in inspect.signature(cls.__init__).parameters if not n.startswith("_")}
    params -= {"self", "policy", "env", "args", "kwargs"}
    return params | set(GRID_ZOO_KEYS)


def check_hyperparameter_names(algo: str, names: Sequence[str], where: str) -> None:
    """Refuse, before any trial starts, a hyperparameter ``algo`` does not take (every trial
    would fail on it); the message names it and lists the admissible names."""
    known = hyperparameter_names(algo)
    if known is None:
        return
    unknown = sorted(set(names) - known)
    if unknown:
        raise ValueError(
            f"{where}: unknown hyperparameter(s) {short(unknown)} for {algo}; {algo} takes {', '.join(sorted(known))}"
        )


def packaged_study(name: str) -> Path | None:
    """The study shipped as ``train/studies/<name>.yml`` (``benchmark``), None if there is none."""
    from importlib import resources

    if not name or "/" in name or "\\" in name or name.endswith((".yml", ".yaml", ".json")):
        return None
    path = Path(str(resources.files("frictiongym.train").joinpath("studies").joinpath(f"{name}.yml")))
    return path if path.is_file() else None


def load_study(path: str | Path) -> Study:
    """The study of a YAML file (relative ``hyperparams``/``suite`` paths resolve against its
    folder), or the name of a packaged study (:func:`packaged_study`) where no such file exists."""
    p = Path(path)
    if not p.is_file() and packaged_study(str(path)) is not None:
        p = packaged_study(str(path)) or p
    if not p.is_file():
        raise ValueError(f"study file {str(p)!r} does not exist")
    # the one config loader: keys and types checked, errors with file, line and key
    file = load_config(p, STUDY_FILE)
    return study_from_dict(file.data, str(p), p.parent, file.lines)


# ---------------------------------------------------------------------- the plan (--dry-run)
@dataclass(frozen=True)
class PlannedTrial:
    """One trial as ``--dry-run`` lists it: what it trains and the seconds the estimate gives it."""

    entry: str
    algo: str
    seed: int
    scenario: str
    role: str
    frames: int
    evaluated: int  # scenarios it is evaluated on (0: the study does not evaluate)
    seconds: float


def plan_study(study: Study) -> list[PlannedTrial]:
    """Every trial of ``study`` (each training once per grid combination) with its estimated
    seconds on one core: frames over the algo's rate (:data:`FRAMES_PER_S` or the study's
    ``frames_per_s``), plus :data:`EVAL_S_PER_SCENARIO` per evaluated scenario."""
    rates = {**FRAMES_PER_S, **study.frames_per_s}
    repeat = study.search.num_samples if study.search is not None else study.n_grid
    shared = study.evaluate is not None and study.evaluate.shared_cache
    seen: set[str] = set()
    out = []
    for t in study.trials():
        evaluated = [] if study.evaluate is None else [sc.key for sc in t.evaluate_on or (t.scenario,)]
        new = [k for k in evaluated if k not in seen] if shared else evaluated
        seen.update(evaluated)
        seconds = t.frames / rates[t.algo] + len(evaluated) * EVAL_S_PER_SCENARIO
        row = PlannedTrial(t.entry, t.algo, t.seed, t.scenario.label, t.role, t.frames, len(evaluated), seconds)
        first = replace(row, seconds=seconds + len(new) * REFERENCE_S_PER_SCENARIO)
        out += [first] + [row if shared else first] * (repeat - 1)
    return out


def estimate_wall_s(seconds: Sequence[float], workers: int) -> float:
    """The wall time of trials of ``seconds`` run in order on ``workers`` (one trial per worker,
    the next trial on the first worker free: Tune's order of a grid)."""
    import heapq

    free = [0.0] * max(1, workers)
    for s in seconds:
        heapq.heappush(free, heapq.heappop(free) + s)
    return max(free)


def format_plan(study: Study, workers: int = 2) -> str:
    """The ``--dry-run`` text: a line per (entry, algo, role, frames) group of trials, the totals
    and the estimated wall time on ``workers`` cores."""
    rows = plan_study(study)
    groups: dict[tuple[str, str, str, int], list[PlannedTrial]] = {}
    for r in rows:
        groups.setdefault((r.entry, r.algo, r.role, r.frames), []).append(r)
    lines = [
        f"study {study.name}: {len(rows)} trials",
        f"{'entry':<18} {'algo':<9} {'role':<11} {'trials':>6} {'seeds':<10} {'frames/trial':>12} "
        f"{'frames/s':>8} {'core-h':>7}  scenarios",
    ]
    rates = {**FRAMES_PER_S, **study.frames_per_s}
    for (entry, algo, role, frames), group in groups.items():
        seeds = sorted({r.seed for r in group})
        seed_text = (
            f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) else ",".join(map(str, seeds))
        )
        scenarios = list(dict.fromkeys(r.scenario for r in group))
        if role == "generalist":  # their training scenarios are randomized: long labels
            scenarios = [f"{len(scenarios)} training scenarios, each evaluated on {group[0].evaluated} scenarios"]
        lines.append(
            f"{entry:<18} {algo:<9} {role:<11} {len(group):>6} {seed_text:<10} {frames:>12,} {rates[algo]:>8,.0f} "
            f"{sum(r.seconds for r in group) / 3600:>7.2f}  {', '.join(scenarios)}"
        )
    total = sum(r.seconds for r in rows)
    wall = estimate_wall_s([r.seconds for r in rows], workers)
    lines += [
        f"total: {sum(r.frames for r in rows):,} frames, {total / 3600:.2f} core-hours; estimated wall time on "
        f"{workers} cores (one trial each): {wall / 3600:.2f} h",
        "(training at the frames/s above, one core per trial"
        + (
            f"; plus {EVAL_S_PER_SCENARIO:.0f} s per evaluated scenario and trial and {REFERENCE_S_PER_SCENARIO:.0f} s "
            f"for the references of each scenario ({'once: shared cache' if study.evaluate.shared_cache else 'per trial'}"
            ", allowances)"
            if study.evaluate is not None
            else ""
        )
        + "; a machine shared with other jobs is slower)",
    ]
    return "\n".join(lines)


# ---------------------------------------------------------------------- one trial
def trial_train_config(config: Mapping[str, Any], folder: Path) -> TrainConfig:
    """The resolved TrainConfig of a trial's config (plain data): the zoo entry of its scenario
    (the study's or the packaged one) with the trial's overrides, written to
    ``folder/hyperparams.yml`` and resolved as ``frictiongym train --hyperparams`` would."""
    from .config import load_hyperparams

    scenario = Scenario.from_dict(config["scenario"])
    algo = str(config["algo"])
    env_id = str(scenario.env_id)
    zoo = config.get("zoo") or {}
    entry = dict(zoo[env_id]) if env_id in zoo else load_hyperparams(algo, env_id)
    entry.update(dict(config.get("overrides") or {}))
    folder.mkdir(parents=True, exist_ok=True)
    hp_file = folder / "hyperparams.yml"
    atomic_write_text(hp_file, yaml.safe_dump({env_id: entry}, sort_keys=False))
    extra: dict[str, Any] = {k: int(config[k]) for k in ("eval_freq", "eval_episodes") if config.get(k) is not None}
    # a checkpoint per evaluation period: what a restored trial resumes from
    extra["checkpoint_freq"] = int(config.get("eval_freq") or 50_000)
    return resolve_config(
        algo,
        scenario,
        n_envs=config.get("n_envs"),
        timesteps=config.get("timesteps"),
        seed=int(config.get("seed", 0)),
        hyperparams_file=hp_file,
        **extra,
    )


def _limit_threads() -> None:
    for key, value in THREAD_ENV.items():
        os.environ[key] = value
    import torch

    torch.set_num_threads(1)


def run_trial(config: dict[str, Any]) -> None:
    """The Tune trainable: train the trial's run in ``<trial folder>/run``, reporting every
    held-out evaluation with the run folder as Tune checkpoint, then evaluate it if asked.

    A trial restored from Tune's experiment state (after a crash or Ctrl-C) copies its last
    checkpoint back and continues with :func:`~frictiongym.train.trainer.resume`."""
    import tempfile

    import ray
    from ray import tune

    _limit_threads()
    from . import trainer
    from .callbacks import selection_score
    from .run_dir import RunDir

    folder = Path(tune.get_context().get_trial_dir())
    run_path = folder / RUN_NAME

    def report(row: Mapping[str, float]) -> None:
        metrics = {METRIC: selection_score(row), "timesteps": int(row["timesteps"]), "eval_wall_s": row["wall_s"]}
        if RunDir(run_path).last_checkpoint() is None:
            tune.report(metrics)
            return
        with tempfile.TemporaryDirectory() as tmp:  # a consistent copy: the run goes on writing
            shutil.copytree(run_path, Path(tmp) / RUN_NAME, ignore=shutil.ignore_patterns(".*.tmp*"))
            tune.report(metrics, checkpoint=tune.Checkpoint.from_directory(str(Path(tmp) / RUN_NAME)))

    restored = tune.get_checkpoint()
    if run_path.exists():
        shutil.rmtree(run_path)
    if restored is not None:
        with restored.as_directory() as saved:
            shutil.copytree(saved, run_path)
    if RunDir(run_path).config.is_file() and RunDir(run_path).last_checkpoint() is not None:
        result = trainer.resume(run_path, quiet=True, on_evaluation=report)
    else:
        if run_path.exists():
            shutil.rmtree(run_path)
        tc = trial_train_config(config, folder)
        result = trainer.train(tc, out=folder, name=RUN_NAME, quiet=True, on_evaluation=report)
    if result.interrupted:
        raise KeyboardInterrupt("trial interrupted")
    history = result.evaluations
    final: dict[str, Any] = {
        METRIC: selection_score(history[-1]) if history else math.nan,
        "best_score_w": max((selection_score(r) for r in history), default=math.nan),
        "timesteps": int(result.model.num_timesteps),
        "train_wall_s": result.wall_s,
        "run": RUN_NAME,
        "done_training": True,
        # which node of the cluster trained it (a Ray node id: distinct for two raylets on one host)
        "node": ray.get_runtime_context().get_node_id(),
    }
    spec = config.get("evaluate")
    if spec:
        final.update(_evaluate_trial(config, spec, run_path, folder))
    tune.report(final)


def _evaluate_trial(config: Mapping[str, Any], spec: Mapping[str, Any], run_path: Path, folder: Path) -> dict[str, Any]:
    """``evaluate`` the trial's model and the baselines on its scenario; the result is pickled
    to ``eval_result.pkl`` (merged by the driver) and written to ``eval/``."""
    from ..agents.cache import TuningCache, user_cache_dir
    from ..eval.defaults import DEFAULT_EPISODE_DURATION, DEFAULT_TRANSIENT
    from ..eval.evaluate import EvalSettings
    from .experiment import evaluate_agents, write_evaluation

    settings = EvalSettings(
        seeds=tuple(spec["seeds"]),
        episodes=int(spec["episodes"]),
        episode_duration=float(spec.get("episode_duration") or DEFAULT_EPISODE_DURATION),
        transient=float(spec.get("transient") or DEFAULT_TRANSIENT),
        quick=bool(spec.get("quick", True)),
        optimum=bool(spec.get("optimum", False)),
    )
    trained_spec = f"{config['algo']}:{run_path}"
    # a generalist on every scenario of its suite (those it cannot act in are skipped), a specialist on its own
    scenarios = [Scenario.from_dict(s) for s in config.get("evaluate_on") or [config["scenario"]]]
    trained_config = TrainConfig.from_yaml(run_path / "config.yaml")
    cache = TuningCache(user_cache_dir() if spec.get("shared_cache") else folder / "cache")
    result = evaluate_agents([trained_spec, *spec["agents"]], scenarios, settings, trained_config, cache, quiet=True)
    for sc in result.scenarios:  # the trained model by the run folder's name, not this worker's path
        for agent in sc.agents:
            if agent.agent == trained_spec:
                agent.agent = f"{config['algo']}:{RUN_NAME}"
    (folder / "eval_result.pkl").write_bytes(pickle.dumps(result))
    write_evaluation(result, folder / "eval", figures=False)
    trained = [a for sc in result.scenarios for a in sc.agents if a.agent == f"{config['algo']}:{RUN_NAME}"]
    return {
        "eval_score_w": sum(a.power.mean for a in trained) / len(trained),
        "eval_ratio_best_constant": sum(a.ratio_best_constant.mean for a in trained) / len(trained),
    }


# ---------------------------------------------------------------------- the Tune experiment
def _domain(dist: Mapping[str, Any]) -> Any:
    from ray import tune

    kind, args = next(iter(dist.items()))
    if kind == "uniform":
        return tune.uniform(float(args[0]), float(args[1]))
    if kind == "loguniform":
        return tune.loguniform(float(args[0]), float(args[1]))
    if kind == "int":
        return tune.randint(int(args[0]), int(args[1]) + 1)  # inclusive high, as in the file
    return tune.choice(list(args))


def param_space(study: Study) -> dict[str, Any]:
    """The Tune param space of ``study``: grid searches over scenarios, algos, seeds and the
    grid's values, or constants plus the search space's domains (plain data throughout)."""
    from ray import tune

    def axis(values: Sequence[Any]) -> Any:
        return values[0] if len(values) == 1 else tune.grid_search(list(values))

    if study.search is not None:
        overrides = {k: _domain(d) for k, d in study.search.space.items()}
    else:
        overrides = {k: axis(v) for k, v in study.grid.items()}
    # the zoo entries of one algo go with it: a grid over algos carries (algo, entries) pairs
    space: dict[str, Any] = {
        # one axis of the trainings (TrialSpec.as_config), the grid's values across it
        "trial": axis([t.as_config() for t in study.trials()]),
        "overrides": overrides,
        "n_envs": study.n_envs,
        "eval_freq": None if isinstance(study.eval_freq, dict) else study.eval_freq,
        "eval_episodes": study.eval_episodes,
        "evaluate": None if study.evaluate is None else study.evaluate.as_dict(),
    }
    return space


def trial_settings(config: Mapping[str, Any]) -> dict[str, Any]:
    """A trial's config with its training (``trial``) flattened into it and its zoo entries read
    (a trial of a sweep started before 0.3 carries ``scenario``, ``algo`` ... and ``zoo_by_algo``)."""
    cfg = {k: v for k, v in config.items() if k != "trial"}
    cfg.update(config.get("trial") or {})
    if "zoo_by_algo" in cfg:
        cfg["zoo"] = json.loads(cfg.pop("zoo_by_algo") or "{}").get(cfg["algo"], {})
    elif isinstance(cfg.get("zoo"), str):
        cfg["zoo"] = json.loads(cfg["zoo"])
    return cfg


def _trainable(config: dict[str, Any]) -> None:
    """:func:`run_trial` of the trial's settings."""
    run_trial(trial_settings(config))


def trial_dirname(trial: Any) -> str:
    """A trial's folder: ``<trial id>_<entry>_<algo>_s<seed>`` (Tune's default spells out the config)."""
    spec = trial_settings(trial.config)
    return f"{trial.trial_id}_{spec.get('entry') or 'trial'}_{spec.get('algo')}_s{spec.get('seed')}"


def _scheduler(study: Study, eval_freq: int) -> Any:
    from ray.tune.schedulers import ASHAScheduler, MedianStoppingRule

    assert study.search is not None
    grace = study.search.grace_period or 2 * eval_freq
    if study.search.scheduler == "asha":
        max_t = max((t.timesteps or 0 for t in study.trials()), default=0) or 10**9
        return ASHAScheduler(time_attr="timesteps", max_t=max_t, grace_period=min(grace, max_t), reduction_factor=2)
    if study.search.scheduler == "median":
        return MedianStoppingRule(time_attr="timesteps", grace_period=grace, min_samples_required=2)
    return None


@dataclass
class SweepResult:
    """What :func:`run_study` produced."""

    experiment: Path
    trials: list[dict[str, Any]]
    best: dict[str, Any] | None
    files: list[Path]
    interrupted: bool
    resumed: bool
    wall_s: float


def init_ray(address: str | None = None, workers: int | None = None) -> None:
    """Start Ray in this process on ``workers`` CPUs (default: all cores), or join the cluster at
    ``address`` (``auto`` or ``HOST:PORT``). Every Ray worker gets one OpenMP/numba thread."""
    import ray

    if ray.is_initialized():
        return
    for key, value in THREAD_ENV.items():
        os.environ.setdefault(key, value)
    runtime_env = {"env_vars": dict(THREAD_ENV)}
    if address is not None:
        ray.init(address=address, runtime_env=runtime_env, log_to_driver=False)
    else:
        ray.init(
            num_cpus=workers or os.cpu_count() or 1,
            include_dashboard=False,
            runtime_env=runtime_env,
            log_to_driver=False,
        )


def run_study(
    study: Study,
    storage: str | Path = "runs/sweeps",
    address: str | None = None,
    workers: int | None = None,
    verbose: int = 1,
) -> SweepResult:
    """Run (or resume: the same study in the same ``storage``) every trial of ``study`` on Ray
    Tune and write the sweep's files into the experiment folder ``storage/<study.name>``."""
    import time

    require_ray(optuna=study.search is not None)
    from ray import tune

    storage_path = Path(storage).resolve()
    experiment = storage_path / study.name
    init_ray(address, workers)
    trainable = tune.with_resources(_trainable, {"cpu": 1})
    t0 = time.monotonic()
    resumed = tune.Tuner.can_restore(str(experiment))
    if resumed:
        tuner = _restored_tuner(study, experiment, trainable)
    else:
        tuner = _new_tuner(study, storage_path, trainable, verbose)
    watch = _watcher()
    # a restored Tuner keeps the run config of the first call; the callback is added to it
    local = getattr(tuner, "_local_tuner", None)
    if local is not None:
        run_config = local.get_run_config()
        run_config.callbacks = [*(run_config.callbacks or []), watch]
    grid = tuner.fit()
    wall = time.monotonic() - t0
    trials = _trial_rows(grid, watch, experiment)
    interrupted = any(t["status"] == "unfinished" for t in trials)
    finished = [t for t in trials if isinstance(t[METRIC], float) and math.isfinite(t[METRIC])]
    best = max(finished, key=lambda t: t[METRIC]) if finished else None
    files = write_sweep_results(study, experiment, trials, best, wall)
    return SweepResult(experiment, trials, best, files, interrupted, resumed, wall)


def _restored_tuner(study: Study, experiment: Path, trainable: Any) -> Any:
    """The Tuner of an interrupted sweep of the same study in ``experiment`` (ValueError for another study)."""
    from ray import tune

    study_file = experiment / "study.json"
    previous = json.loads(study_file.read_text()) if study_file.is_file() else None
    if previous is not None and previous != _plain_json(study.as_dict()):
        raise ValueError(f"{str(experiment)!r} holds a different study; give it another name or delete the folder")
    return tune.Tuner.restore(str(experiment), trainable=trainable, resume_unfinished=True, resume_errored=True)


def _new_tuner(study: Study, storage_path: Path, trainable: Any, verbose: int) -> Any:
    """A new Tuner of ``study`` (its ``study.json`` written first): a grid, or an Optuna search
    with its early-stopping scheduler."""
    from ray import tune

    experiment = storage_path / study.name
    experiment.mkdir(parents=True, exist_ok=True)
    atomic_write_json(experiment / "study.json", _plain_json(study.as_dict()))
    search_alg = None
    scheduler = None
    num_samples = 1
    if study.search is not None:
        from ray.tune.search.optuna import OptunaSearch

        search_alg = OptunaSearch(seed=study.search.seed)
        scheduler = _scheduler(study, frames_of(study.eval_freq, study.algos[0]) or 50_000)
        num_samples = study.search.num_samples
    return tune.Tuner(
        trainable,
        param_space=param_space(study),
        tune_config=tune.TuneConfig(
            metric=METRIC,
            mode="max",
            search_alg=search_alg,
            scheduler=scheduler,
            num_samples=num_samples,
            trial_dirname_creator=trial_dirname,
            # one worker process per core for all its trials: torch, SB3 and the numba
            # kernels are loaded once, not once per trial (~10 s each on a busy machine)
            reuse_actors=True,
        ),
        run_config=tune.RunConfig(
            name=study.name,
            storage_path=str(storage_path),
            verbose=verbose,
            failure_config=tune.FailureConfig(max_failures=1),
            sync_config=tune.SyncConfig(sync_artifacts=True),
            checkpoint_config=tune.CheckpointConfig(num_to_keep=1),
        ),
    )


def _trial_rows(grid: Any, watch: Any, experiment: Path) -> list[dict[str, Any]]:
    """The rows of trials.csv from Tune's result grid, in its order."""
    analysis = getattr(grid, "_experiment_analysis", None)  # Tune's trial states, in the grid's order
    states: list[str | None] = [str(t.status) for t in analysis.trials] if analysis is not None else [None] * len(grid)
    ids: list[str | None] = [str(t.trial_id) for t in analysis.trials] if analysis is not None else [None] * len(grid)
    # at an interrupt Tune marks its running trials TERMINATED too: a trial is unfinished when it
    # started in this call and did not complete (or fail), or never started
    states = [
        "INTERRUPTED" if (i in watch.started and i not in watch.ended) or st == "PENDING" else st
        for i, st in zip(ids, states, strict=True)
    ]
    if len(states) != len(grid):  # Tune's trial list and its result grid describe the same trials
        raise RuntimeError(f"Tune returned {len(grid)} results for {len(states)} trials")
    return [_trial_row(grid[k], experiment, state) for k, state in enumerate(states)]


def _watcher() -> Any:
    """A Tune callback recording which trials started and which completed or failed."""
    from ray import tune

    class Watcher(tune.Callback):
        def __init__(self) -> None:
            self.started: set[str] = set()
            self.ended: set[str] = set()

        def on_trial_start(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
            self.started.add(str(trial.trial_id))

        def on_trial_complete(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
            self.ended.add(str(trial.trial_id))

        def on_trial_error(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
            self.ended.add(str(trial.trial_id))

    return Watcher()


def _plain_json(data: Any) -> Any:
    """JSON-safe plain data: tuples as lists, non-finite floats as None."""
    if isinstance(data, Mapping):
        return {str(k): _plain_json(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [_plain_json(v) for v in data]
    if isinstance(data, float) and not math.isfinite(data):
        return None
    if isinstance(data, Path):
        return str(data)
    return data


def _trial_row(result: Any, experiment: Path, state: str | None = None) -> dict[str, Any]:
    """One row of trials.csv. ``status``: finished (trained to the end), stopped (ended early by
    the scheduler), error, or unfinished (pending or running when the sweep was interrupted)."""
    metrics: dict[str, Any] = dict(result.metrics or {})
    config = trial_settings(result.config or {})
    trial_path = Path(result.path)
    scenario = Scenario.from_dict(config["scenario"]) if "scenario" in config else None
    if result.error is not None or state == "ERROR":
        status = "error"
    elif metrics.get("done_training"):
        status = "finished"
    elif state == "TERMINATED" or (state is None and metrics):
        status = "stopped"  # an early-stopping scheduler ended it
    else:
        status = "unfinished"
    run = trial_path / RUN_NAME
    return {
        "trial_id": str(metrics.get("trial_id", trial_path.name)),
        "status": status,
        "entry": config.get("entry") or "",
        "suite": config.get("suite") or "",
        "role": config.get("role") or "specialist",
        "algo": config.get("algo"),
        "seed": config.get("seed"),
        "scenario": scenario.label if scenario is not None else "",
        "overrides": json.dumps(config.get("overrides") or {}, sort_keys=True),
        METRIC: float(metrics.get(METRIC, math.nan)),
        "best_score_w": float(metrics.get("best_score_w", metrics.get(METRIC, math.nan))),
        "timesteps": int(metrics.get("timesteps", 0)),
        "wall_s": float(metrics.get("time_total_s", math.nan)),
        "node": str(metrics.get("node", "")),
        "run": os.path.relpath(run, experiment) if run.is_dir() else "",
        "path": trial_path,
    }


# ---------------------------------------------------------------------- outputs
def zoo_entry(config: TrainConfig) -> dict[str, Any]:
    """``config`` as an rl-zoo hyperparameter entry (``n_envs``, ``n_timesteps``, ``policy``,
    ``normalize`` as a ``dict(...)`` string, and the algorithm's arguments)."""
    entry: dict[str, Any] = {"n_envs": config.n_envs, "n_timesteps": config.total_timesteps, "policy": config.policy}
    if config.normalize is not None:
        args = ", ".join(f"{k}={v!r}" for k, v in config.normalize.items() if k != "gamma")
        entry["normalize"] = f"dict({args})"
    entry.update(config.hyperparams)
    return entry


def write_best_hyperparams(run_path: Path, out: Path) -> Path:
    """The run's resolved hyperparameters as a zoo file (``{env_id: entry}``) at ``out``."""
    config = TrainConfig.from_yaml(run_path / "config.yaml")
    header = f"# best trial of a frictiongym sweep ({run_path.parent.name}); rl-zoo format, usable with frictiongym train --hyperparams\n"
    return atomic_write_text(out, header + yaml.safe_dump({config.env_id: zoo_entry(config)}, sort_keys=False))


def _csv(rows: list[dict[str, Any]], columns: Sequence[str]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(columns), extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items() if k in columns})
    return buf.getvalue()


def merge_evaluations(parts: list[tuple[str, Any]]) -> Any:
    """One EvalResult of the trials' evaluations (``(trial_id, EvalResult)`` pairs): the trained
    model of each trial as agent ``<algo>[<trial_id>]``, each baseline once per scenario."""
    from ..eval.evaluate import EvalResult

    merged: dict[tuple[str, str], Any] = {}
    order: list[tuple[str, str]] = []
    for trial_id, result in parts:
        for sc in result.scenarios:
            key = (sc.scenario.key, sc.group)
            if key not in merged:
                base = pickle.loads(pickle.dumps(sc))
                base.agents = []
                merged[key] = base
                order.append(key)
            target = merged[key]
            names = {a.agent for a in target.agents}
            for agent in sc.agents:
                algo, _, where = agent.agent.partition(":")
                if where == RUN_NAME or where.endswith(f"/{RUN_NAME}"):  # the trained model (before 0.3: its path)
                    agent.agent = f"{algo}[{trial_id}]"
                if agent.agent not in names:
                    target.agents.append(agent)
                    names.add(agent.agent)
    first = parts[0][1]
    return EvalResult(
        settings=first.settings, scenarios=[merged[k] for k in order], wall_time=sum(p[1].wall_time for p in parts)
    )


def write_sweep_results(
    study: Study, experiment: Path, trials: list[dict[str, Any]], best: dict[str, Any] | None, wall_s: float
) -> list[Path]:
    """trials.csv, sweep.json, best_hyperparams.yml and (if the trials evaluated) the merged
    evaluation as ``frictiongym eval`` writes it, plus report.txt."""
    rows = [{k: v for k, v in t.items() if k != "path"} for t in trials]
    files = [atomic_write_text(experiment / "trials.csv", _csv(rows, TRIAL_COLUMNS))]
    best_row = None if best is None else {k: v for k, v in best.items() if k != "path"}
    if best is not None and (best["path"] / RUN_NAME / "config.yaml").is_file():
        files.append(write_best_hyperparams(best["path"] / RUN_NAME, experiment / "best_hyperparams.yml"))
    parts = []
    for t in trials:
        pkl = t["path"] / "eval_result.pkl"
        if t["status"] == "finished" and pkl.is_file():
            parts.append((t["trial_id"], pickle.loads(pkl.read_bytes())))
    if parts:
        from .experiment import write_evaluation

        written, table = write_evaluation(merge_evaluations(parts), experiment, figures=False)
        files += written
        files.append(atomic_write_text(experiment / "report.txt", table + "\n"))
    summary = {
        "study": _plain_json(study.as_dict()),
        "metric": METRIC,
        "mode": "max",
        "wall_s": wall_s,
        "trials": _plain_json(rows),
        "best": _plain_json(best_row),
    }
    files.append(atomic_write_json(experiment / "sweep.json", summary))
    return files
