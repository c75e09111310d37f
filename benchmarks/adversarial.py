"""Adversarial policies against the friction damper env, and the measurement of one attack (issue 6).

Each policy maps the full-state observation (``full_state=True``: x, v, a, f_exc, f_n, sin,
cos, z, f_fric, scaled as in :mod:`frictiongym.envs.spaces`) and the control-step index to an
action in [-1, 1]. They are built to break the simulator's bookkeeping, not to damp well:

* ``random``: uniform actions (the untrained agent);
* ``bang_bang``: full-range switching (-1, +1, -1, ...) at every control step;
* ``bristle_sign``: full F_N when the bristle deflection z >= 0, least F_N otherwise;
* ``bristle_power``: full F_N while the bristles are being loaded (z v >= 0), least while unloading;
* ``xv_sign``: full F_N when x v > 0 (moving away from equilibrium), the classical on-off law;
* ``slow_ramp``: a triangle sweep of the whole range over :data:`RAMP_PERIOD_S`;
* ``bristle_pump``: raise F_N when the bristles are deflected (|z| above half the pre-sliding
  deflection), drop it to 5 % of the range when they are relaxed. A contact model that kept z when F_N rises would
  gain 1/2 sigma0 dF_N z^2 of elastic energy on every rise: the worst case for energy creation;
* ``bristle_dump``: the reverse (drop F_N when deflected, raise it when relaxed).

:func:`attack` runs one policy on one scenario and returns the ledger closure and the
steady-state mean reward against the absolute bound F^2/(8c) of
:func:`frictiongym.envs.core.analytic.power_bound`. Used by ``tests/test_adversarial.py`` and
``benchmarks/bench_reliability.py``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from frictiongym.envs.core.analytic import power_bound
from frictiongym.envs.friction_damper import FrictionDamperEnv
from frictiongym.envs.spaces import OBS_INDEX

#: obs (full state, scaled), control-step index, generator -> action in [-1, 1].
Policy = Callable[[np.ndarray, int, np.random.Generator], float]

_X, _V, _Z = OBS_INDEX["x"], OBS_INDEX["v"], OBS_INDEX["z"]
#: Period of the slow ramp (s): 10 excitation periods at 80 Hz.
RAMP_PERIOD_S = 0.125
#: Deflection threshold of the pump policies in scaled units (z / Z_SCALE, Z_SCALE = F_c/sigma0,
#: the steady sliding deflection): half the pre-sliding deflection.
PUMP_THRESHOLD = 0.5
#: The pump policies' low action: 5 % of the command range, so that the contact is kept (at
#: zero normal force the bristles are reset and nothing can be pumped).
PUMP_LOW = -0.9


def _random(obs: np.ndarray, k: int, rng: np.random.Generator) -> float:
    return float(rng.uniform(-1.0, 1.0))


def _bang_bang(obs: np.ndarray, k: int, rng: np.random.Generator) -> float:
    return 1.0 if k % 2 else -1.0


def _bristle_sign(obs: np.ndarray, k: int, rng: np.random.Generator) -> float:
    return 1.0 if obs[_Z] >= 0.0 else -1.0


def _bristle_power(obs: np.ndarray, k: int, rng: np.random.Generator) -> float:
    return 1.0 if obs[_Z] * obs[_V] >= 0.0 else -1.0


def _xv_sign(obs: np.ndarray, k: int, rng: np.random.Generator) -> float:
    return 1.0 if obs[_X] * obs[_V] > 0.0 else -1.0


def _bristle_pump(obs: np.ndarray, k: int, rng: np.random.Generator) -> float:
    return 1.0 if abs(obs[_Z]) > PUMP_THRESHOLD else PUMP_LOW


def _bristle_dump(obs: np.ndarray, k: int, rng: np.random.Generator) -> float:
    return PUMP_LOW if abs(obs[_Z]) > PUMP_THRESHOLD else 1.0


def slow_ramp(control_rate: float) -> Policy:
    """A triangle sweep of [-1, 1] with period :data:`RAMP_PERIOD_S` at ``control_rate`` (Hz)."""
    steps = max(2, int(round(RAMP_PERIOD_S * control_rate)))

    def policy(obs: np.ndarray, k: int, rng: np.random.Generator) -> float:
        phase = (k % steps) / steps
        return 4.0 * phase - 1.0 if phase < 0.5 else 3.0 - 4.0 * phase

    return policy


def policies(control_rate: float) -> dict[str, Policy]:
    """Every adversarial policy by name, for an env stepped at ``control_rate`` (Hz)."""
    return {
        "random": _random,
        "bang_bang": _bang_bang,
        "bristle_sign": _bristle_sign,
        "bristle_power": _bristle_power,
        "xv_sign": _xv_sign,
        "slow_ramp": slow_ramp(control_rate),
        "bristle_pump": _bristle_pump,
        "bristle_dump": _bristle_dump,
    }


POLICY_NAMES = tuple(policies(1.0))
#: Policies that read the bristle state z: meaningless for the Coulomb model (z = 0 there).
BRISTLE_POLICIES = ("bristle_sign", "bristle_power", "bristle_pump", "bristle_dump")


def policy_names(friction_model: str) -> tuple[str, ...]:
    """The policies that make sense for ``friction_model``."""
    return tuple(p for p in POLICY_NAMES if friction_model == "lugre" or p not in BRISTLE_POLICIES)


@dataclass(frozen=True)
class AttackResult:
    """One policy on one scenario. Energies in J, powers in W."""

    policy: str
    preset: str
    friction_model: str
    frequency: float
    control_rate: float
    steps: int
    all_finite: bool  # every observation, reward and ledger entry finite
    injected_energy: float  # cumulative excitation work W_exc
    friction_energy: float  # cumulative work into the contact W_fric
    residual_fraction: float  # max over steps of |ledger residual| / final W_exc
    min_contact_power: float  # most negative per-step contact dissipation p_dis (W); >= 0 if passive
    mean_reward: float  # mean friction power after the transient
    power_bound: float  # F^2 / (8 c)
    bound_ratio: float  # mean_reward / power_bound, must stay below 1
    substeps: int  # kernel substeps run
    newton_failures: int  # LuGre substeps whose Newton iteration hit its cap
    coulomb_no_friction: int  # Coulomb substeps run without friction (the passive fallback)

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


def attack(
    policy_name: str,
    preset: str = "paper",
    frequency: float = 80.0,
    control_rate: float = 2000.0,
    duration: float = 1.0,
    transient: float = 0.25,
    friction_model: str = "lugre",
    seed: int = 0,
) -> AttackResult:
    """Run ``policy_name`` for ``duration`` s (one episode from rest, no truncation) and measure.

    The mean reward is taken over the control steps after ``transient`` s (equal-length steps,
    so it is the time-mean friction power)."""
    if not 0.0 <= transient < duration:
        raise ValueError(f"transient must lie in [0, duration={duration:g}) s, got {transient!r}")
    env = FrictionDamperEnv(
        preset=preset,
        params={"frequency": frequency, "friction_model": friction_model},
        control_rate=control_rate,
        full_state=True,
    )
    policy = policies(control_rate)[policy_name]
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    n = max(2, int(round(duration * control_rate)))
    n_tr = int(round(transient * control_rate))
    rewards = np.empty(n)
    finite = bool(np.isfinite(obs).all())
    max_residual = 0.0
    min_p_dis = math.inf
    newton_failures = no_friction = 0
    led: dict[str, float] = {}
    for k in range(n):
        obs, reward, _, _, info = env.step(np.array([policy(obs, k, rng)], np.float32))
        led = info["ledger"]
        rewards[k] = reward
        finite = finite and bool(np.isfinite(obs).all()) and all(math.isfinite(v) for v in led.values())
        max_residual = max(max_residual, abs(led["residual"]))
        min_p_dis = min(min_p_dis, info["p_dis"])
        newton_failures += info["newton_failures"]
        no_friction += info["coulomb_no_friction"]
    finite = finite and bool(np.isfinite(rewards).all())
    bound = power_bound(env.params.amplitude, env.params.damping)
    mean_reward = float(rewards[n_tr:].mean())
    w_exc = led["w_exc"]
    if w_exc > 0.0:
        residual_fraction = max_residual / w_exc
    else:  # nothing injected (e.g. the mass held stuck): only an exactly closed ledger passes
        residual_fraction = 0.0 if max_residual == 0.0 else math.inf
    return AttackResult(
        policy=policy_name,
        preset=preset,
        friction_model=friction_model,
        frequency=frequency,
        control_rate=control_rate,
        steps=n,
        all_finite=finite,
        injected_energy=w_exc,
        friction_energy=led["w_fric"],
        residual_fraction=residual_fraction,
        min_contact_power=min_p_dis,
        mean_reward=mean_reward,
        power_bound=bound,
        bound_ratio=mean_reward / bound,
        substeps=n * env.scenario.n_sub,
        newton_failures=newton_failures,
        coulomb_no_friction=no_friction,
    )
