"""Your own controller as an agent: :func:`as_agent` and the ``module:Name`` spec of the CLI.

``as_agent(obj)`` accepts

* a frictiongym :class:`~frictiongym.agents.base.Agent`: returned as it is;
* an in-memory stable-baselines3 model (``BaseAlgorithm``): its ``predict`` on the observations
  normalized by ``vecnormalize`` if given, else by the ``VecNormalize`` wrapper of the model's
  own env if it has one (frozen: evaluation never updates the statistics);
* any object with SB3's ``predict(observation, state, episode_start, deterministic)``
  returning ``(actions, state)`` (or the actions alone); it is given the whole batch
  ``(n, obs_dim)`` and must return ``n`` actions;
* a plain callable ``obs -> action``. By default it is called with **one** observation of shape
  ``(obs_dim,)`` (the env's scaled observation, :mod:`frictiongym.envs.spaces`) and returns one
  action (a number or shape ``(1,)``), once per row of the batch. With ``batched=True`` (or an
  attribute ``batched = True`` on the callable) it is called once with the batch
  ``(n, obs_dim)`` and returns ``n`` actions (shape ``(n,)`` or ``(n, 1)``).

Actions are clipped to [-1, 1] and returned as float32 ``(1,)`` / ``(n, 1)`` like every agent;
NaN or inf actions raise a one-line ValueError. So three lines benchmark a law::

    from frictiongym import Scenario
    from frictiongym.agents.adapters import as_agent
    from frictiongym.eval.evaluate import evaluate_agent
    result = evaluate_agent(as_agent(lambda obs: 1.0 if obs[0] * obs[1] > 0 else -1.0),
                            Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0"))

The command line takes user code as ``--agents module.path:Name[:key=value,...]`` or
``path/to/file.py:Name[:key=value,...]`` (a dotted module is imported with the current folder
on ``sys.path``). ``Name`` is

* a class, or a function whose first parameter is named ``scenario``: a factory, called
  ``Name(scenario, **options)`` with the evaluated :class:`~frictiongym.envs.scenario.Scenario`
  (``scenario.params`` holds the physics, ``scenario.control_rate`` the rate in Hz); what it
  returns goes through :func:`as_agent` (:func:`is_factory` tells the two apart);
* any other function: the ``obs -> action`` law itself, the options bound as keyword arguments;
* any other object (an instance with ``predict``): used through :func:`as_agent` (no options).

Option values are Python literals (``gain=2.5``, ``levels=[1, 2]``), else strings.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.scenario import Scenario
from .base import Agent, as_batch

#: The registry name (``kind``) of agents built from user code.
CUSTOM = "custom"


def _as_numbers(value: Any, label: str) -> np.ndarray:
    """A plug-in's return value as float64 numbers; anything else (a string, a dict, a complex
    number) is a ValueError naming the agent, not numpy's message naming nothing."""
    if isinstance(value, (str, bytes, dict)) or np.iscomplexobj(value):
        raise ValueError(f"{label} returned {type(value).__name__} {repr(value)[:200]}; it must return real numbers")
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"{label} returned {type(value).__name__} {repr(value)[:200]}; it must return real numbers"
        ) from None


def _finish(actions: Any, n: int, single: bool, label: str) -> np.ndarray:
    a = _as_numbers(actions, label)
    if a.size != n:
        raise ValueError(f"{label} returned {a.size} actions for {n} observations (shape {a.shape})")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{label} returned a non-finite action")
    out = np.clip(a.reshape(n, 1), -1.0, 1.0).astype(np.float32)
    return out[0] if single else out


class CallableAgent(Agent):
    """A plain ``obs -> action`` function (one observation per call unless ``batched``)."""

    name = CUSTOM

    def __init__(self, fn: Callable[[np.ndarray], Any], batched: bool = False, spec: str | None = None) -> None:
        if not callable(fn):
            raise ValueError(f"expected a callable obs -> action, got {type(fn).__name__}")
        self.fn = fn
        self.batched = bool(batched)
        self.spec = spec or str(getattr(fn, "__name__", type(fn).__name__))

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = False
    ) -> tuple[np.ndarray, Any]:
        obs, single = as_batch(observation, min_dim=1)
        if self.batched:
            actions = self.fn(obs)
        else:
            actions = [_as_numbers(self.fn(row), self.spec).reshape(-1) for row in obs]
            if any(a.size != 1 for a in actions):
                raise ValueError(
                    f"{self.spec} must return one action per observation (pass batched=True for a batched law)"
                )
        return _finish(actions, obs.shape[0], single, self.spec), None


