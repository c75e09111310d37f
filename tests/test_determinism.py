"""Determinism: bit-identical trajectories across processes and between the scalar and batched kernels.

* the same seed gives the same bytes (observations, rewards, ledgers) in two fresh Python
  processes, one with a single numba thread and one with two, and with different hash seeds;
* the batched control-step kernel (``env_step_batch``, advance + ledger + observation) with one
  parameter row per system equals the scalar ``env_step`` row by row, bit for bit;
* different seeds give different trajectories.

(Same-process seeding and the vector env against the single env are in ``tests/test_envs.py``,
the simulator's ``advance_batch`` against ``advance`` in ``tests/test_batched.py``.)
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from frictiongym.envs.core.kernel import new_state
from frictiongym.envs.core.layout import N_OUT
from frictiongym.envs.core.params import make_params
from frictiongym.envs.spaces import FREQUENCY_SCALE, SCALES
from frictiongym.envs.step_kernel import N_INFO, env_step, env_step_batch, new_ledger

#: A rollout of the Random id's vector env (per-copy scenarios) and of a single LuGre env with
#: observation noise and a random start, under seeded random actions: one SHA-256 of every
#: observation, reward and ledger value. Run in this process and in fresh ones.
ROLLOUT_FN = """
def rollout_hash(seed):
    import hashlib
    import gymnasium as gym, numpy as np
    import frictiongym
    h = hashlib.sha256()
    venv = gym.make_vec("frictiongym/FrictionDamperRandom-v0", num_envs=8, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(seed)
    obs, _ = venv.reset(seed=seed)
    h.update(obs.tobytes())
    for _ in range(600):
        obs, rew, term, trunc, info = venv.step(rng.uniform(-1.0, 1.0, (8, 1)).astype(np.float32))
        h.update(obs.tobytes()); h.update(rew.tobytes()); h.update(info["p_dis"].tobytes())
    for value in venv.unwrapped.ledger().values():
        h.update(value.tobytes())
    env = gym.make("frictiongym/FrictionDamper-v0", full_state=True, obs_noise=0.01, start="random")
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    h.update(obs.tobytes())
    for _ in range(300):
        obs, rew, term, trunc, info = env.step(env.action_space.sample())
        h.update(obs.tobytes()); h.update(np.float64(rew).tobytes())
        if trunc:
            obs, _ = env.reset()
    h.update(np.array(list(info["ledger"].values())).tobytes())
    return h.hexdigest()
"""
ROLLOUT_SCRIPT = ROLLOUT_FN + "\nimport sys\nprint(rollout_hash(int(sys.argv[1])))\n"


def _rollout_hash_here(seed: int) -> str:
    namespace: dict[str, object] = {}
    exec(ROLLOUT_FN, namespace)  # the same code as the subprocesses run
    return namespace["rollout_hash"](seed)  # type: ignore[operator]


def _start_rollout(seed: int, threads: int, hash_seed: int) -> subprocess.Popen[str]:
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads), "PYTHONHASHSEED": str(hash_seed)}
    return subprocess.Popen(
        [sys.executable, "-c", ROLLOUT_SCRIPT, str(seed)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


@pytest.mark.slow
def test_same_seed_bit_identical_across_processes_and_thread_counts() -> None:
    # two fresh processes, one with 1 numba thread and one with 2, different hash seeds
    procs = [_start_rollout(7, 1, 1), _start_rollout(7, 2, 2)]
    here, other_seed = _rollout_hash_here(7), _rollout_hash_here(8)
    hashes = []
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        hashes.append(out.strip())
    assert len(here) == 64
    assert hashes == [here, here]
    assert other_seed != here


def _row_params(n: int) -> np.ndarray:
    """n parameter rows: both presets, both friction laws, spread frequencies, an amplifier lag."""
    rows = []
    for i in range(n):
        preset = ("paper", "ideal")[i % 2]
        model = ("lugre", "coulomb")[(i // 2) % 2]
        extra = {"amp_bandwidth": 500.0, "amp_slew_rate": 2e5} if i % 3 == 0 else {}
        rows.append(
            make_params(preset, friction_model=model, frequency=30.0 + 17.0 * i, phase=0.3 * i, **extra).to_array()
        )
    return np.array(rows)


@pytest.mark.parametrize("obs_size", [7, 8, 9, 10])
def test_batched_step_kernel_equals_scalar_kernel_row_by_row(obs_size: int) -> None:
    n, n_sub, steps = 12, 25, 120
    p = _row_params(n)
    rng = np.random.default_rng(3)
    s = np.array([new_state(p[i], x0=rng.uniform(-5e-4, 5e-4), v0=rng.uniform(-0.2, 0.2)) for i in range(n)])
    led = np.array([new_ledger(p[i], s[i]) for i in range(n)])
    s_ref, led_ref = s.copy(), led.copy()
    out, out_ref = np.zeros((n, N_OUT)), np.zeros((n, N_OUT))
    obs, obs_ref = np.zeros((n, obs_size), np.float32), np.zeros((n, obs_size), np.float32)
    info, info_ref = np.zeros((n, N_INFO)), np.zeros((n, N_INFO))
    # per-row observation scales (as obs_range="adaptive" gives them), the layout from the size
    base = SCALES[: 9 if obs_size >= 9 else 7]
    scale = np.tile(np.append(base, FREQUENCY_SCALE) if obs_size in (8, 10) else base, (n, 1))
    scale[:, :3] *= rng.uniform(0.2, 5.0, (n, 1))
    for _ in range(steps):
        a = rng.uniform(-1.25, 1.25, n)  # beyond [-1, 1]: the saturation is exercised too
        env_step_batch(p, s, a, n_sub, out, led, scale, obs, info)
        for i in range(n):
            env_step(p[i], s_ref[i], a[i], n_sub, out_ref[i], led_ref[i], scale[i], obs_ref[i], info_ref[i])
        assert np.array_equal(s, s_ref) and np.array_equal(out, out_ref)
        assert np.array_equal(led, led_ref) and np.array_equal(obs, obs_ref)
        assert np.array_equal(info, info_ref)
    assert np.isfinite(s).all() and np.ptp(s[:, 1]) > 0.0  # the rows really differ


def test_different_seeds_differ_in_the_vector_env() -> None:
    import gymnasium as gym

    import frictiongym  # noqa: F401

    def run(seed: int) -> np.ndarray:
        venv = gym.make_vec("frictiongym/FrictionDamperRandom-v0", num_envs=4, vectorization_mode="vector_entry_point")
        obs, _ = venv.reset(seed=seed)
        frames = [obs]
        for _ in range(50):
            obs, *_ = venv.step(np.zeros((4, 1), np.float32))
            frames.append(obs)
        return np.array(frames)

    a, b, c = run(1), run(1), run(2)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
