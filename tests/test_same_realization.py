"""The scenario is the only way in: the same seed and scenario give the same realization, bit for
bit, on every path that builds an env, for every excitation family.

The reference is ``gym.make(id, **kwargs)`` reset with a seed. Every other path (``gym.make_vec``
with the vector entry point, :func:`frictiongym.envs.make.make_env`/``make_vec``, the SB3
adapter, evaluation, tuning, training's env and its held-out evaluation env) is run as the
package runs it; a spy on the native vector env (which every batched path builds) records the
seeds each copy was reset with, the excitation samples it realized, and the actions,
observations and rewards of its first steps. Each copy must then equal the reference env reset
with that copy's seed and given the same actions: same excitation samples, same phase, same
observations (noise included) and rewards, compared with ``numpy.array_equal``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import frictiongym  # noqa: F401
from frictiongym.agents.registry import make_agent
from frictiongym.agents.tuning import TuningSetup, score_candidates
from frictiongym.envs.make import make_env, make_vec
from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv
from frictiongym.envs.scenario import Scenario
from frictiongym.envs.vector import FrictionDamperVectorEnv
from frictiongym.eval.evaluate import EvalSettings, evaluate_agent
from frictiongym.train.callbacks import eval_vector_env
from frictiongym.train.config import TrainConfig
from frictiongym.train.trainer import make_training_env

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
#: steps compared per copy (a fifth of the 0.05 s episode at 2 kHz)
STEPS = 20
#: what every family shares: short episodes, sensor noise and a random start (both drawn from
#: each copy's generator, so a copy seeded differently cannot pass)
COMMON = {"episode_duration": 0.05, "obs_noise": 0.05, "start": "random"}


def _record_file(folder: Any) -> str:
    """A 0.5 s recorded force (CSV, time,force) long enough for random offsets."""
    t = np.arange(0.0, 0.5, 1e-4)
    force = 60.0 * np.sin(2 * np.pi * 50.0 * t) + 20.0 * np.sin(2 * np.pi * 130.0 * t + 0.3)
    path = folder / "force.csv"
    np.savetxt(path, np.column_stack([t, force]), delimiter=",", header="time,force", comments="")
    return str(path)


#: one excitation per family (``None``: the single tone of the physics)
FAMILIES: dict[str, Any] = {
    "tone": None,
    "tones": {"kind": "tones", "frequencies": [40.0, 90.0], "amplitudes": [30.0, 50.0]},
    "band": {"kind": "band", "centre": 60.0, "bandwidth": 30.0, "rms": 40.0},
    "ou": {"kind": "ou", "correlation_time": 0.004, "rms": 40.0},
    "sweep": {"kind": "sweep", "f_start": 30.0, "f_end": 150.0, "amplitude": 70.0, "law": "log"},
    "transient": {"kind": "transient", "shape": "burst", "peak": 120.0, "delay": 0.005, "delay_jitter": 0.01},
    "record": {"kind": "record", "path": "<file>", "scale": 1.5, "random_offset": True},
}


@pytest.fixture(params=list(FAMILIES))
def kwargs(request: Any, tmp_path: Any) -> dict[str, Any]:
    exc = FAMILIES[request.param]
    if request.param == "tone":
        return dict(COMMON)
    if exc["kind"] == "record":
        exc = {**exc, "path": _record_file(tmp_path)}
    return {**COMMON, "excitation": exc}


class VecSpy:
    """Records, per native vector env built while installed, each reset's per-copy seeds and
    excitation samples and the first :data:`STEPS` steps' actions, observations and rewards."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.envs: list[dict[str, Any]] = []
        spy = self
        real_reset, real_step = FrictionDamperVectorEnv.reset, FrictionDamperVectorEnv.step

        def reset(env: FrictionDamperVectorEnv, *, seed: Any = None, options: Any = None) -> Any:
            obs, info = real_reset(env, seed=seed, options=options)
            if not hasattr(env, "_spy"):
                env._spy = {"scenario": env.scenario, "resets": [], "steps": []}  # type: ignore[attr-defined]
                spy.envs.append(env._spy)  # type: ignore[attr-defined]
            forcing = None if env._core.forcing is None else env._core.forcing.copy()
            phases = np.array([p.phase for p in env.params])
            env._spy["resets"].append((env._seed_list(seed), forcing, phases, obs.copy()))  # type: ignore[attr-defined]
            env._spy["steps"] = []  # type: ignore[attr-defined]
            return obs, info

        def step(env: FrictionDamperVectorEnv, actions: Any) -> Any:
            out = real_step(env, actions)
            steps = env._spy["steps"]  # type: ignore[attr-defined]
            if len(steps) < STEPS:
                a = np.asarray(actions, np.float64).reshape(env.num_envs)
                steps.append((a.copy(), out[0].copy(), np.asarray(out[1]).copy()))
            return out

        monkeypatch.setattr(FrictionDamperVectorEnv, "reset", reset)
        monkeypatch.setattr(FrictionDamperVectorEnv, "step", step)


def _reference(kwargs: dict[str, Any], seed: int, actions: list[float]) -> dict[str, Any]:
    """The single env of ``gym.make`` reset with ``seed`` and given ``actions``."""
    env = gym.make(IDEAL, **kwargs)
    obs, info = env.reset(seed=seed)
    core = env.unwrapped._core
    out: dict[str, Any] = {
        "forcing": None if core.forcing is None else core.forcing[0].copy(),
        "phase": info["params"].phase,
        "obs": [obs],
        "reward": [],
    }
    for a in actions:
        obs, r, *_ = env.step(np.array([a]))  # float64: the value the vector env stepped with
        out["obs"].append(obs)
        out["reward"].append(r)
    return out


