"""Adversarial policies cannot break the ledger, create energy or beat the absolute bound (issue 6).

The policies live in ``benchmarks/adversarial.py`` (shared with ``benchmarks/bench_reliability.py``,
which runs the full grid for longer). For each: every value stays finite, the ledger leaves at
most 1e-6 of the injected energy unaccounted for, the contact never returns energy in a control
step (p_dis >= 0 to round-off), and the steady-state mean reward stays below F^2/(8c).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

_PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "adversarial.py"
_SPEC = importlib.util.spec_from_file_location("frictiongym_benchmarks_adversarial", _PATH)
assert _SPEC is not None and _SPEC.loader is not None
adversarial = importlib.util.module_from_spec(_SPEC)
sys.modules[_SPEC.name] = adversarial  # dataclasses resolve their module by name
_SPEC.loader.exec_module(adversarial)

#: Target of the issue: fraction of the injected energy the ledger may leave unexplained.
RESIDUAL_TARGET = 1e-6
#: Per-step contact power may dip below zero by round-off only (relative to the bound F^2/(8c)).
ROUND_OFF = 1e-9


def _check(result) -> None:
    assert result.all_finite, result
    assert result.residual_fraction <= RESIDUAL_TARGET, result
    assert result.min_contact_power >= -ROUND_OFF * result.power_bound, result
    assert result.bound_ratio < 1.0, result


@pytest.mark.slow
@pytest.mark.parametrize("policy", adversarial.policy_names("lugre"))
@pytest.mark.parametrize("frequency", [40.0, 160.0])
@pytest.mark.parametrize("preset", ["paper", "ideal"])
def test_lugre_attacks_at_the_default_control_rate(preset: str, frequency: float, policy: str) -> None:
    _check(adversarial.attack(policy, preset, frequency, duration=0.3, transient=0.1))


@pytest.mark.parametrize("policy", adversarial.policy_names("coulomb"))
@pytest.mark.parametrize("preset", ["paper", "ideal"])
def test_coulomb_attacks(preset: str, policy: str) -> None:
    _check(adversarial.attack(policy, preset, 40.0, friction_model="coulomb", duration=0.3, transient=0.1))


@pytest.mark.parametrize("policy", ["bang_bang", "bristle_power", "bristle_pump", "bristle_dump"])
@pytest.mark.parametrize("preset", ["paper", "ideal"])
def test_attacks_switching_at_every_substep(preset: str, policy: str) -> None:
    """The control rate equal to the integrator's substep rate: the policy acts on every substep."""
    from frictiongym.envs.core.params import DEFAULT_DT

    result = adversarial.attack(policy, preset, 80.0, control_rate=1.0 / DEFAULT_DT, duration=0.06, transient=0.02)
    assert result.steps == 3000
    _check(result)


@pytest.mark.parametrize("preset", ["paper", "ideal"])
def test_the_attacks_do_move_energy(preset: str) -> None:
    """Guard against a vacuous pass: the pump really excites the device and loads the contact."""
    result = adversarial.attack("bristle_pump", preset, 40.0, duration=0.3, transient=0.1)
    assert result.injected_energy > 0.0 and result.mean_reward > 0.0
    assert result.friction_energy > 0.1 * result.injected_energy  # the contact takes a real share
    assert result.min_contact_power >= 0.0
