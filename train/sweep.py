"""Sweeps on Ray Tune: study files, one training per trial, Optuna search, results as ``eval``'s.

A *study* (a YAML file, :func:`load_study`) is scenarios x algorithms x seeds x a
hyperparameter grid, or an Optuna search space. :func:`run_study` runs every combination as a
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
from dataclasses import dataclass, field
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
EVALUATE_KEYS = ("agents", "seeds", "episodes", "episode_duration", "transient", "quick")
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

    def as_dict(self) -> dict[str, Any]:
        return {
            "agents": list(self.agents),
            "seeds": list(self.seeds),
            "episodes": self.episodes,
            "episode_duration": self.episode_duration,
            "transient": self.transient,
            "quick": self.quick,
        }


@dataclass(frozen=True)
class Study:
    """A parsed study file (see the module docstring and README "Sweeps on Ray")."""

    name: str
    scenarios: tuple[Scenario, ...]
    algos: tuple[str, ...] = ("ppo",)
    seeds: tuple[int, ...] = (0,)
    timesteps: int | None = None
    n_envs: int | None = None
    eval_freq: int | None = None
    eval_episodes: int | None = None
    #: zoo entries by algo, then env id (from the study's ``hyperparams`` file or mapping); empty: packaged files
    zoo: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    grid: dict[str, list[Any]] = field(default_factory=dict)
    search: SearchSpec | None = None
    evaluate: EvaluateSpec | None = None
    suite: str | None = None

    @property
    def n_trials(self) -> int:
        """Trials of a grid study (a search runs ``search.num_samples``)."""
        if self.search is not None:
            return self.search.num_samples
        n = len(self.scenarios) * len(self.algos) * len(self.seeds)
        for values in self.grid.values():
            n *= len(values)
        return n

    def as_dict(self) -> dict[str, Any]:
        """Plain data (scenarios as :meth:`Scenario.to_dict`)."""
        return {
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
        return Scenario.from_env_id(entry)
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
    )


def _at(lines: Mapping[Any, int] | None, *keys: Any) -> str:
    """``, line N`` of the entry ``keys`` of a study file, where known (else empty)."""
    line = (lines or {}).get(keys)
    return "" if line is None else f", line {line}"


def study_from_dict(
    data: Mapping[str, Any], source: str = "<dict>", base: Path | None = None, lines: Mapping[Any, int] | None = None
) -> Study:
    """A :class:`Study` from a study file's mapping (errors name ``source``, the key and, from
    ``lines`` (:attr:`frictiongym.envs.config_files.ConfigFile.lines`), a scenario's line)."""
    check_config(data, STUDY_FILE, source)
    name = str(data.get("name") or (Path(source).stem if source != "<dict>" else "study"))
    if not name.replace("-", "").replace("_", "").replace(".", "").isalnum():
        raise ValueError(f"{source}: name must be letters, digits, '-', '_' or '.', got {name!r}")
    if ("scenarios" in data) == ("suite" in data):
        raise ValueError(
            f"{source}: give scenarios (env ids or Scenario dicts) or suite (a suite name or file), one of them"
        )
    suite = None
    if "suite" in data:
        from ..eval.suites import load_suite

        suite_ref = str(data["suite"])
        if base is not None and not Path(suite_ref).is_absolute() and (base / suite_ref).is_file():
            suite_ref = str(base / suite_ref)
        loaded = load_suite(suite_ref)
        scenarios = tuple(loaded.scenarios)
        suite = loaded.name
    else:
        entries = data["scenarios"]
        if not isinstance(entries, list) or not entries:
            raise ValueError(f"{source}: scenarios must be a non-empty list")
        scenarios = tuple(
            _scenario(e, f"{source}{_at(lines, 'scenarios', i)}: scenarios[{i}]") for i, e in enumerate(entries)
        )
    for i, sc in enumerate(scenarios):
        if sc.env_id is None:
            raise ValueError(f"{source}: scenarios[{i}] must come from a registered env id")
    algos = data.get("algos", ["ppo"])
    if isinstance(algos, str):
        algos = [algos]
    if not isinstance(algos, list) or not algos:
        raise ValueError(f"{source}: algos must be a non-empty list")
    for a in algos:
        check_algo(str(a))
    seeds = data.get("seeds", [0])
    if isinstance(seeds, int):
        seeds = [seeds]
    if (
        not isinstance(seeds, list)
        or not seeds
        or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds)
    ):
        raise ValueError(f"{source}: seeds must be a list of integers >= 0")
    grid = data.get("grid") or {}
    if not isinstance(grid, Mapping) or not all(isinstance(v, list) and v for v in grid.values()):
        raise ValueError(f"{source}: grid must map hyperparameters to non-empty lists of values")
    for a in algos:
        check_hyperparameter_names(str(a), [str(k) for k in grid], f"{source}: grid")
    search = None if data.get("search") is None else _search(data["search"], source)
    if search is not None:
        if grid:
            raise ValueError(f"{source}: give a grid or a search, not both")
        if len(scenarios) != 1 or len(algos) != 1 or len(seeds) != 1:
            raise ValueError(
                f"{source}: a search tunes one scenario, one algo and one seed (it has {len(scenarios)}, {len(algos)}, {len(seeds)})"
            )
    return Study(
        name=name,
        scenarios=scenarios,
        algos=tuple(str(a) for a in algos),
        seeds=tuple(int(s) for s in seeds),
        timesteps=_int(data, "timesteps", source),
        n_envs=_int(data, "n_envs", source),
        eval_freq=_int(data, "eval_freq", source),
        eval_episodes=_int(data, "eval_episodes", source),
        zoo=_zoo(data.get("hyperparams"), [str(a) for a in algos], base, source),
        grid={str(k): list(v) for k, v in grid.items()},
        search=search,
        evaluate=_evaluate(data.get("evaluate"), source),
        suite=suite,
    )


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