class PredictAgent(Agent):
    """Any object with SB3's ``predict(observation, state, episode_start, deterministic)``."""

    name = CUSTOM

    def __init__(self, obj: Any, spec: str | None = None) -> None:
        self.obj = obj
        self.spec = spec or type(obj).__name__

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = False
    ) -> tuple[np.ndarray, Any]:
        obs, single = as_batch(observation, min_dim=1)
        out = self.obj.predict(obs, state, episode_start, deterministic)
        actions, new_state = out if isinstance(out, tuple) and len(out) == 2 else (out, None)
        return _finish(actions, obs.shape[0], single, self.spec), new_state


def _is_sb3_model(obj: Any) -> bool:
    if "stable_baselines3" not in sys.modules:
        return False
    from stable_baselines3.common.base_class import BaseAlgorithm

    return isinstance(obj, BaseAlgorithm)


def as_agent(obj: Any, *, vecnormalize: Any = None, batched: bool | None = None, name: str | None = None) -> Agent:
    """``obj`` as a frictiongym :class:`Agent` (see the module docstring for what it accepts).

    ``vecnormalize``: a ``VecNormalize`` (or the path of its ``.pkl``) for an SB3 model;
    ``batched``: how a plain callable is called; ``name``: the agent's label in the reports."""
    if isinstance(obj, Agent):
        if name:
            obj.spec = name
        return obj
    agent: Agent
    if _is_sb3_model(obj):
        from .sb3_loader import SB3ModelAgent, load_vecnormalize

        if isinstance(vecnormalize, (str, Path)):
            vecnormalize = load_vecnormalize(vecnormalize)
        if vecnormalize is None:
            vecnormalize = obj.get_vec_normalize_env()
        algo = type(obj).__name__.lower()
        agent = SB3ModelAgent(obj, vecnormalize, name=algo, spec=name or algo)
        return agent
    if vecnormalize is not None:
        raise ValueError("vecnormalize applies to stable-baselines3 models only")
    if callable(getattr(obj, "predict", None)):
        return PredictAgent(obj, spec=name)
    if callable(obj):
        return CallableAgent(
            obj, batched=bool(getattr(obj, "batched", False)) if batched is None else batched, spec=name
        )
    raise ValueError(
        f"cannot use a {type(obj).__name__} as an agent: expected a callable obs -> action, an object with "
        f"predict(obs, state, episode_start, deterministic), a stable-baselines3 model or a frictiongym Agent"
    )


# ---------------------------------------------------------------------------- module:Name agents
def load_object(module: str, attr: str) -> Any:
    """``module.attr`` (a dotted module, imported with the current folder on ``sys.path``, or a
    ``.py`` file); ValueError (one line) if it cannot be found."""
    try:
        if module.endswith(".py"):
            path = Path(module).expanduser()
            if not path.is_file():
                raise ValueError(f"no such file {module!r}")
            mod_name = f"frictiongym_user_{abs(hash(str(path.resolve())))}"
            spec = importlib.util.spec_from_file_location(mod_name, path)
            if spec is None or spec.loader is None:
                raise ValueError(f"cannot import {module!r}")
            mod = importlib.util.module_from_spec(spec)
            sys.modules[mod_name] = mod
            spec.loader.exec_module(mod)
        else:
            cwd = str(Path.cwd())
            if cwd not in sys.path:
                sys.path.insert(0, cwd)
            mod = importlib.import_module(module)
    except ImportError as exc:
        raise ValueError(f"cannot import {module!r} ({type(exc).__name__}: {' '.join(str(exc).split())})") from None
    if not hasattr(mod, attr):
        raise ValueError(f"{module!r} has no attribute {attr!r}")
    return getattr(mod, attr)


def is_factory(obj: Any) -> bool:
    """Whether ``obj`` builds an agent for a scenario (a class, or a callable whose first
    parameter is named ``scenario``) rather than being an ``obs -> action`` law."""
    if inspect.isclass(obj):
        return True
    if not callable(obj) or hasattr(obj, "predict"):
        return False
    try:
        params = list(inspect.signature(obj).parameters)
    except (TypeError, ValueError):
        return False
    return bool(params) and params[0] == "scenario"


def make_code_agent(text: str, module: str, attr: str, options: dict[str, Any], scenario: Scenario) -> Agent:
    """The agent of a ``module:Name[:key=value,...]`` spec for a scenario."""
    obj = load_object(module, attr)
    if is_factory(obj):
        built = obj(scenario, **options)
        agent = as_agent(built, name=text)
    elif inspect.isroutine(obj) or (callable(obj) and not hasattr(obj, "predict")):
        law = (lambda o, _f=obj, _kw=dict(options): _f(o, **_kw)) if options else obj
        agent = as_agent(law, batched=bool(getattr(obj, "batched", False)), name=text)
    else:
        if options:
            raise ValueError(f"agent {text!r}: {module}:{attr} is an object, it takes no options")
        agent = as_agent(obj, name=text)
    agent.spec = text
    if agent.name == "agent":
        agent.name = CUSTOM
    return agent
