"""The training configuration: rl-baselines3-zoo hyperparameter files and the resolved run config.

Hyperparameter files use the rl-baselines3-zoo format (``hyperparams/<algo>.yml``): top-level
keys are env ids, each mapping to the zoo's keys (``n_envs``, ``n_timesteps``, ``policy``,
``normalize``, ``policy_kwargs`` as a ``"dict(...)"`` string, ``lin_<x>`` linear schedules)
plus the algorithm's constructor arguments, so the same file works with
``python -m rl_zoo3.train --conf-file``. The package ships tuned defaults for every
registered id in ``train/hyperparams``.

A :class:`TrainConfig` is the fully resolved configuration of one run; it is written to the
run folder (``config.yaml``) and is all ``--resume`` needs to rebuild the run.
"""

from __future__ import annotations

import ast
import copy
import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from ..envs.config_files import TRAIN_CONFIG, load_config
from ..envs.scenario import Scenario
from ..envs.userfiles import load_user_data

#: Algorithms ``frictiongym train`` knows: stable-baselines3's PPO, SAC, TD3 and sb3-contrib's
#: RecurrentPPO (an LSTM policy) under rl-baselines3-zoo's name ``ppo_lstm``.
ALGOS = ("ppo", "sac", "td3", "ppo_lstm")
#: Devices accepted by ``--device`` (torch's ``"auto"`` picks CUDA when present).
DEVICES = ("cpu", "auto")
#: Zoo keys that are not constructor arguments of the algorithm.
ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "frame_stack")
#: Most observations stacked for the policy (50 ms of history at 2 kHz; beyond that a recurrent
#: policy, ``ppo_lstm``, is the tool).
FRAME_STACK_MAX = 100
#: n_steps of the on-policy algorithms where the hyperparameters give none (SB3's defaults):
#: they collect whole rollouts of n_steps x n_envs frames, so a budget rounds up to one
ON_POLICY_N_STEPS = {"ppo": 2048, "a2c": 5, "ppo_lstm": 128}
#: Zoo keys this trainer does not implement (Gym wrappers, custom callbacks).
UNSUPPORTED_ZOO_KEYS = ("env_wrapper", "vec_env_wrapper", "callback", "monitor_kwargs")
#: Offset of the held-out evaluation seeds from the training seed: copy i of the training env
#: is seeded ``seed + i`` (< seed + 10_000 for any practical ``n_envs``), so evaluation
#: episodes never replay a training episode's initial draw.
EVAL_SEED_OFFSET = 10_000
#: Largest training seed (see :attr:`TrainConfig.seed`).
MAX_SEED = 2**31 - 1


def packaged_hyperparams_path(algo: str) -> Path:
    """The tuned zoo-format file shipped for ``algo`` (``train/hyperparams/<algo>.yml``)."""
    check_algo(algo)
    return Path(str(resources.files("frictiongym.train").joinpath("hyperparams").joinpath(f"{algo}.yml")))


def resolve_hyperparams_file(name: str | Path, beside: str | Path | None = None) -> Path:
    """A hyperparameter file named by a suite: ``name`` as a path (relative to the folder
    ``beside``, the suite file's), else a file of that name shipped in ``train/hyperparams``;
    FileNotFoundError naming both places otherwise."""
    path = Path(name)
    candidates = [path] if path.is_absolute() else ([Path(beside) / path] if beside is not None else []) + [path]
    packaged = Path(str(resources.files("frictiongym.train").joinpath("hyperparams").joinpath(path.name)))
    for c in [*candidates, packaged]:
        if c.is_file():
            return c
    raise FileNotFoundError(
        f"hyperparameter file {str(name)!r} is neither at {', '.join(str(c) for c in candidates)} "
        f"nor packaged ({packaged.parent})"
    )


def check_algo(algo: str) -> str:
    if algo not in ALGOS:
        raise ValueError(f"--algo must be one of {', '.join(ALGOS)}, got {algo!r}")
    return algo


