"""The paper's constant optimum: harmonic balance (Eq. 14) and the actuator map (Eq. 24)."""

from __future__ import annotations

from typing import Any

from ..envs.core.analytic import analytic_optimum
from ..envs.scenario import Scenario
from .base import require_tone
from .constant import ConstantAgent, command_unit


class AnalyticOptimumAgent(ConstantAgent):
    """The constant command of Section 3.3 / Section 5 of Buaka, Masson & Micheau.

    Eq. (14): ``a_opt = F / sqrt(2)``; with ``a = 4 mu F_N / pi`` (Eq. 7) the optimal normal
    force is ``F_N,opt = pi F / (4 sqrt(2) mu)``; Eq. (24) turns it into the stack voltage
    ``U_N = (F_N,opt - F0) / (k_e/(k_e + k_pzt) G_pzt)`` (the ideal actuator commands F_N
    itself). Where ``F_N,opt`` is outside the actuator's range the command is clipped to the
    nearest end: ``clipped`` is True and ``warning`` says by how much.
    """

    name = "analytic"

    def __init__(self, scenario: Scenario) -> None:
        require_tone(scenario, self.name, "harmonic balance of Eq. 14 uses its frequency and amplitude")
        opt = analytic_optimum(scenario.params)
        super().__init__(scenario, opt.command)
        self.optimum = opt
        self.clipped = opt.clipped
        self.spec = self.name
        if opt.clipped:
            unit = command_unit(self.params)
            self.warning = (
                f"analytic F_N,opt = {opt.normal_force:.1f} N needs u = {opt.command_unclipped:.1f} {unit}, "
                f"outside [{self.params.u_min:g}, {self.params.u_max:g}] {unit}; clipped to {opt.command:g} {unit}"
            )

    def describe(self) -> dict[str, Any]:
        o = self.optimum
        return {
            **super().describe(),
            "a_opt": o.a_opt,
            "normal_force_opt": o.normal_force,
            "command_unclipped": o.command_unclipped,
            "clipped": o.clipped,
            "analytic_power": o.power,
        }
