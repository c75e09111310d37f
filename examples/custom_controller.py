"""Benchmark your own control law against the baselines.

Two user laws on the ideal actuator (normal force in [0, 200] N), 80 Hz:

* ``sign_law``: a plain function ``obs -> action`` (one scaled observation in, one action in
  [-1, 1] out): press fully while the mass moves away from equilibrium (x v > 0), release
  otherwise; the bang-bang law in three lines;
* ``VelocityThreshold``: a class built for the scenario (``DamperParams`` and control rate):
  the same law, but the pads press only once the speed exceeds ``v_threshold`` (m/s), so they
  let go around the turning points (and the mass starts from rest).

Run it (``--quick``: one seed of two short episodes, cheap tuning of the baselines)::

    python examples/custom_controller.py --quick

or the same from the command line, the class loaded from this file::

    frictiongym eval --quick --env frictiongym/FrictionDamperIdeal-v0 \\
        --agents best-constant switching examples/custom_controller.py:VelocityThreshold:v_threshold=0.1
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

import frictiongym  # noqa: F401 - registers the env ids
from frictiongym.agents.adapters import as_agent
from frictiongym.agents.base import CommandAgent
from frictiongym.envs.scenario import Scenario
from frictiongym.envs.spaces import unscale
from frictiongym.eval.defaults import QUICK_SETTINGS
from frictiongym.eval.evaluate import EvalSettings, evaluate
from frictiongym.eval.report import format_table

ENV_ID = "frictiongym/FrictionDamperIdeal-v0"


def sign_law(obs: np.ndarray) -> float:
    """Full normal force (+1) while x v > 0, none (-1) otherwise; ``obs`` is one scaled observation."""
    return 1.0 if obs[0] * obs[1] > 0 else -1.0


# --8<-- [start:velocity_threshold]
class VelocityThreshold(CommandAgent):
    """F_N = F_N,max while x v > 0 and |v| > v_threshold, F_N,min otherwise (commands in the
    actuator's unit through :meth:`command_for_normal_force`)."""

    name = "velocity-threshold"

    def __init__(self, scenario: Scenario, v_threshold: float = 0.1) -> None:
        super().__init__(scenario)
        if not v_threshold >= 0:
            raise ValueError(f"v_threshold must lie in [0, inf) m/s, got {v_threshold!r}")
        self.v_threshold = float(v_threshold)
        self.spec = f"velocity-threshold:v_threshold={v_threshold:g}"

    def commands(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        x, v = unscale(obs, "x"), unscale(obs, "v")
        grip = (x * v > 0.0) & (np.abs(v) > self.v_threshold)
        p = self.params
        f_n = np.where(grip, p.normal_force_max, max(p.normal_force_min, 0.0))
        return self.command_for_normal_force(f_n), state


# --8<-- [end:velocity_threshold]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny budget (a smoke test)")
    parser.add_argument("--v-threshold", type=float, default=0.1, help="m/s (default 0.1)")
    args = parser.parse_args(argv)
    settings = EvalSettings(**QUICK_SETTINGS, quick=True) if args.quick else EvalSettings()
    agents = [
        "best-constant",
        "switching",
        as_agent(sign_law, name="sign_law"),  # a plain function
        lambda scenario: VelocityThreshold(scenario, v_threshold=args.v_threshold),  # a factory
    ]
    result = evaluate(agents, [Scenario.from_env_id(ENV_ID)], settings)
    print(format_table(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
