"""Trained stable-baselines3 models as agents, with their observation normalization.

Spec: ``ALGO:PATH`` with ALGO one of ``ppo``, ``sac``, ``td3``, ``a2c``, ``ddpg``, or ``sb3:PATH``,
which reads the algorithm from the run's config (frictiongym's ``config.yaml``, rl-zoo3's
``args.yml``) or, for a bare model file, from the policy class stored in the zip. PATH is

* a run folder of ``frictiongym train``: ``model.zip`` + ``vecnormalize.pkl`` + ``config.yaml``;
* a run folder of rl-zoo3 (``logs/<algo>/<ENV>_<n>``): ``<ENV>.zip`` (or ``best_model.zip`` when
  the final model is absent), statistics in ``<ENV>/vecnormalize.pkl``, config in
  ``<ENV>/config.yml`` and ``<ENV>/args.yml``; ENV is the env id with ``/`` replaced by ``-``
  (``frictiongym/FrictionDamperIdeal-v0`` -> ``frictiongym-FrictionDamperIdeal-v0``, the
  ``huggingface_sb3.EnvironmentName`` convention rl-zoo3 uses); the ``<ENV>`` sub-folder itself
  is accepted too;
* a model file ``NAME.zip``.

Normalization statistics are looked up, first found wins: the explicit ``vecnormalize`` argument
(``frictiongym eval --vecnormalize PATH``); next to the model, the name with ``model`` replaced by
``vecnormalize`` (frictiongym: ``model.zip`` -> ``vecnormalize.pkl``, ``best_model.zip`` ->
``best_vecnormalize.pkl``, ``model_1000_steps.zip`` -> ``vecnormalize_1000_steps.pkl``); SB3's
checkpoint naming (``rl_model_1000_steps.zip`` -> ``rl_model_vecnormalize_1000_steps.pkl``);
rl-zoo3's ``<ENV>/vecnormalize.pkl``; ``vec_normalize.pkl`` (the SB3 documentation's example)
and ``vecnormalize.pkl`` in the model's folder.

When statistics are missing: if the run's config says the model was trained with observation
normalization (frictiongym ``normalize``, rl-zoo3 ``normalize``), loading fails with a one-line
ValueError (its scores would be wrong, e.g. 22.1 W instead of 24.4 W for one zoo model): pass
``--vecnormalize PATH``. A bare model file without a config cannot tell: it is evaluated on the
raw observations and the agent's ``warning`` says that no statistics were found.

Refused with a one-line ValueError: a model whose action space is not ``Box`` of shape ``(1,)``
or whose observation space is not a 1-D ``Box``; a prefix that contradicts the algorithm in the
config; a model trained on the other actuator (piezo volts vs ideal newtons, from the config's env
id and keywords) than the scenario it is asked to act in (:meth:`SB3ModelAgent.check_scenario`).

The statistics are applied exactly as at training, through the unpickled ``VecNormalize``
object's own ``normalize_obs`` (frozen, never updated by evaluation). Reward normalization does
not affect actions and is ignored. torch and stable-baselines3 are imported only when a model is
loaded (the core install has neither). Unpickling runs code from the file: load only run folders
you trust.
"""

from __future__ import annotations

import json
import pickle
import re
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.config_files import TRAIN_CONFIG, load_config
from ..envs.scenario import Scenario
from ..envs.userfiles import load_user_data
from .base import Agent, AgentDoesNotFit
from .frame_stack import stack_observations

#: Spec prefixes and the classes they load: stable-baselines3's, and sb3-contrib's RecurrentPPO
#: under rl-baselines3-zoo's name ``ppo_lstm``.
ALGORITHMS = {
    "ppo": "PPO",
    "sac": "SAC",
    "td3": "TD3",
    "a2c": "A2C",
    "ddpg": "DDPG",
    "ppo_lstm": "sb3_contrib.RecurrentPPO",
}
#: The prefix that reads the algorithm from the run (config or model file).
AUTO_ALGO = "sb3"
MODEL_FILE = "model.zip"
STATS_FILE = "vecnormalize.pkl"
SB3_DOCS_STATS_FILE = "vec_normalize.pkl"
FRICTIONGYM_CONFIG = "config.yaml"
ZOO_CONFIG = "config.yml"
ZOO_ARGS = "args.yml"
ZOO_BEST = "best_model.zip"
_SB3_CHECKPOINT = re.compile(r"^(?P<prefix>.+)_(?P<steps>\d+)_steps$")