def check_env_id(env_id: str) -> str:
    """``env_id`` if it is a registered frictiongym id, else a ValueError listing them."""
    from ..envs.registration import ENV_IDS

    if env_id not in ENV_IDS:
        raise ValueError(f"--env must be one of {', '.join(ENV_IDS)}, got {env_id!r}")
    return env_id


def load_hyperparams(algo: str, env_id: str, path: str | Path | None = None) -> dict[str, Any]:
    """The zoo-format hyperparameters of ``env_id`` from ``path`` (default: the packaged file).

    Raises ValueError when the file is not a mapping of env ids or lacks ``env_id``."""
    check_algo(algo)
    source = packaged_hyperparams_path(algo) if path is None else Path(path)
    if not source.is_file():
        raise FileNotFoundError(f"--hyperparams file {str(source)!r} does not exist")
    data = load_user_data(source, "--hyperparams file")
    if not isinstance(data, dict):
        raise ValueError(f"--hyperparams file {str(source)!r} must map env ids to hyperparameters (rl-zoo format)")
    if env_id not in data:
        raise ValueError(
            f"--hyperparams file {str(source)!r} has no entry for {env_id!r} (it has: {', '.join(map(str, data))})"
        )
    entry = data[env_id]
    if not isinstance(entry, dict):
        raise ValueError(f"--hyperparams entry {env_id!r} in {str(source)!r} must be a mapping")
    bad = [k for k in entry if k in UNSUPPORTED_ZOO_KEYS]
    if bad:
        raise ValueError(f"--hyperparams keys {bad} are rl-zoo wrapper options that frictiongym train does not support")
    return copy.deepcopy(entry)


# ---------------------------------------------------------------------- zoo value syntax
def _torch_namespace() -> dict[str, Any]:
    import torch

    return {"nn": torch.nn, "th": torch, "torch": torch}


def _safe_value(node: ast.AST, names: Mapping[str, Any]) -> Any:
    """Evaluate literals, ``dict(k=v)``, lists/tuples/dicts and dotted names like ``nn.ReLU``."""
    if isinstance(node, ast.Constant):
        return node.value
    if isinstance(node, (ast.List, ast.Tuple)):
        items = [_safe_value(e, names) for e in node.elts]
        return items if isinstance(node, ast.List) else tuple(items)
    if isinstance(node, ast.Dict):
        return {
            _safe_value(k, names): _safe_value(v, names)
            for k, v in zip(node.keys, node.values, strict=True)
            if k is not None
        }
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return -_safe_value(node.operand, names)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict" and not node.args:
        return {kw.arg: _safe_value(kw.value, names) for kw in node.keywords if kw.arg is not None}
    if isinstance(node, ast.Attribute):
        return getattr(_safe_value(node.value, names), node.attr)
    if isinstance(node, ast.Name):
        if node.id in names:
            return names[node.id]
        if node.id in ("True", "False", "None"):
            return {"True": True, "False": False, "None": None}[node.id]
    raise ValueError(f"unsupported expression {ast.unparse(node)!r}")


def parse_zoo_expression(value: Any, key: str) -> Any:
    """A zoo string value such as ``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"`` as an
    object (without ``eval``: literals, ``dict(...)`` and ``nn.*``/``th.*`` names only)."""
    if not isinstance(value, str):
        return value
    try:
        tree = ast.parse(value, mode="eval")
        return _safe_value(tree.body, _torch_namespace())
    except (SyntaxError, ValueError, AttributeError) as exc:
        raise ValueError(f"hyperparameter {key} must be a dict(...) expression, got {value!r} ({exc})") from None


def linear_schedule(initial: float) -> Callable[[float], float]:
    """The zoo's ``lin_<x>``: ``progress_remaining * x`` (x at the start, 0 at the end)."""

    def schedule(progress_remaining: float) -> float:
        return progress_remaining * initial

    return schedule


def parse_schedule(value: Any, key: str) -> Any:
    """``lin_<x>`` strings as linear schedules; numbers unchanged."""
    if isinstance(value, str) and value.startswith("lin_"):
        try:
            return linear_schedule(float(value[4:]))
        except ValueError:
            raise ValueError(f"hyperparameter {key} must be a number or lin_<number>, got {value!r}") from None
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            raise ValueError(f"hyperparameter {key} must be a number or lin_<number>, got {value!r}") from None
    return value


