"""Property-based tests of the env and the simulator over admissible and inadmissible inputs (issue 6).

Hypothesis draws whole scenarios inside the admissible region of
:class:`~frictiongym.envs.core.params.DamperParams` (mechanics, friction law and its parameters,
preload, command range, amplifier lag, frequency 10-200 Hz, amplitude, control rate, start) and
any action sequence inside the action space, and checks that

* observations, rewards and ``info`` stay finite (observations inside the Box);
* the energy ledger closes: |residual| <= 1e-6 of the gross energy moved (excitation work,
  viscous and contact losses, initial and current stored energy);
* with the excitation off the stored energy never rises from one control step to the next
  (beyond round-off), whatever the normal force does;
* inadmissible values raise ``ValueError`` naming the field, both from ``DamperParams`` and from
  ``gym.make(..., params=...)``, at construction.

``max_examples`` is modest and the substeps per example are capped, so the file runs in seconds.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import frictiongym  # noqa: F401  (registers the ids)
from frictiongym.envs.core.params import DEFAULT_DT, DamperParams, default_sigma1, make_params
from frictiongym.envs.friction_damper import FrictionDamperEnv

PROPERTY_SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
#: The issue's closure target: the ledger may leave 1e-6 of the energy moved unaccounted for.
LEDGER_TARGET = 1e-6
#: Energy a passive contact may appear to create in one step (round-off), relative to the gross energy.
PASSIVITY_ROUND_OFF = 1e-12
#: Round-off allowance on the stored energy between steps, relative to the initial stored energy.
ENERGY_ROUND_OFF = 1e-12
#: Substep budget per example (keeps the file fast when a draw needs a small dt).
SUBSTEP_BUDGET = 200_000
#: Most control steps per example.
MAX_STEPS = 200

ENV_IDS = {"paper": "frictiongym/FrictionDamper-v0", "ideal": "frictiongym/FrictionDamperIdeal-v0"}


def _log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e)


def _zero_or_between(lo: float, hi: float, signed: bool = False) -> st.SearchStrategy[float]:
    """0, or a magnitude in [lo, hi] (no subnormal energies, where relative round-off is meaningless)."""
    magnitudes = st.floats(lo, hi)
    return (
        st.one_of(st.just(0.0), magnitudes, magnitudes.map(lambda v: -v))
        if signed
        else st.one_of(st.just(0.0), magnitudes)
    )


@st.composite
def admissible_params(draw: st.DrawFn, amplitude: float | None = None) -> tuple[str, dict[str, Any]]:
    """A preset and a dict of DamperParams overrides that validates (dt shrunk until it does)."""
    preset = draw(st.sampled_from(["paper", "ideal"]))
    model = draw(st.sampled_from(["lugre", "coulomb"]))
    mass = draw(_log_uniform(0.03, 2.0))
    mu_c = draw(st.floats(0.05, 1.0))
    mu_s = mu_c * draw(st.floats(1.0, 2.0))
    sigma0 = mu_c / draw(_log_uniform(1e-6, 1e-4))  # pre-sliding deflection 1-100 um
    sigma2 = draw(st.floats(0.0, 1.0))
    v_d = draw(st.one_of(st.just(math.inf), _log_uniform(1e-3, 0.1)))
    # Passivity (DamperParams._validate_passivity): with a constant sigma1 the classical
    # sigma2 >= sigma1 (mu_s - mu_c)/mu_c, else sigma1 v_d <= 4 mu_c sqrt(2e). Capped at 5x the
    # default so that dt (which must dominate the micro-damping) stays reasonable.
    cap = 5.0 * default_sigma1(sigma0, mass, 90.0)
    if math.isinf(v_d):
        limit = sigma2 * mu_c / (mu_s - mu_c) if mu_s > mu_c else cap
    else:
        limit = max(4.0 * mu_c * math.sqrt(2.0 * math.e) / v_d, sigma2 * mu_c / (mu_s - mu_c) if mu_s > mu_c else cap)
    sigma1 = min(limit, cap) * draw(st.floats(0.0, 1.0))
    kw: dict[str, Any] = {
        "friction_model": model,
        "mass": mass,
        "stiffness": draw(_log_uniform(1e3, 1e5)),
        "damping": draw(st.floats(0.0, 50.0)),
        "frequency": draw(st.floats(10.0, 200.0)),
        "amplitude": draw(_zero_or_between(1e-3, 200.0)) if amplitude is None else amplitude,
        "mu_c": mu_c,
        "mu_s": mu_s,
        "v_s": draw(_log_uniform(1e-3, 0.1)),
        "sigma0": sigma0,
        "sigma1": sigma1,
        "sigma2": sigma2,
        "v_d": v_d,
        "amp_bandwidth": draw(st.one_of(st.just(math.inf), _log_uniform(10.0, 1e4))),
        "amp_slew_rate": draw(st.one_of(st.just(math.inf), _log_uniform(1e2, 1e6))),
    }
    if preset == "paper":
        u_min = draw(st.floats(-200.0, 150.0))
        preload = draw(st.floats(0.0, 500.0))
        kw.update(u_min=u_min, u_max=draw(st.floats(u_min + 10.0, 200.0)), preload=preload)
        if "pad_force_loss" in DamperParams.__dataclass_fields__:  # part of F_N off the pads, <= preload
            kw["pad_force_loss"] = preload * draw(st.floats(0.0, 1.0))
    else:
        u_min = draw(st.floats(0.0, 100.0))
        kw.update(u_min=u_min, u_max=draw(st.floats(u_min + 1.0, 400.0)))
    dt = DEFAULT_DT
    for _ in range(12):  # the unique-implicit-step condition may need a smaller dt
        try:
            make_params(preset, dt=dt, **kw)
            break
        except ValueError as exc:
            if not str(exc).startswith("dt must lie"):
                raise
            dt /= 4.0
    kw["dt"] = dt
    return preset, kw


@st.composite
def scenarios(draw: st.DrawFn, amplitude: float | None = None) -> dict[str, Any]:
    """Keyword arguments of ``FrictionDamperEnv``: admissible params, control rate, start, state."""
    preset, params = draw(admissible_params(amplitude))
    control_rate = min(draw(_log_uniform(200.0, 2e4)), 1.0 / params["dt"])
    return {
        "preset": preset,
        "params": params,
        "control_rate": control_rate,
        "start": draw(st.sampled_from(["rest", "random"])),
        "full_state": draw(st.booleans()),
    }


actions = st.lists(st.floats(-1.0, 1.0, width=32), min_size=1, max_size=50)


def _n_steps(env: FrictionDamperEnv) -> int:
    return max(3, min(MAX_STEPS, SUBSTEP_BUDGET // env.scenario.n_sub))


def _gross_energy(led: dict[str, float]) -> float:
    return abs(led["w_exc"]) + led["w_visc"] + abs(led["d_fric"]) + led["stored_energy"] + led["stored_energy_initial"]


@pytest.mark.slow
@PROPERTY_SETTINGS
@given(kwargs=scenarios(), seq=actions, seed=st.integers(0, 2**32 - 1))
def test_any_admissible_scenario_and_actions_stay_finite_and_close_the_ledger(
    kwargs: dict[str, Any], seq: list[float], seed: int
) -> None:
    env = FrictionDamperEnv(**kwargs)
    obs, _ = env.reset(seed=seed)
    assert env.observation_space.contains(obs)
    for k in range(_n_steps(env)):
        obs, reward, terminated, truncated, info = env.step(np.array([seq[k % len(seq)]], np.float32))
        assert np.isfinite(obs).all() and env.observation_space.contains(obs), (k, obs)
        assert math.isfinite(reward), (k, reward)
        assert not terminated
        led = info["ledger"]
        assert all(math.isfinite(v) for v in led.values()), (k, led)
        assert all(math.isfinite(info[key]) for key in ("p_dis", "p_fric", "p_inj", "p_visc", "f_n", "u_n", "f_fric"))
        assert abs(led["residual"]) <= LEDGER_TARGET * _gross_energy(led), (k, led)
        # passivity of the contact, step by step: it may create energy only at round-off level
        assert info["p_dis"] * env.scenario.control_period >= -PASSIVITY_ROUND_OFF * _gross_energy(led), (k, info)


@PROPERTY_SETTINGS
@given(
    kwargs=scenarios(amplitude=0.0),
    seq=actions,
    x0=_zero_or_between(1e-7, 2e-3, signed=True),
    v0=_zero_or_between(1e-5, 1.0, signed=True),
)
def test_stored_energy_never_rises_with_the_excitation_off(
    kwargs: dict[str, Any], seq: list[float], x0: float, v0: float
) -> None:
    env = FrictionDamperEnv(**kwargs)
    env.reset(seed=0, options={"x0": x0, "v0": v0})
    e0 = env.ledger["stored_energy"]
    previous = e0
    for k in range(_n_steps(env)):
        _, _, _, _, info = env.step(np.array([seq[k % len(seq)]], np.float32))
        stored = info["ledger"]["stored_energy"]
        assert info["ledger"]["w_exc"] == 0.0
        assert stored <= previous + ENERGY_ROUND_OFF * e0, (k, previous, stored, e0)
        previous = stored


# ---------------------------------------------------------------------------- inadmissible values
_NAN_INF = [math.nan, math.inf, -math.inf]
_NEG = st.floats(max_value=-1e-300, allow_infinity=False, allow_nan=False)
_NON_POS = st.one_of(st.just(0.0), _NEG)

#: Inadmissible values per field. Every float field rejects NaN; ``inf`` is allowed only for
#: v_d, amp_bandwidth and amp_slew_rate (documented: constant sigma1, ideal amplifier).
#: ``sigma1=nan`` is not here: NaN is DamperParams' sentinel for "default sigma1"
#: (``default_sigma1`` at the preload), so it is accepted by design.
BAD_VALUES: dict[str, st.SearchStrategy[Any]] = {
    **{
        name: st.one_of(_NON_POS, st.sampled_from(_NAN_INF))
        for name in ("mass", "stiffness", "dt", "sigma0", "v_s", "frequency")
    },
    **{name: st.one_of(_NEG, st.sampled_from(_NAN_INF)) for name in ("damping", "amplitude", "sigma2")},
    "sigma1": st.one_of(_NEG, st.sampled_from([math.inf, -math.inf])),
    "mu_c": st.one_of(_NON_POS, st.sampled_from(_NAN_INF), st.floats(min_value=10.001, allow_nan=False)),
    "mu_s": st.one_of(st.floats(-1.0, 0.4999), st.sampled_from(_NAN_INF)),  # below mu_c = 0.5
    "phase": st.sampled_from(_NAN_INF),
    **{
        name: st.one_of(_NON_POS, st.just(math.nan), st.just(-math.inf))
        for name in ("v_d", "amp_bandwidth", "amp_slew_rate")
    },
    **{name: st.sampled_from(_NAN_INF) for name in ("u_min", "u_max")},
    **{
        name: st.one_of(_NON_POS, st.sampled_from(_NAN_INF))
        for name in ("g_pzt", "k_pzt", "k_e", "blocking_force", "free_stroke")
    },
    "friction_model": st.sampled_from(["LuGre ", "dahl", "", "1"]),
    "actuator": st.sampled_from(["voltage", "", "PIEZO"]),
}
_NOT_NUMBERS = ["1.0", None, True, [1.0], {"value": 1.0}]


@PROPERTY_SETTINGS
@given(data=st.data(), preset=st.sampled_from(["paper", "ideal"]), name=st.sampled_from(sorted(BAD_VALUES)))
def test_inadmissible_values_raise_value_error_naming_the_field(data: st.DataObject, preset: str, name: str) -> None:
    value = data.draw(BAD_VALUES[name], label=name)
    with pytest.raises(ValueError, match=name):
        make_params(preset, **{name: value})
    with pytest.raises(ValueError, match=name):
        gym.make(ENV_IDS[preset], params={name: value})


@pytest.mark.parametrize("preset", ["paper", "ideal"])
@pytest.mark.parametrize("value", _NOT_NUMBERS, ids=repr)
@pytest.mark.parametrize("name", ["mass", "sigma0", "dt", "mu_c", "preload", "k_e"])
def test_non_numbers_raise_value_error_naming_the_field(preset: str, value: Any, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        make_params(preset, **{name: value})


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"u_min": 10.0, "u_max": 5.0}, "u_min"),
        ({"preload": -1.0}, "preload"),
        ({"preload": 899.0}, "preload"),  # outside the stack's applicability region
        ({"frequency": 200.0, "dt": 1e-3}, "dt"),  # fewer than 20 substeps per period
        ({"mass": 1e-3, "v_s": 1e-4}, "dt"),  # the Stribeck slope beats the inertia: no unique step
        ({"sigma1": 1e3, "v_d": math.inf}, "sigma1"),  # not passive
    ],
)
def test_coupled_conditions_raise_value_error_naming_the_field(changes: dict[str, float], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        DamperParams(**changes)
    with pytest.raises(ValueError, match=name):
        gym.make(ENV_IDS["paper"], params=changes)