def zoo_env_name(env_id: str) -> str:
    """rl-zoo3's file name of an env id (``huggingface_sb3.EnvironmentName``): ``/`` -> ``-``,
    a ``module:`` prefix dropped."""
    name = env_id.replace("/", "-")
    return name.split(":", 1)[1] if name.count(":") == 1 else name


@dataclass
class ModelSource:
    """Where a model and its statistics are, and what its run recorded."""

    model: Path
    stats: Path | None = None
    layout: str = "file"  # "frictiongym", "rl-zoo3" or "file"
    config: Path | None = None
    algo: str | None = None
    env_id: str | None = None
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    #: whether the run normalized observations (None: unknown, a bare model file)
    normalized: bool | None = None
    #: observations stacked by the run (rl-zoo ``frame_stack``; 1: none)
    frame_stack: int = 1


# ---------------------------------------------------------------------------- configs
def _safe_yaml(path: Path) -> Any:
    """An rl-zoo3 run file (``args.yml``, ``config.yml``): YAML with the safe loader plus
    rl-zoo3's ``!!python/object/apply:collections.OrderedDict`` (read as a plain dict; no other
    unsafe tag)."""
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    def ordered_dict(loader: yaml.SafeLoader, node: yaml.Node) -> dict[str, Any]:
        pairs = loader.construct_sequence(node, deep=True)
        items = pairs[0] if len(pairs) == 1 and isinstance(pairs[0], list) else pairs
        return {str(k): v for k, v in items}

    Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict", ordered_dict)
    return load_user_data(path, "run config", loader=Loader)


def _normalizes_obs(value: Any) -> bool:
    """Whether a zoo/frictiongym ``normalize`` entry normalizes observations."""
    if isinstance(value, str):
        text = value.replace(" ", "")
        if text.lower() in ("false", "none", ""):
            return False
        return "norm_obs=False" not in text
    if isinstance(value, dict):
        return bool(value.get("norm_obs", True))
    return bool(value)


def _read_frictiongym_config(source: ModelSource, path: Path) -> None:
    # the one reader of a run's config.yaml (keys and types, errors naming file, line and key), as
    # resume reads it (TrainConfig.from_yaml); rl-zoo3's own files keep _safe_yaml
    data = load_config(path, TRAIN_CONFIG).data
    source.layout, source.config = "frictiongym", path
    source.algo = str(data["algo"]).lower() if data.get("algo") else None
    scenario = data.get("scenario")
    if isinstance(scenario, dict):  # frictiongym >= 0.2: the Scenario.to_dict of the run
        kw = dict(scenario)
        source.env_id = str(kw.pop("env_id")) if kw.get("env_id") else None
        kw.pop("name", None)
        source.env_kwargs = kw
    else:  # 0.1.0 run folders
        source.env_id = str(data["env_id"]) if data.get("env_id") else None
        source.env_kwargs = dict(data.get("env_kwargs") or {})
    source.normalized = data.get("normalize") is not None and _normalizes_obs(data.get("normalize"))
    source.frame_stack = int(data.get("frame_stack") or 1)


def _read_zoo_config(source: ModelSource, params_dir: Path) -> None:
    source.layout = "rl-zoo3"
    args_file, config_file = params_dir / ZOO_ARGS, params_dir / ZOO_CONFIG
    if args_file.is_file():
        args = _safe_yaml(args_file)
        if isinstance(args, dict):
            source.config = args_file
            source.algo = str(args["algo"]).lower() if args.get("algo") else None
            source.env_id = str(args["env"]) if args.get("env") else None
            source.env_kwargs = dict(args.get("env_kwargs") or {})
    if config_file.is_file():
        hp = _safe_yaml(config_file)
        if isinstance(hp, dict):
            source.config = source.config or config_file
            source.normalized = _normalizes_obs(hp.get("normalize", False))
            source.frame_stack = int(hp.get("frame_stack") or 1)
    if source.env_id is None and source.config is None:
        source.layout = "file"


