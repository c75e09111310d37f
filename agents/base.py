"""The one interface of every agent: stable-baselines3's ``predict``.

``predict(observation, state=None, episode_start=None, deterministic=False) -> (actions, state)``
takes one observation (shape ``(obs_dim,)``) or a batch (``(n, obs_dim)``) of the env's scaled
observation (:mod:`frictiongym.envs.spaces`) and returns actions in [-1, 1] of shape ``(1,)``
or ``(n, 1)`` (float32), so a baseline and a trained SB3 model go through the same
evaluation. ``state`` carries the memory of stateful laws between calls (``None`` for the
others), and ``episode_start`` (bool per row) resets it, exactly as for SB3's recurrent
policies. Baselines are deterministic; ``deterministic`` is accepted for compatibility.

A baseline is bound to one :class:`~frictiongym.envs.scenario.Scenario`, the one it is
evaluated on (it needs the command range, mu, m, k, c ..., and tunes on exactly that env).
Build one with :func:`frictiongym.agents.registry.make_agent` (``scenario`` or ``env=...``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from ..envs.scenario import Scenario
from ..envs.spaces import SENSOR_NAMES, command_to_action


def as_batch(observation: Any, min_dim: int = len(SENSOR_NAMES)) -> tuple[np.ndarray, bool]:
    """``(obs as float64 (n, obs_dim), was_single)``; ValueError for a wrong shape or NaN."""
    obs = np.asarray(observation, dtype=np.float64)
    single = obs.ndim == 1
    if single:
        obs = obs[None, :]
    if obs.ndim != 2 or obs.shape[1] < min_dim:
        raise ValueError(
            f"observation must have shape (obs_dim,) or (n, obs_dim) with obs_dim >= {min_dim}, got {np.shape(observation)}"
        )
    if not np.all(np.isfinite(obs)):
        raise ValueError("observation must be finite (got NaN or inf)")
    return obs, single


def episode_mask(episode_start: Any, n: int) -> np.ndarray:
    """``episode_start`` as a bool array of shape (n,) (``None`` means no row starts)."""
    if episode_start is None:
        return np.zeros(n, dtype=bool)
    mask = np.asarray(episode_start, dtype=bool).reshape(-1)
    if mask.size == 1:
        return np.full(n, bool(mask[0]))
    if mask.size != n:
        raise ValueError(f"episode_start must hold one flag per observation ({n}), got {mask.size}")
    return mask


class AgentDoesNotFit(ValueError):
    """An agent that cannot act in a scenario (a model trained on the other actuator, or on
    observations of another size). A suite evaluates it on the scenarios it fits."""


def require_tone(scenario: Scenario, name: str, needs: str) -> None:
    """:class:`AgentDoesNotFit` unless ``scenario`` is driven by the single tone: for agents
    built from the tone's frequency, amplitude or phase (``needs`` says which)."""
    if not scenario.is_tone:
        raise AgentDoesNotFit(
            f"{name} needs the single-tone excitation ({needs}); {scenario.label} has excitation "
            f"{scenario.excitation.kind!r}"
        )


class Agent(ABC):
    """An agent usable by :func:`frictiongym.eval.evaluate.evaluate_agent` (SB3's ``predict``)."""

    #: registry name (``constant``, ``switching``, ``ppo`` ...)
    name: str = "agent"
    #: the spec string the agent was built from (the label of its table row)
    spec: str = "agent"
    #: a human-readable note when the agent could not do what its law asks (e.g. clipping)
    warning: str | None = None

    @abstractmethod
    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, Any]:
        """Actions in [-1, 1] for (a batch of) observations, and the next recurrent state."""

    def describe(self) -> dict[str, Any]:
        """What the agent is and how it was set up (gains in SI units), for the reports."""
        return {"agent": self.spec, "kind": self.name, "warning": self.warning}

    def observation_options(self) -> dict[str, Any]:
        """The observation keywords (:data:`~frictiongym.envs.scenario.OBSERVATION_KWARGS`) the
        agent acts on, applied to every scenario it is evaluated in (a trained model's, from its
        run); empty (the default): the scenario's own observation."""
        return {}


class CommandAgent(Agent):
    """A baseline that computes the actuator command u (V for the piezo preset, N for the ideal
    one) from the physical observation; :meth:`predict` maps it onto the action through
    :func:`~frictiongym.envs.spaces.command_to_action` (clipped to [-1, 1]).

    Subclasses implement :meth:`commands`; stateful ones also :meth:`initial_state`."""

    def __init__(self, scenario: Scenario) -> None:
        if not isinstance(scenario, Scenario):
            raise TypeError(f"a baseline is built for a frictiongym Scenario, got {type(scenario).__name__}")
        if scenario.is_randomized:
            raise ValueError(
                f"{self.name} is bound to one scenario, but {scenario.label} is randomized per episode; "
                "build it for each draw (Scenario.draws) instead"
            )
        if scenario.obs_range != "fixed":
            # the laws read physical values through spaces.unscale, i.e. the fixed scales
            raise ValueError(
                f"{self.name} reads the observation with the fixed scales; {scenario.label} has "
                f"obs_range={scenario.obs_range!r}: build it for the scenario with obs_range='fixed'"
            )
        self.scenario = scenario
        # the excitation phase is drawn per episode (it is 0 in scenario.params)
        self.params = scenario.params
        self.control_rate = scenario.control_rate
        self.spec = self.name

    # ------------------------------------------------------------------ law
    @abstractmethod
    def commands(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        """Commands u of shape (n,) for observations ``obs`` (n, obs_dim), and the new state."""

    def initial_state(self, obs: np.ndarray) -> Any:
        """The memory of a stateful law at the start of an episode (``None``: stateless)."""
        return None

    # ------------------------------------------------------------------ helpers
    def command_for_normal_force(self, f_n: np.ndarray | float) -> np.ndarray:
        """Commands giving normal forces ``f_n`` (N), clipped to the command range."""
        p = self.params
        f = np.asarray(f_n, dtype=np.float64)
        # (DamperParams.command_for_normal_force is affine and takes arrays; annotated float)
        return np.clip(p.command_for_normal_force(f), p.u_min, p.u_max)  # type: ignore[arg-type]

    # ------------------------------------------------------------------ SB3 interface
    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, Any]:
        obs, single = as_batch(observation)
        n = obs.shape[0]
        fresh = self.initial_state(obs)
        if fresh is not None:
            if state is None:
                state = fresh
            else:
                state = np.array(state, dtype=np.float64, copy=True)
                if state.shape != fresh.shape:
                    raise ValueError(f"state must have shape {fresh.shape} for {n} observations, got {state.shape}")
                start = episode_mask(episode_start, n)
                state[start] = fresh[start]
        u, state = self.commands(obs, state)
        p = self.params
        actions = np.clip(command_to_action(np.asarray(u, dtype=np.float64), p.u_min, p.u_max), -1.0, 1.0)
        actions = actions.astype(np.float32).reshape(n, 1)
        return (actions[0] if single else actions), state

    def describe(self) -> dict[str, Any]:
        d = super().describe()
        d["command_unit"] = "V" if self.params.actuator == "piezo" else "N"
        return d
