"""Feedback laws with gains, and their tuning on the simulator.

A :class:`TunableLaw` is a :class:`~frictiongym.agents.base.CommandAgent` whose command is a
pure, vectorized function of the observation, the gains and (for stateful laws) a memory
array: :meth:`TunableLaw.law`. The gains may be scalars or arrays with one entry per
observation row, so tuning runs every candidate of a search level as one row of the vector
env through the agent's own :meth:`predict` (no second implementation of the law).

Gains not given are either tuned (:meth:`TunableLaw.tuned_gains`: a grid search of
:meth:`TunableLaw.axes` on the simulator, cached per scenario) or set to the law's documented
untuned defaults (:meth:`TunableLaw.default_gains`).

Excitations other than the single tone (:mod:`frictiongym.envs.excitation`) have no frequency,
amplitude or phase to take defaults and search boxes from (``scenario.params.amplitude`` is 0
there). A law that makes sense for them anyway implements :meth:`TunableLaw.broadband_axes`
and :meth:`TunableLaw.broadband_default_gains` from the oscillator alone (m, k, c, mu, the
actuator range); one that does not keeps the base versions, which raise
:class:`~frictiongym.agents.base.AgentDoesNotFit` naming what it would need.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from ..envs.core.params import DamperParams
from ..envs.scenario import Scenario
from .base import AgentDoesNotFit, CommandAgent
from .cache import TuningCache
from .tuning import Axis, TuningSetup, cached, score_candidates, zoom_search


def _as_gain(name: str, value: Any) -> float | np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"gain {name} must be finite, got {value!r}")
    return float(arr) if arr.ndim == 0 else arr


class TunableLaw(CommandAgent):
    """Base of the classical semi-active laws; subclasses set :attr:`gain_names` and implement
    :meth:`law`, :meth:`axes` and :meth:`default_gains`."""

    gain_names: ClassVar[tuple[str, ...]] = ()
    #: units of the gains, for the reports
    gain_units: ClassVar[dict[str, str]] = {}

    def __init__(
        self,
        scenario: Scenario,
        gains: Mapping[str, Any] | None = None,
        tune: bool = True,
        setup: TuningSetup | None = None,
        cache: TuningCache | None = None,
    ) -> None:
        super().__init__(scenario)
        given = dict(gains or {})
        unknown = set(given) - set(self.gain_names)
        if unknown:
            raise ValueError(
                f"{self.name} takes the gains {', '.join(self.gain_names)}; got unknown {', '.join(sorted(unknown))}"
            )
        self.setup = setup or TuningSetup()
        self.tuned_power: float | None = None
        if given or not tune:
            values: dict[str, Any] = {**self.default_gains_for(scenario), **given}
            self.tuned = False
        else:
            result = self.tuned_gains(scenario, self.setup, cache)
            values = {k: result[k] for k in self.gain_names}
            self.tuned_power = float(result["power"])
            self.tuned = True
        self.gains: dict[str, Any] = {k: _as_gain(k, values[k]) for k in self.gain_names}
        self.check_gains(self.gains)
        self.spec = self.name

    # ------------------------------------------------------------------ to implement
    @classmethod
    def law(cls, params: DamperParams, obs: np.ndarray, gains: Mapping[str, Any], state: Any) -> tuple[np.ndarray, Any]:
        """Commands (n,) for observations (n, obs_dim) under ``gains`` (scalars or (n,) arrays)."""
        raise NotImplementedError

    @classmethod
    def default_gains(cls, params: DamperParams) -> dict[str, Any]:
        """Untuned gains (from the scenario's parameters, documented per law)."""
        raise NotImplementedError

    @classmethod
    def axes(cls, params: DamperParams) -> list[Axis]:
        """The box searched by :meth:`tuned_gains`, one axis per gain."""
        raise NotImplementedError

    @classmethod
    def broadband_default_gains(cls, params: DamperParams) -> dict[str, Any]:
        """Untuned gains for an excitation other than the single tone (default: the law does not
        fit one, :class:`AgentDoesNotFit`)."""
        raise AgentDoesNotFit(cls._needs_tone())

    @classmethod
    def broadband_axes(cls, params: DamperParams) -> list[Axis]:
        """The search box for an excitation other than the single tone (default: the law does
        not fit one, :class:`AgentDoesNotFit`)."""
        raise AgentDoesNotFit(cls._needs_tone())

    @classmethod
    def _needs_tone(cls) -> str:
        return f"{cls.name} is defined for the single tone only (its gains come from its frequency and amplitude)"

    @classmethod
    def default_gains_for(cls, scenario: Scenario) -> dict[str, Any]:
        """:meth:`default_gains` for the single tone, :meth:`broadband_default_gains` otherwise."""
        if scenario.is_tone:
            return cls.default_gains(scenario.params)
        return cls.broadband_default_gains(scenario.params)

    @classmethod
    def axes_for(cls, scenario: Scenario) -> list[Axis]:
        """:meth:`axes` for the single tone, :meth:`broadband_axes` otherwise."""
        if scenario.is_tone:
            return cls.axes(scenario.params)
        return cls.broadband_axes(scenario.params)

    def check_gains(self, gains: Mapping[str, Any]) -> None:
        """Raise ValueError for inadmissible gains (default: anything finite goes)."""

    # ------------------------------------------------------------------ agent
    def commands(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        return self.law(self.params, obs, self.gains, state)

    def describe(self) -> dict[str, Any]:
        gains = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in self.gains.items()}
        return {
            **super().describe(),
            "gains": gains,
            "gain_units": dict(self.gain_units),
            "tuned": self.tuned,
            "tuned_power": self.tuned_power,
        }

    # ------------------------------------------------------------------ tuning
    @classmethod
    def candidate(cls, scenario: Scenario, gains: Mapping[str, Any]) -> TunableLaw:
        """An untuned instance with the given (possibly per-row array) gains."""
        return cls(scenario, gains=gains, tune=False)

    @classmethod
    def search(cls, scenario: Scenario, setup: TuningSetup) -> dict[str, Any]:
        """Run the search (uncached): the best gains and their measured power ``power`` (W)."""
        axes = cls.axes_for(scenario)

        def score(points: np.ndarray) -> np.ndarray:
            def policy_for_rows(rows: np.ndarray) -> Any:
                agent = cls.candidate(scenario, {ax.name: points[rows, i] for i, ax in enumerate(axes)})
                return lambda o, s, e: agent.predict(o, s, e, deterministic=True)

            return score_candidates(scenario, policy_for_rows, len(points), setup)

        res = zoom_search(score, axes, setup.grid, setup.levels)
        out: dict[str, Any] = {ax.name: float(res.best[i]) for i, ax in enumerate(axes)}
        out.update(power=res.score, evaluations=res.evaluations)
        return out

    @classmethod
    def tuned_gains(
        cls,
        scenario: Scenario,
        setup: TuningSetup | None = None,
        cache: TuningCache | None = None,
    ) -> dict[str, Any]:
        """The tuned gains for the scenario (cached): ``{gain: value, ..., "power": W, "evaluations": n}``."""
        s = setup or TuningSetup()
        cls.axes_for(scenario)  # AgentDoesNotFit before any work (or cache lookup)
        settings = {"setup": s.as_dict(), **cls.search_settings()}
        return cached(cls.name, scenario, settings, lambda: cls.search(scenario, s), cache)

    @classmethod
    def search_settings(cls) -> dict[str, Any]:
        """Extra settings of the search that belong in the cache key."""
        return {}