def _zoo_params_dir(folder: Path, stem: str | None = None) -> Path | None:
    """The rl-zoo3 ``<ENV>`` sub-folder of a run folder (named ``stem`` if given)."""
    candidates = [folder / stem] if stem else sorted(p for p in folder.iterdir() if p.is_dir())
    for d in candidates:
        if d.is_dir() and ((d / ZOO_ARGS).is_file() or (d / ZOO_CONFIG).is_file()):
            return d
    return None


# ---------------------------------------------------------------------------- paths
def _stats_candidates(model: Path, source: ModelSource) -> list[Path]:
    folder, stem = model.parent, model.stem
    out: list[Path] = []
    if "model" in stem:
        out.append(folder / (stem.replace("model", "vecnormalize") + ".pkl"))
    m = _SB3_CHECKPOINT.match(stem)
    if m:
        out.append(folder / f"{m['prefix']}_vecnormalize_{m['steps']}_steps.pkl")
    zoo = folder / stem
    if zoo.is_dir():
        out.append(zoo / STATS_FILE)
    if source.env_id:
        out.append(folder / zoo_env_name(source.env_id) / STATS_FILE)
    params_dir = _zoo_params_dir(folder) if folder.is_dir() else None
    if params_dir is not None:
        out.append(params_dir / STATS_FILE)
    out += [folder / SB3_DOCS_STATS_FILE, folder / STATS_FILE]
    return out


def _read_run_config(model: Path, source: ModelSource) -> None:
    """Fill ``source`` from the config of the run that holds ``model`` (if any)."""
    folder = model.parent
    for cfg in (folder / FRICTIONGYM_CONFIG, folder.parent / FRICTIONGYM_CONFIG):
        if cfg.is_file():
            _read_frictiongym_config(source, cfg)
            return
    params_dir = _zoo_params_dir(folder, model.stem) or _zoo_params_dir(folder)
    if params_dir is not None:
        _read_zoo_config(source, params_dir)


def locate_model(path: str | Path, vecnormalize: str | Path | None = None) -> ModelSource:
    """The model file, its statistics and its run's record for a run folder or a model file."""
    p = Path(path).expanduser()
    if p.is_dir():
        if not (p / MODEL_FILE).is_file() and _zoo_params_dir(p.parent, p.name) == p:
            p = p.parent  # the zoo's <ENV> sub-folder: its run folder holds the model
        model = p / MODEL_FILE
        if not model.is_file():
            params_dir = _zoo_params_dir(p)
            zoo_model = None if params_dir is None else p / f"{params_dir.name}.zip"
            if zoo_model is not None and zoo_model.is_file():
                model = zoo_model
            elif params_dir is not None and (p / ZOO_BEST).is_file():
                model = p / ZOO_BEST
            else:
                raise FileNotFoundError(
                    f"run folder {p} has no {MODEL_FILE} (frictiongym: {MODEL_FILE} and {STATS_FILE}; "
                    f"rl-zoo3: <ENV>.zip and <ENV>/{ZOO_ARGS}) "
                )
    else:
        if not p.is_file():
            if p.with_suffix(".zip").is_file():
                p = p.with_suffix(".zip")
            else:
                raise FileNotFoundError(
                    f"no trained model at {p} (expected a run folder with {MODEL_FILE}, an rl-zoo3 run folder, or a .zip file)"
                )
        model = p
    source = ModelSource(model=model)
    _read_run_config(model, source)
    if vecnormalize is not None:
        stats = Path(vecnormalize).expanduser()
        if not stats.is_file():
            raise FileNotFoundError(f"--vecnormalize {stats}: no such file")
        source.stats = stats
    else:
        source.stats = next((c for c in _stats_candidates(model, source) if c.is_file()), None)
    return source


