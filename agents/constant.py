"""Constant command: the passive friction damper at a fixed voltage (or normal force)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..envs.core.params import DamperParams
from ..envs.scenario import Scenario
from .base import CommandAgent


def command_unit(params: DamperParams) -> str:
    """``"V"`` for the piezo preset (stack voltage), ``"N"`` for the ideal actuator (normal force)."""
    return "V" if params.actuator == "piezo" else "N"


class ConstantAgent(CommandAgent):
    """``u(t) = U``: the constant-voltage tests of Tables 2 and 3 (Section 4.5).

    ``command`` is in the env's command unit, V for the paper preset and N for the ideal one,
    and must lie in ``[u_min, u_max]`` (ValueError otherwise)."""

    name = "constant"

    def __init__(self, scenario: Scenario, command: float) -> None:
        super().__init__(scenario)
        p = self.params
        if not (
            isinstance(command, (int, float, np.floating)) and np.isfinite(command) and p.u_min <= command <= p.u_max
        ):
            raise ValueError(
                f"constant command must lie in [{p.u_min:g}, {p.u_max:g}] {command_unit(p)} for this scenario, got {command!r}"
            )
        self.command = float(command)
        self.spec = f"constant:{self.command:g}"

    @property
    def normal_force(self) -> float:
        """The normal force (N) the command gives through Eq. (24)."""
        return float(self.params.normal_force(self.command))

    def commands(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        return np.full(obs.shape[0], self.command), state

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "command": self.command, "normal_force": self.normal_force}
