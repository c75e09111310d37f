"""Parameter validation of :class:`DamperParams` (issue 2, "invalid parameters raise ValueError").

Every inadmissible value must raise ``ValueError`` whose message names the offending field and
states its admissible range (or the admissible choices); nothing may slip through as a NaN.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from frictiongym.envs.core import DamperParams, ideal_params, make_params, paper_params
from frictiongym.envs.core.layout import N_PARAMS, P_DT, P_FN_GAIN, P_FN_OFFSET, P_MODEL, P_OMEGA
from frictiongym.envs.core.params import (
    BLOCKING_FORCE_N,
    TABLE2_FN_AT_MINUS_200V,
    TABLE2_FN_AT_PLUS_200V,
    table2_contact_stiffness,
)

#: A message states a range "[a, b]", "(a, b]" ... or a list of choices.
RANGE = re.compile(r"[\[(][^\])]*[\])]|one of")

NAN = float("nan")
INF = math.inf

# (field, bad value) for the plain numeric fields, each checked in both presets where it applies.
NUMERIC_CASES = [
    ("mass", 0.0),
    ("mass", -0.228),
    ("mass", NAN),
    ("mass", INF),
    ("stiffness", 0.0),
    ("stiffness", -1.0),
    ("stiffness", NAN),
    ("damping", -0.1),
    ("damping", NAN),
    ("damping", INF),
    ("frequency", 0.0),
    ("frequency", -80.0),
    ("frequency", NAN),
    ("frequency", 1e5),
    ("frequency", 0.5),  # below the documented [1, 1000] Hz
    ("frequency", 1001.0),
    ("amplitude", -1.0),
    ("amplitude", 1.5e4),  # above the documented 10 kN
    ("amplitude", NAN),
    ("amplitude", INF),
    ("phase", NAN),
    ("phase", INF),
    ("mu_c", 0.0),
    ("mu_c", -0.5),
    ("mu_c", NAN),
    ("mu_s", 0.4),  # below mu_c = 0.5
    ("mu_s", NAN),
    ("v_s", 0.0),
    ("v_s", -0.02),
    ("v_s", NAN),
    ("sigma0", 0.0),
    ("sigma0", -5e4),
    ("sigma0", NAN),
    ("sigma1", -0.1),
    ("sigma1", INF),
    ("sigma2", -0.1),
    ("sigma2", NAN),
    ("sigma2", INF),
    ("v_d", 0.0),
    ("v_d", -1.0),
    ("v_d", NAN),
    ("amp_bandwidth", 0.0),
    ("amp_bandwidth", -10.0),
    ("amp_bandwidth", NAN),
    ("amp_slew_rate", 0.0),
    ("amp_slew_rate", NAN),
    ("dt", 0.0),
    ("dt", -2e-5),
    ("dt", NAN),
    ("dt", INF),
    ("u_min", NAN),
    ("u_max", NAN),
    ("preload", NAN),
]

PIEZO_CASES = [
    ("g_pzt", 0.0),
    ("g_pzt", NAN),
    ("k_pzt", -1.0),
    ("k_pzt", NAN),
    ("k_e", 0.0),
    ("k_e", NAN),
    ("blocking_force", 0.0),
    ("free_stroke", -1e-6),
    ("free_stroke", NAN),
    ("preload", -1.0),
    ("u_min", -250.0),  # the stacks take -200..+200 V (Section 4.3)
    ("u_max", 250.0),
]


def _assert_names(exc: pytest.ExceptionInfo[ValueError], field: str) -> None:
    msg = str(exc.value)
    assert field in msg
    assert RANGE.search(msg), f"message states no admissible range: {msg!r}"
    assert "\n" not in msg


#: Fields whose defaults differ between the presets (actuator and amplifier): checked on both.
PRESET_DEPENDENT = {"u_min", "u_max", "preload", "amp_bandwidth", "amp_slew_rate"}
PRESET_CASES = [(paper_params, field, value) for field, value in NUMERIC_CASES] + [
    (ideal_params, field, value) for field, value in NUMERIC_CASES if field in PRESET_DEPENDENT
]


@pytest.mark.parametrize(
    ("factory", "field", "value"), PRESET_CASES, ids=[f"{f.__name__[:-7]}-{n}-{v}" for f, n, v in PRESET_CASES]
)
def test_bad_numeric_field_raises_naming_it(factory, field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field) as exc:
        factory(**{field: value})
    _assert_names(exc, field)


@pytest.mark.parametrize(("field", "value"), PIEZO_CASES)
def test_bad_piezo_field_raises_naming_it(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field) as exc:
        paper_params(**{field: value})
    _assert_names(exc, field)


@pytest.mark.parametrize(
    ("field", "value"),
    [("mass", "0.228"), ("stiffness", None), ("dt", True), ("frequency", [80.0]), ("mu_c", "0.5"), ("sigma1", "x")],
)
def test_wrong_types_raise_naming_the_field(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        paper_params(**{field: value})


@pytest.mark.parametrize(
    ("field", "value"), [("friction_model", "dahl"), ("friction_model", 1), ("actuator", "voice-coil")]
)
def test_unknown_model_or_actuator_lists_the_choices(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field) as exc:
        paper_params(**{field: value})
    _assert_names(exc, field)


def test_unknown_preset() -> None:
    with pytest.raises(ValueError, match="preset"):
        make_params("experimental")


def test_u_min_must_be_below_u_max() -> None:
    with pytest.raises(ValueError, match="u_min"):
        paper_params(u_min=100.0, u_max=-100.0)
    with pytest.raises(ValueError, match="u_min"):
        ideal_params(u_min=-10.0)  # an ideal actuator cannot pull


def test_passivity_condition_for_constant_sigma1() -> None:
    """Constant micro-damping (v_d = inf) needs sigma2 >= sigma1 (mu_s - mu_c)/mu_c [Ols98]."""
    p = paper_params()
    limit = p.sigma2 * p.mu_c / (p.mu_s - p.mu_c)
    paper_params(v_d=INF, sigma1=limit)  # on the boundary: admissible
    with pytest.raises(ValueError, match="sigma1") as exc:
        paper_params(v_d=INF, sigma1=1.01 * limit)
    _assert_names(exc, "sigma1")


def test_passivity_condition_for_velocity_dependent_sigma1() -> None:
    """sigma1(v) = sigma1 exp(-(v/v_d)^2) is passive if sigma1 v_d <= 4 mu_c sqrt(2e) (kernel docs)."""
    bound = 4.0 * 0.5 * math.sqrt(2.0 * math.e)
    v_d = 0.1
    ideal_params(v_d=v_d, sigma1=bound / v_d, sigma2=0.0)  # boundary: admissible
    with pytest.raises(ValueError, match="sigma1"):
        ideal_params(v_d=v_d, sigma1=1.01 * bound / v_d, sigma2=0.0)


def test_stack_outside_applicability_region() -> None:
    """Section 4.3: F0 + gain*u_max must stay below the 900 N blocking force, and the stroke at
    u_max below the 8 um free stroke."""
    gain = paper_params().actuator_gain
    with pytest.raises(ValueError, match="preload") as exc:
        paper_params(preload=BLOCKING_FORCE_N - gain * 200.0 + 1.0)
    _assert_names(exc, "preload")
    with pytest.raises(ValueError, match="free_stroke"):
        paper_params(free_stroke=5e-6)


@pytest.mark.parametrize("frequency", [10.0, 80.0, 200.0])
def test_dt_too_large_for_the_excitation(frequency: float) -> None:
    with pytest.raises(ValueError, match="dt") as exc:
        paper_params(frequency=frequency, dt=1.01 / (20.0 * frequency))
    _assert_names(exc, "dt")
    paper_params(frequency=frequency, dt=min(0.99 / (20.0 * frequency), 1e-4))


def test_dt_too_large_for_a_unique_implicit_step() -> None:
    """A steep Stribeck drop (small v_s) makes the implicit residual non-monotonic at a large dt."""
    with pytest.raises(ValueError, match="dt") as exc:
        ideal_params(v_s=1e-4, dt=1e-4, frequency=10.0)
    _assert_names(exc, "dt")


def test_replace_validates() -> None:
    with pytest.raises(ValueError, match="mass"):
        paper_params().replace(mass=-1.0)


def test_presets_match_the_paper() -> None:
    """Defaults: Table 1 mechanics, Section 4.3 stacks, Table 2's normal-force span at +-200 V.
    The ideal preset keeps Table 1; the (calibrated) paper preset is a piezo device on +-200 V
    whose gain follows Eq. (23)-(24)."""
    d = DamperParams()
    q = ideal_params()
    for p in (d, q):
        assert (p.mass, p.stiffness, p.damping) == (0.228, 17.50e3, 7.10)
    assert (d.g_pzt, d.k_pzt, d.preload) == (4.5, 120e6, 90.0)
    assert d.k_e == pytest.approx(table2_contact_stiffness())
    span = d.normal_force(d.u_max) - d.normal_force(d.u_min)
    assert span == pytest.approx(TABLE2_FN_AT_PLUS_200V - TABLE2_FN_AT_MINUS_200V, rel=1e-12)
    assert q.normal_force(57.0) == 57.0 and q.actuator_gain == 1.0 and q.actuator_offset == 0.0
    assert math.isinf(q.amp_bandwidth) and math.isinf(q.amp_slew_rate)
    p = paper_params()
    assert p.actuator == "piezo" and (p.u_min, p.u_max) == (-200.0, 200.0)
    assert p.actuator_gain == pytest.approx(p.k_e / (p.k_e + p.k_pzt) * p.g_pzt)
    assert p.command_for_normal_force(p.normal_force(123.0)) == pytest.approx(123.0)


def test_to_array_layout() -> None:
    p = ideal_params(friction_model="coulomb", frequency=50.0, dt=1e-5)
    a = p.to_array()
    assert a.shape == (N_PARAMS,) and a.dtype == np.float64 and np.all(np.isfinite(a[:13]))
    assert a[P_MODEL] == 1.0 and a[P_DT] == 1e-5 and a[P_OMEGA] == pytest.approx(2 * math.pi * 50.0)
    assert (a[P_FN_OFFSET], a[P_FN_GAIN]) == (0.0, 1.0)