def load_study(path: str | Path) -> Study:
    """The study of a YAML file (relative ``hyperparams``/``suite`` paths resolve against its folder)."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"study file {str(p)!r} does not exist")
    # the one config loader: keys and types checked, errors with file, line and key
    file = load_config(p, STUDY_FILE)
    return study_from_dict(file.data, str(p), p.parent, file.lines)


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
    from ..agents.cache import TuningCache
    from ..eval.defaults import DEFAULT_EPISODE_DURATION, DEFAULT_TRANSIENT
    from ..eval.evaluate import EvalSettings
    from .experiment import evaluate_agents, write_evaluation

    settings = EvalSettings(
        seeds=tuple(spec["seeds"]),
        episodes=int(spec["episodes"]),
        episode_duration=float(spec.get("episode_duration") or DEFAULT_EPISODE_DURATION),
        transient=float(spec.get("transient") or DEFAULT_TRANSIENT),
        quick=bool(spec.get("quick", True)),
    )
    agents = [f"{config['algo']}:{run_path}", *spec["agents"]]
    scenarios = [Scenario.from_dict(config["scenario"])]
    trained_config = TrainConfig.from_yaml(run_path / "config.yaml")
    result = evaluate_agents(agents, scenarios, settings, trained_config, TuningCache(folder / "cache"), quiet=True)
    (folder / "eval_result.pkl").write_bytes(pickle.dumps(result))
    write_evaluation(result, folder / "eval", figures=False)
    trained = result.scenarios[0].agents[0]
    return {"eval_score_w": trained.power.mean, "eval_ratio_best_constant": trained.ratio_best_constant.mean}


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
        "scenario": axis([s.to_dict() for s in study.scenarios]),
        "algo": axis(list(study.algos)),
        "seed": axis(list(study.seeds)),
        "overrides": overrides,
        # JSON text: env ids hold a "/", which Tune's search algorithms read as a nesting delimiter
        "zoo_by_algo": json.dumps(study.zoo, sort_keys=True),
        "timesteps": study.timesteps,
        "n_envs": study.n_envs,
        "eval_freq": study.eval_freq,
        "eval_episodes": study.eval_episodes,
        "evaluate": None if study.evaluate is None else study.evaluate.as_dict(),
    }
    return space


def _trainable(config: dict[str, Any]) -> None:
    """:func:`run_trial` with the trial's algo picking its zoo entries."""
    cfg = dict(config)
    cfg["zoo"] = json.loads(cfg.pop("zoo_by_algo", None) or "{}").get(cfg["algo"], {})
    run_trial(cfg)


def _scheduler(study: Study, eval_freq: int) -> Any:
    from ray.tune.schedulers import ASHAScheduler, MedianStoppingRule

    assert study.search is not None
    grace = study.search.grace_period or 2 * eval_freq
    if study.search.scheduler == "asha":
        max_t = study.timesteps or 10**9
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
        scheduler = _scheduler(study, study.eval_freq or 50_000)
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
    config = dict(result.config or {})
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
            for i, agent in enumerate(sc.agents):
                if i == 0:  # the trained model (its spec names the worker's local run folder)
                    agent.agent = f"{agent.agent.split(':')[0]}[{trial_id}]"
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
