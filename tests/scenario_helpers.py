"""Scenario builders the tests share (importable: ``tests`` is on pytest's pythonpath)."""

from __future__ import annotations

import dataclasses
from typing import Any

from frictiongym.envs.core.params import DamperParams
from frictiongym.envs.scenario import Scenario


def scenario_of(p: DamperParams, **kwargs: Any) -> Scenario:
    """The scenario of every field of ``p`` but the phase (each episode draws it), on the preset
    of its actuator: the current spelling of the deprecated ``params=DamperParams(...)``."""
    fields = {f.name: getattr(p, f.name) for f in dataclasses.fields(DamperParams) if f.name != "phase"}
    return Scenario.from_kwargs(preset="ideal" if p.actuator == "ideal" else "paper", params=fields, **kwargs)