def resolve_model_paths(path: str | Path) -> tuple[Path, Path | None]:
    """``(model .zip, VecNormalize .pkl or None)`` for a run folder or a model file."""
    s = locate_model(path)
    return s.model, s.stats


def load_vecnormalize(path: str | Path) -> Any:
    """The saved ``VecNormalize`` (without its env) from ``path``."""
    from stable_baselines3.common.vec_env import VecNormalize

    try:
        with open(path, "rb") as fh:
            vn = pickle.load(fh)  # a run folder the user named (see the module docstring)
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, IndexError, ValueError) as exc:
        # a truncated or damaged file: name it (pickle's own message names no file)
        raise ValueError(
            f"VecNormalize statistics {str(path)!r} are unreadable ({type(exc).__name__}: {str(exc)[:200]}); "
            "the file is damaged or truncated"
        ) from None
    if not isinstance(vn, VecNormalize):
        raise ValueError(f"{path} does not hold VecNormalize statistics (got {type(vn).__name__})")
    vn.training = False
    return vn


def algorithm_of_zip(path: str | Path) -> str | None:
    """The spec prefix that loads the SB3 model file ``path``, read from its stored policy class
    (actor-critic: ``ppo`` if it has PPO's ``clip_range``, else ``a2c``; ``td3`` for TD3 and DDPG,
    which share their policy and load alike); None if unknown."""
    try:
        with zipfile.ZipFile(path) as zf:
            data = json.loads(zf.read("data"))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):
        return None
    policy = data.get("policy_class")
    module = str(policy.get("__module__", "")) if isinstance(policy, dict) else ""
    for key, algo in (
        ("sb3_contrib.common.recurrent.", "ppo_lstm"),
        ("stable_baselines3.sac.", "sac"),
        ("stable_baselines3.td3.", "td3"),
        ("stable_baselines3.common.policies", "ppo"),
    ):
        if module.startswith(key):
            return "a2c" if algo == "ppo" and "clip_range" not in data else algo
    return None


def algorithm_class(algo: str) -> Any:
    """The class of the spec prefix ``algo`` (stable-baselines3's, or sb3-contrib's for ``ppo_lstm``)."""
    import importlib

    if algo not in ALGORITHMS:
        raise ValueError(f"algorithm must be one of {', '.join(ALGORITHMS)}, got {algo!r}")
    module, _, name = ALGORITHMS[algo].rpartition(".")
    try:
        return getattr(importlib.import_module(module or "stable_baselines3"), name)
    except ImportError as exc:
        raise ValueError(
            f"{algo} needs {module or 'stable_baselines3'} (pip install 'frictiongym[train]'): {exc}"
        ) from None


def load_sb3_model(algo: str, path: str | Path, **kwargs: Any) -> Any:
    """``<ALGO>.load(path, **kwargs)``; a damaged file or a model of another algorithm gives a
    one-line ValueError (SB3 itself raises AssertionError, KeyError, AttributeError ... there)."""
    cls = algorithm_class(algo)
    try:
        return cls.load(str(path), **kwargs)
    except (AssertionError, KeyError, AttributeError, RuntimeError, TypeError, zipfile.BadZipFile, EOFError) as exc:
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise ValueError(f"cannot load the {algo} model {str(path)!r} ({type(exc).__name__}: {detail})") from None


def trained_actuator(env_id: str | None, env_kwargs: dict[str, Any]) -> str | None:
    """``"piezo"`` or ``"ideal"``: the actuator of the scenario a model was trained on, from its
    env id and keywords (through :meth:`Scenario.from_env_id`); None when the id is not a
    frictiongym one or the keywords do not make a scenario."""
    if not env_id:
        return None
    try:
        return Scenario.from_env_id(env_id, **dict(env_kwargs or {})).params.actuator
    except (TypeError, ValueError):
        return None