def _check_copies(record: dict[str, Any], kwargs: dict[str, Any], scenario: Scenario) -> int:
    """Every copy of a recorded vector env against the reference of its seed; the copies checked."""
    assert record["scenario"] == scenario
    seeds, forcing, phases, obs0 = record["resets"][-1]
    assert record["steps"], "the path stepped no env"
    checked = 0
    for i, seed in enumerate(seeds):
        assert seed is not None, "every copy of every path is seeded"
        ref = _reference(kwargs, seed, [float(a[i]) for a, _, _ in record["steps"]])
        if forcing is None:
            assert ref["forcing"] is None
        else:
            assert np.array_equal(forcing[i], ref["forcing"]), f"copy {i} (seed {seed}): excitation samples differ"
        assert phases[i] == ref["phase"]
        assert np.array_equal(obs0[i], ref["obs"][0]), f"copy {i} (seed {seed}): reset observation differs"
        for k, (_, obs, reward) in enumerate(record["steps"]):
            assert np.array_equal(obs[i], ref["obs"][k + 1]), f"copy {i} (seed {seed}): observation {k + 1} differs"
            assert reward[i] == ref["reward"][k], f"copy {i} (seed {seed}): reward {k + 1} differs"
        checked += 1
    return checked


def _actions(n: int, k: int) -> np.ndarray:
    """A fixed action sequence, one column per copy, representable in float32."""
    return np.full((n, 1), np.sin(0.37 * k + 0.2), np.float32)


def _drive(venv: Any, n: int) -> None:
    """:data:`STEPS` steps of the fixed actions (Gymnasium's and SB3's vector ``step`` alike)."""
    for k in range(STEPS):
        venv.step(_actions(n, k))


def test_the_realization_differs_between_seeds(kwargs):
    # the comparisons below would be empty if a family drew nothing from the seed
    a, b = _reference(kwargs, 1, [0.0]), _reference(kwargs, 2, [0.0])
    assert not np.array_equal(a["obs"][0], b["obs"][0])
    if a["forcing"] is None:
        assert a["phase"] != b["phase"]
    else:
        assert not np.array_equal(a["forcing"], b["forcing"])


def test_env_builders_give_the_reference_realization(kwargs, monkeypatch):
    sc = Scenario.from_env_id(IDEAL, **kwargs)
    # the single env of the scenario, without gym.make
    env = make_env(sc)
    obs, info = env.reset(seed=11)
    ref = _reference(kwargs, 11, [float(_actions(1, k)[0, 0]) for k in range(STEPS)])
    assert info["params"].phase == ref["phase"] and np.array_equal(obs, ref["obs"][0])
    if ref["forcing"] is not None:
        assert np.array_equal(env._core.forcing[0], ref["forcing"])
    for k in range(STEPS):
        obs, r, *_ = env.step(_actions(1, k)[0])
        assert np.array_equal(obs, ref["obs"][k + 1]) and r == ref["reward"][k]

    spy = VecSpy(monkeypatch)
    # gym.make_vec (the vector entry point) and make_vec: copy i seeded with seed + i
    for venv in (
        gym.make_vec(IDEAL, num_envs=3, vectorization_mode="vector_entry_point", **kwargs),
        make_vec(sc, 3),
    ):
        venv.reset(seed=20)
        _drive(venv, 3)
    # the SB3 adapter, seeded as SB3 seeds it (copy i: seed + i)
    adapter = FrictionDamperSB3VecEnv(2, env_id=IDEAL, **kwargs)
    adapter.seed(30)
    adapter.reset()
    _drive(adapter, 2)
    assert len(spy.envs) == 3
    assert sum(_check_copies(rec, kwargs, sc) for rec in spy.envs) == 8
    assert [r["resets"][-1][0] for r in spy.envs] == [[20, 21, 22], [20, 21, 22], [30, 31]]


def test_evaluation_and_tuning_give_the_reference_realization(kwargs, monkeypatch):
    sc = Scenario.from_env_id(IDEAL, **kwargs)
    spy = VecSpy(monkeypatch)
    # evaluation: a constant command, the settings' length equal to the scenario's
    settings = EvalSettings(seeds=(4, 9), episodes=1, episode_duration=0.05, transient=0.01)
    evaluate_agent(make_agent("constant:60", sc), sc, settings, reference_power=(None, 1.0))
    assert len(spy.envs) == 1
    assert _check_copies(spy.envs[0], kwargs, sc) == 2
    # tuning: two candidates scored on the same episodes (common random numbers)
    setup = TuningSetup(episodes=2, duration=0.05, transient=0.01, seed=5)

    def policy_for_rows(rows: np.ndarray) -> Any:
        levels = np.where(rows == 0, -0.4, 0.3).astype(np.float32).reshape(-1, 1)
        return lambda obs, state, starts: (levels, state)

    score_candidates(sc, policy_for_rows, 2, setup)
    assert len(spy.envs) == 2
    assert _check_copies(spy.envs[1], kwargs, sc) == 4
    assert spy.envs[1]["resets"][-1][0] == [5, 6, 5, 6]


def test_training_envs_give_the_reference_realization(kwargs, monkeypatch):
    sc = Scenario.from_env_id(IDEAL, **kwargs)
    spy = VecSpy(monkeypatch)
    config = TrainConfig(algo="ppo", scenario=sc, n_envs=2, seed=40, eval_freq=0)
    train_env = make_training_env(config, None)
    train_env.seed(config.seed)
    train_env.reset()
    _drive(train_env, 2)
    held_out = eval_vector_env(config, 2)
    held_out.reset(seed=config.eval_seed)
    _drive(held_out, 2)
    assert len(spy.envs) == 2
    assert sum(_check_copies(rec, kwargs, sc) for rec in spy.envs) == 4
    assert spy.envs[0]["resets"][-1][0] == [40, 41]