def action_noise(noise_type: str, noise_std: Any, n_actions: int = 1) -> Any:
    """The zoo's ``noise_type`` (``normal`` | ``ornstein-uhlenbeck``) and ``noise_std`` (in
    action units, the action Box is [-1, 1]) as an SB3 action-noise object."""
    import numpy as np
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    if not isinstance(noise_std, (int, float)) or isinstance(noise_std, bool) or not noise_std >= 0:
        raise ValueError(f"hyperparameter noise_std must be a number >= 0, got {noise_std!r}")
    mean, sigma = np.zeros(n_actions), float(noise_std) * np.ones(n_actions)
    kind = noise_type.strip()
    if kind == "normal":
        return NormalActionNoise(mean=mean, sigma=sigma)
    if kind == "ornstein-uhlenbeck":
        return OrnsteinUhlenbeckActionNoise(mean=mean, sigma=sigma)
    raise ValueError(f"hyperparameter noise_type must be normal or ornstein-uhlenbeck, got {noise_type!r}")


def parse_normalize(value: Any, gamma: float | None) -> dict[str, Any] | None:
    """The zoo's ``normalize`` (bool, ``"dict(...)"`` string or mapping) as VecNormalize kwargs
    (``None``: no normalization). As in the zoo, VecNormalize discounts with the algorithm's gamma."""
    if value is None or value is False:
        return None
    if value is True:
        kwargs: dict[str, Any] = {}
    else:
        parsed = parse_zoo_expression(value, "normalize")
        if not isinstance(parsed, dict):
            raise ValueError(f"hyperparameter normalize must be a bool or a dict(...), got {value!r}")
        kwargs = dict(parsed)
    if gamma is not None:
        kwargs["gamma"] = float(gamma)
    return kwargs