def trained_observation(env_id: str | None, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The observation keywords (:meth:`Scenario.observation_options`) of the scenario a model
    was trained on; empty when its id and keywords do not make a frictiongym scenario."""
    if not env_id:
        return {}
    try:
        return Scenario.from_env_id(env_id, **dict(env_kwargs or {})).observation_options()
    except (TypeError, ValueError):
        return {}


UNITS = {"piezo": "piezo stacks, volts", "ideal": "ideal actuator, newtons"}


# ---------------------------------------------------------------------------- agents
class SB3ModelAgent(Agent):
    """An SB3 model (in memory) behind the common ``predict``, with optional frozen VecNormalize
    statistics and observation stacking (``frame_stack`` frames, as ``VecFrameStack`` at
    training); ``deterministic`` is passed through (the evaluation uses ``deterministic=True``).
    A recurrent model (``ppo_lstm``) keeps its LSTM state in the ``state`` that ``predict``
    returns, reset where ``episode_start`` is set."""

    name = "sb3"

    def __init__(
        self, model: Any, vecnormalize: Any = None, name: str = "sb3", spec: str | None = None, frame_stack: int = 1
    ) -> None:
        check_spaces(model, spec or name)
        self.model = model
        self.vecnormalize = vecnormalize
        self.name = name
        self.spec = spec or name
        self.actuator: str | None = None
        self.env_id: str | None = None
        shape = self.model.observation_space.shape
        width = int(shape[0]) if shape else 0
        if not isinstance(frame_stack, int) or frame_stack < 1 or width % frame_stack:
            raise ValueError(
                f"{self.spec}: frame_stack must be an integer >= 1 dividing the model's observation size {width}, "
                f"got {frame_stack!r}"
            )
        self.frame_stack = frame_stack
        #: size of one env observation (the model sees ``frame_stack`` of them side by side)
        self.obs_dim = width // frame_stack
        #: the observation keywords of the training scenario (Scenario.observation_options)
        self.obs_options: dict[str, Any] = {}

    def observation_options(self) -> dict[str, Any]:
        return dict(self.obs_options)

    def check_scenario(self, scenario: Scenario) -> None:
        """:class:`AgentDoesNotFit` (one line) if the model was trained on the other actuator than
        ``scenario``'s, or on observations of another size (``scenario`` observed with the
        training run's observation options, :meth:`observation_options`)."""
        params = scenario.params
        try:
            observed = scenario.replace(**self.obs_options) if self.obs_options else scenario
        except ValueError as exc:
            raise AgentDoesNotFit(
                f"{self.spec} observes {self.obs_options}, which {scenario.label} cannot give: {exc}"
            ) from None
        if observed.obs_size != self.obs_dim:
            raise AgentDoesNotFit(
                f"{self.spec} was trained on observations of size {self.obs_dim}; {scenario.label} gives "
                f"{observed.obs_size} (full_state={scenario.full_state}, {self.obs_options or 'default observation'})"
            )
        if self.actuator is not None and params.actuator != self.actuator:
            raise AgentDoesNotFit(
                f"{self.spec} was trained on {self.env_id} ({UNITS.get(self.actuator, self.actuator)}) and cannot "
                f"act in a scenario with the {UNITS.get(params.actuator, params.actuator)}"
            )

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Observations as the policy saw them at training (float32)."""
        o = np.asarray(obs, dtype=np.float32)
        if self.vecnormalize is not None:
            o = np.asarray(self.vecnormalize.normalize_obs(o), dtype=np.float32)
        return o

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation)
        if obs.ndim not in (1, 2) or obs.shape[-1] != self.obs_dim:
            raise ValueError(f"{self.spec} was trained on observations of size {self.obs_dim}, got shape {obs.shape}")
        x = self.normalize(obs)
        if self.frame_stack == 1:
            actions, state = self.model.predict(
                x, state=state, episode_start=episode_start, deterministic=deterministic
            )
            return np.clip(np.asarray(actions, dtype=np.float32), -1.0, 1.0), state
        stack, inner = state if state is not None else (None, None)
        single = x.ndim == 1
        stack = stack_observations(x.reshape(1, -1) if single else x, stack, episode_start, self.frame_stack)
        actions, inner = self.model.predict(
            stack[0] if single else stack, state=inner, episode_start=episode_start, deterministic=deterministic
        )
        return np.clip(np.asarray(actions, dtype=np.float32), -1.0, 1.0), (stack, inner)


def check_spaces(model: Any, label: str) -> None:
    """ValueError (one line) unless the model acts with ``Box`` (1,) on a 1-D ``Box`` observation."""
    from gymnasium import spaces

    act, obs = getattr(model, "action_space", None), getattr(model, "observation_space", None)
    if not (isinstance(act, spaces.Box) and act.shape == (1,)):
        raise ValueError(f"{label}: the model's action space is {act}, the env's is Box(-1.0, 1.0, (1,), float32)")
    if not (isinstance(obs, spaces.Box) and len(obs.shape) == 1):
        raise ValueError(f"{label}: the model's observation space is {obs}, the env's is a 1-D Box")


class SB3Agent(SB3ModelAgent):
    """A trained SB3 model loaded from a run folder or file (see the module docstring)."""

    def __init__(
        self, algo: str, path: str | Path, device: str = "cpu", vecnormalize: str | Path | None = None
    ) -> None:
        if algo not in ALGORITHMS and algo != AUTO_ALGO:
            raise ValueError(f"algorithm must be one of {', '.join([*ALGORITHMS, AUTO_ALGO])}, got {algo!r}")
        try:
            import stable_baselines3 as sb3
        except ImportError as exc:  # pragma: no cover - the core install
            raise ValueError(
                f"{algo}:PATH needs stable-baselines3 and torch (pip install 'frictiongym[train]'): {exc}"
            ) from exc
        del sb3  # imported above only to give a clear message where it is missing
        spec = f"{algo}:{path}"
        source = locate_model(path, vecnormalize)
        run_algo = source.algo if source.algo in ALGORITHMS else None
        if algo == AUTO_ALGO:
            chosen = run_algo or algorithm_of_zip(source.model)
            if chosen is None:
                raise ValueError(
                    f"{spec}: cannot tell the algorithm of {source.model} (no run config); name it, e.g. ppo:{path}"
                )
        else:
            if run_algo is not None and run_algo != algo:
                raise ValueError(
                    f"{spec}: the run was trained with {run_algo} ({source.config}); use {run_algo}:{path} or sb3:{path}"
                )
            chosen = algo
        if source.stats is None and source.normalized:
            raise ValueError(
                f"{spec}: the run normalized its observations ({source.config}) but no statistics were found "
                f"(looked for {', '.join(sorted({c.name for c in _stats_candidates(source.model, source)}))}); "
                f"pass --vecnormalize PATH"
            )
        model = load_sb3_model(chosen, source.model, device=device)
        stats = load_vecnormalize(source.stats) if source.stats is not None else None
        super().__init__(model, stats, name=chosen, spec=spec, frame_stack=source.frame_stack)
        self.algo = chosen
        self.source = source
        self.model_path = source.model
        self.stats_path = source.stats
        self.env_id = source.env_id
        self.actuator = trained_actuator(source.env_id, source.env_kwargs)
        self.obs_options = trained_observation(source.env_id, source.env_kwargs)
        if source.stats is None and source.normalized is None:
            self.warning = (
                f"no VecNormalize statistics found for {source.model.name}; evaluated on raw observations "
                f"(pass --vecnormalize PATH if it was trained with VecNormalize)"
            )
        if stats is not None and getattr(stats, "observation_space", None) is not None:
            if stats.observation_space.shape != (self.obs_dim,):
                raise ValueError(
                    f"{spec}: the statistics {source.stats} are for observations of shape "
                    f"{stats.observation_space.shape}, the model's are {model.observation_space.shape}"
                    + (f" ({self.frame_stack} stacked frames)" if self.frame_stack > 1 else "")
                )

    def describe(self) -> dict[str, Any]:
        return {
            **super().describe(),
            "model": str(self.model_path),
            "vecnormalize": None if self.stats_path is None else str(self.stats_path),
            "layout": self.source.layout,
            "trained_on": self.env_id,
            "observation": self.observation_options(),
        }