# ---------------------------------------------------------------------- resolved config
@dataclass
class TrainConfig:
    """Everything one training run depends on (written to ``config.yaml`` in the run folder).

    ``hyperparams`` holds the algorithm's constructor arguments in zoo syntax (strings for
    ``policy_kwargs`` and schedules, kept as written so the file stays readable and
    reloadable); :meth:`algo_kwargs` turns them into objects. Frequencies are in env steps
    summed over all copies (``eval_freq=50_000`` evaluates every 50k frames)."""

    algo: str
    #: what the run trains on (its ``env_id`` keys the zoo hyperparameters)
    scenario: Scenario
    n_envs: int = 1
    total_timesteps: int = 100_000
    seed: int = 0
    device: str = "cpu"
    policy: str = "MlpPolicy"
    hyperparams: dict[str, Any] = field(default_factory=dict)
    normalize: dict[str, Any] | None = None
    #: observations stacked for the policy (rl-zoo ``frame_stack``; SB3's ``VecFrameStack`` over
    #: the normalized observations; 1: none)
    frame_stack: int = 1
    #: training frames between held-out evaluations (0: none)
    eval_freq: int = 50_000
    #: held-out evaluation episodes (one per copy of the evaluation env)
    eval_episodes: int = 8
    #: first held-out seed (episode i uses eval_seed + i)
    eval_seed: int = EVAL_SEED_OFFSET
    #: training frames between checkpoints (0: only the final model)
    checkpoint_freq: int = 100_000
    #: torch intra-op threads (1 is fastest for these small networks on 2 cores, see benchmarks)
    torch_threads: int = 1
    #: numba threads of the batched env kernel. 1 by default: the kernel's parallel loop pays
    #: off only on idle cores; on a busy 2-core machine two threads made a 32-copy step 17x
    #: slower than one (14 ms against 0.8 ms, load average 6; benchmarks/bench_training.py)
    numba_threads: int = 1
    #: where the hyperparameters came from (packaged file, user file, or run folder)
    hyperparams_source: str = ""
    #: library versions at creation (informative)
    versions: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_algo(self.algo)
        if not isinstance(self.scenario, Scenario):
            raise TypeError(f"scenario must be a frictiongym Scenario, got {type(self.scenario).__name__}")
        check_env_id(self.env_id)
        for name in ("n_envs", "total_timesteps", "eval_episodes", "torch_threads", "numba_threads", "frame_stack"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        for name in ("eval_freq", "checkpoint_freq", "seed", "eval_seed"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise ValueError(f"{name} must be an integer >= 0, got {value!r}")
        if self.frame_stack > FRAME_STACK_MAX:
            raise ValueError(f"frame_stack must lie in [1, {FRAME_STACK_MAX}], got {self.frame_stack}")
        if self.seed > MAX_SEED:
            # copy i trains on seed + i, the held-out evaluation on eval_seed + i: numpy's legacy
            # seeding (SB3's set_random_seed) takes at most 2**32 - 1
            raise ValueError(f"seed must lie in [0, {MAX_SEED}] (2**31 - 1), got {self.seed}")
        if self.device not in DEVICES:
            raise ValueError(f"--device must be one of {', '.join(DEVICES)}, got {self.device!r}")

    @property
    def env_id(self) -> str:
        """The registered id the scenario was made from (keys the zoo hyperparameter files)."""
        return str(self.scenario.env_id)

    @property
    def rollout_frames(self) -> int | None:
        """Frames of one rollout (n_steps x n_envs) of an on-policy algorithm, which trains whole
        rollouts only; None for the off-policy ones (they stop at the budget)."""
        if self.algo not in ON_POLICY_N_STEPS:
            return None
        return int(self.hyperparams.get("n_steps", ON_POLICY_N_STEPS[self.algo])) * self.n_envs

    @property
    def trained_frames(self) -> int:
        """The frames a training runs: ``total_timesteps`` rounded up to whole rollouts."""
        rollout = self.rollout_frames
        return self.total_timesteps if rollout is None else -(-self.total_timesteps // rollout) * rollout

    def budget_note(self) -> str | None:
        """One line where the training runs more frames than its budget (None where exactly those)."""
        rollout = self.rollout_frames
        if rollout is None or self.trained_frames == self.total_timesteps:
            return None
        n_steps = rollout // self.n_envs
        return (
            f"a budget of {self.total_timesteps} frames rounds up to {self.trained_frames}: {self.algo} trains "
            f"whole rollouts of n_steps {n_steps} x {self.n_envs} env copies = {rollout} frames"
        )

    # ------------------------------------------------------------------ objects for SB3
    def algo_kwargs(self) -> dict[str, Any]:
        """Constructor arguments of the SB3 algorithm (schedules and policy_kwargs parsed)."""
        kwargs: dict[str, Any] = {}
        hp = dict(self.hyperparams)
        noise_type = hp.pop("noise_type", None)
        noise_std = hp.pop("noise_std", None)
        if noise_type is not None:
            kwargs["action_noise"] = action_noise(str(noise_type), noise_std)
        for key, value in hp.items():
            if key in ("policy_kwargs", "replay_buffer_kwargs"):
                kwargs[key] = parse_zoo_expression(value, key)
            elif key in ("learning_rate", "clip_range", "clip_range_vf"):
                kwargs[key] = parse_schedule(value, key)
            elif key == "train_freq" and isinstance(value, list):
                kwargs[key] = tuple(value)
            else:
                kwargs[key] = value
        return kwargs

    @property
    def gamma(self) -> float:
        """The discount factor (SB3's default 0.99 when the hyperparameters do not set it)."""
        return float(self.hyperparams.get("gamma", 0.99))

    # ------------------------------------------------------------------ (de)serialization
    def to_dict(self) -> dict[str, Any]:
        """Plain YAML-safe data (tuples as lists; the scenario as :meth:`Scenario.to_dict`)."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d["scenario"] = self.scenario.to_dict()
        return _plain(d)

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrainConfig:
        """The inverse of :meth:`to_dict`; a 0.1.0 config (``env_id`` and ``env_kwargs``) is read too."""
        d = dict(data)
        if "scenario" not in d and "env_id" in d:
            d["scenario"] = {"env_id": d.pop("env_id"), **dict(d.pop("env_kwargs", None) or {})}
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"config has unknown keys {unknown}; expected a subset of {sorted(names)}")
        if "scenario" not in d:
            raise ValueError("config has no scenario")
        d["scenario"] = Scenario.from_dict(d["scenario"])
        return cls(**d)

    @classmethod
    def from_yaml(cls, path: str | Path) -> TrainConfig:
        """The config of a run's ``config.yaml``, read by the one config loader
        (:mod:`frictiongym.envs.config_files`, schema :data:`~frictiongym.envs.config_files.TRAIN_CONFIG`);
        every error is a ``ValueError`` naming the file (and the line and key where it lies in one)."""
        file = load_config(path, TRAIN_CONFIG)  # keys and types, errors with file, line and key
        try:
            return cls.from_dict(file.data)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"training config {str(path)!r}: {exc}") from None


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    raise ValueError(f"config value {value!r} of type {type(value).__name__} cannot be written to config.yaml")


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    import gymnasium
    import numpy
    import stable_baselines3
    import torch

    try:
        own = version("frictiongym")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        own = "unknown"
    return {
        "frictiongym": own,
        "stable_baselines3": str(stable_baselines3.__version__),
        "torch": str(torch.__version__),
        "gymnasium": str(gymnasium.__version__),
        "numpy": str(numpy.__version__),
    }


def resolve_config(
    algo: str,
    scenario: Scenario,
    n_envs: int | None = None,
    timesteps: int | None = None,
    seed: int = 0,
    device: str = "cpu",
    hyperparams_file: str | Path | None = None,
    **extra: Any,
) -> TrainConfig:
    """The resolved config of a new run on ``scenario``: zoo hyperparameters for its ``env_id``
    (the id of its preset where it has none; packaged or from ``hyperparams_file``) with the command line's overrides applied. ``extra``
    sets the remaining :class:`TrainConfig` fields (``eval_freq``, ``checkpoint_freq`` ...)."""
    check_algo(algo)
    if scenario.env_id is None:  # built from keywords (or a file without env_id): its preset's id
        from ..envs.registration import preset_env_id

        scenario = scenario.replace(env_id=preset_env_id(scenario.preset))
    env_id = check_env_id(str(scenario.env_id))
    hp = load_hyperparams(algo, env_id, hyperparams_file)
    zoo_envs = hp.pop("n_envs", 1)
    n_envs_value = int(zoo_envs) if n_envs is None else n_envs
    zoo_steps = hp.pop("n_timesteps", None)
    if timesteps is None:
        if zoo_steps is None:
            raise ValueError(f"the hyperparameters of {env_id!r} give no n_timesteps; pass --timesteps")
        timesteps = int(float(zoo_steps))
    if isinstance(timesteps, float) and not math.isfinite(timesteps):
        raise ValueError(f"--timesteps must be a positive integer, got {timesteps!r}")
    policy = str(hp.pop("policy", "MlpPolicy"))
    zoo_stack = hp.pop("frame_stack", 1)
    if "frame_stack" not in extra or extra["frame_stack"] is None:
        extra["frame_stack"] = zoo_stack  # validated by TrainConfig (an integer >= 1)
    normalize = parse_normalize(hp.pop("normalize", False), hp.get("gamma"))
    if normalize is not None:
        normalize = {k: (v if isinstance(v, (bool, int, float, str)) else str(v)) for k, v in normalize.items()}
    # validate the zoo expressions now: a bad file fails before any training starts
    probe = TrainConfig(algo=algo, scenario=scenario, hyperparams=hp)
    probe.algo_kwargs()
    source = "packaged" if hyperparams_file is None else str(Path(hyperparams_file).resolve())
    return TrainConfig(
        algo=algo,
        scenario=scenario,
        n_envs=int(n_envs_value),
        total_timesteps=int(timesteps),
        seed=int(seed),
        device=device,
        policy=policy,
        hyperparams=hp,
        normalize=normalize,
        hyperparams_source=f"{source}:{algo}.yml[{env_id}]" if hyperparams_file is None else f"{source}[{env_id}]",
        versions=_versions(),
        **extra,
    )
