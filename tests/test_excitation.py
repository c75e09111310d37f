"""Excitation families beyond the single tone (issue 14, item 2).

Every family is seeded-deterministic, the energy ledger closes on each over an episode with
both friction models, the observation never holds a later sample of the realization, the
batched kernel stays bit-identical to the scalar one with a non-zero external force, ``band``
and ``ou`` have the RMS they are given (tolerance from the estimator's variance for the
process's own correlation), a sweep's instantaneous frequency starts and ends where asked,
records fail loudly and name the file, and scenarios carry the excitation through dict, YAML
and ``gym.make``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import frictiongym  # noqa: F401  (registers the ids)
from frictiongym.envs.core import ideal_params, paper_params
from frictiongym.envs.core.kernel import advance, advance_batch, new_state, stored_energy
from frictiongym.envs.core.layout import N_OUT, P_F_EXT0, P_F_EXT1
from frictiongym.envs.excitation import (
    Band,
    OrnsteinUhlenbeck,
    Record,
    Sweep,
    Tones,
    Transient,
    excitation_from_dict,
    excitation_to_dict,
    load_record,
    realize,
)
from frictiongym.envs.make import make_env
from frictiongym.envs.scenario import Scenario
from frictiongym.envs.spaces import F_SCALE

RATE = 2000.0
STEPS = 500


@pytest.fixture(scope="module")
def record_path(tmp_path_factory: pytest.TempPathFactory) -> str:
    """A 1 s recorded force (two tones and noise) at 5 kHz, as CSV."""
    path = tmp_path_factory.mktemp("rec") / "shaker.csv"
    t = np.arange(5001) / 5000.0
    rng = np.random.default_rng(42)
    f = 50.0 * np.sin(2 * math.pi * 44.0 * t) + 20.0 * np.cos(2 * math.pi * 97.0 * t) + 5.0 * rng.normal(size=t.size)
    np.savetxt(path, np.column_stack([t, f]), delimiter=",", header="time,force", comments="")
    return str(path)


def _specs(record_path: str) -> dict[str, dict]:
    """One spec of every non-tone family, with its random options on."""
    return {
        "tones": {"kind": "tones", "frequencies": [30.0, 45.0, 90.0], "amplitudes": [30.0, 40.0, 20.0]},
        "band": {"kind": "band", "centre": 45.0, "bandwidth": 20.0, "rms": 40.0},
        "ou": {"kind": "ou", "correlation_time": 0.004, "rms": 40.0},
        "sweep-linear": {"kind": "sweep", "f_start": 20.0, "f_end": 120.0, "amplitude": 80.0},
        "sweep-log": {"kind": "sweep", "f_start": 20.0, "f_end": 120.0, "amplitude": 80.0, "law": "log"},
        "pulse": {"kind": "transient", "shape": "pulse", "peak": 300.0, "width": 0.004, "delay_jitter": 0.02},
        "burst": {
            "kind": "transient",
            "shape": "burst",
            "peak": 80.0,
            "frequency": 45.0,
            "cycles": 4,
            "delay_jitter": 0.02,
        },
        "record": {"kind": "record", "path": record_path, "random_offset": True},
    }


FAMILIES = ["tones", "band", "ou", "sweep-linear", "sweep-log", "pulse", "burst", "record"]


@pytest.mark.parametrize("family", FAMILIES)
def test_every_family_is_seeded_deterministic(family: str, record_path: str) -> None:
    spec = excitation_from_dict(_specs(record_path)[family])
    a = realize(spec, np.random.default_rng(3), RATE, STEPS)
    b = realize(spec, np.random.default_rng(3), RATE, STEPS)
    c = realize(spec, np.random.default_rng(4), RATE, STEPS)
    assert a.shape == (STEPS + 1,) and np.isfinite(a).all()
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.abs(a).max() > 1.0  # a force, not zeros
    # the same through the env: equal seeds, equal observations
    env = gym.make("frictiongym/FrictionDamperIdeal-v0", excitation=_specs(record_path)[family])
    o1 = [env.reset(seed=9)[0]] + [env.step(np.array([0.2], np.float32))[0] for _ in range(20)]
    o2 = [env.reset(seed=9)[0]] + [env.step(np.array([0.2], np.float32))[0] for _ in range(20)]
    np.testing.assert_array_equal(np.array(o1), np.array(o2))


def test_deterministic_transients_and_records_repeat_across_seeds(record_path: str) -> None:
    """Without their jitter or random offset these two families are the same every episode."""
    for spec in (Transient(), Record(path=record_path)):
        np.testing.assert_array_equal(
            realize(spec, np.random.default_rng(0), RATE, STEPS), realize(spec, np.random.default_rng(1), RATE, STEPS)
        )


@pytest.mark.parametrize("model", ["lugre", "coulomb"])
@pytest.mark.parametrize("family", FAMILIES)
def test_ledger_closes_on_every_family(family: str, model: str, record_path: str) -> None:
    """A whole episode of random commands: the work of the piecewise-linear force balances
    viscous and contact dissipation and the stored energy to round-off."""
    env = gym.make(
        "frictiongym/FrictionDamperIdeal-v0",
        excitation=_specs(record_path)[family],
        params={"friction_model": model, "amp_bandwidth": 1000.0, "amp_slew_rate": 1e5},
    )
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    trunc = False
    while not trunc:
        _, _, _, trunc, info = env.step(rng.uniform(-1, 1, (1,)).astype(np.float32))
    led = info["ledger"]
    scale = abs(led["w_exc"]) + led["w_visc"] + abs(led["d_fric"]) + led["stored_energy"]
    assert led["w_visc"] > 0.0 and led["d_fric"] > 0.0  # it moved and rubbed
    assert abs(led["residual"]) <= 1e-11 * scale


@pytest.mark.parametrize("model", ["lugre", "coulomb"])
def test_ledger_closes_per_call_for_steep_external_ramps(model: str) -> None:
    """The kernel alone: ramps of hundreds of N per control step (Coulomb stops and splits
    included) and a tone on top: every call's ledger closes."""
    p = ideal_params(friction_model=model).to_array()
    s = new_state(p)
    rng = np.random.default_rng(1)
    out = np.zeros(N_OUT)
    f_prev = 0.0
    for _ in range(400):
        f_next = float(rng.uniform(-300.0, 300.0))
        p[P_F_EXT0], p[P_F_EXT1] = f_prev, f_next
        e0 = stored_energy(p, s)
        advance(p, s, float(rng.uniform(0.0, 200.0)), 25, out)
        e1 = stored_energy(p, s)
        res = out[0] - out[1] - out[3] - (e1 - e0)
        assert abs(res) <= 1e-11 * (abs(out[0]) + out[1] + abs(out[3]) + e0 + e1)
        f_prev = f_next


def test_external_force_defaults_to_zero_and_acts() -> None:
    """The entries default to 0 (the tone alone); a non-zero external force moves the mass."""
    p = paper_params().to_array()
    assert p[P_F_EXT0] == 0.0 and p[P_F_EXT1] == 0.0
    s1, s2 = new_state(p), new_state(p)
    q = p.copy()
    q[P_F_EXT0] = q[P_F_EXT1] = 25.0
    out = np.zeros(N_OUT)
    advance(p, s1, 50.0, 25, out)
    advance(q, s2, 50.0, 25, out)
    assert not np.array_equal(s1, s2)  # the external force acts


def test_batched_equals_scalar_with_external_force() -> None:
    rng = np.random.default_rng(7)
    n = 75  # two full blocks and a partial one
    plist = [
        (ideal_params if i % 2 else paper_params)(
            friction_model=("lugre", "coulomb", "lugre")[i % 3], frequency=float(rng.uniform(20, 150))
        )
        for i in range(n)
    ]
    p2d = np.stack([p.to_array() for p in plist])
    s_b = np.stack([new_state(p2d[i], x0=rng.normal(0, 1e-3), v0=rng.normal(0, 0.1)) for i in range(n)])
    s_s = s_b.copy()
    out_b, out_s = np.zeros((n, N_OUT)), np.zeros((n, N_OUT))
    f = rng.uniform(-150, 150, n)
    for _ in range(6):
        f_new = rng.uniform(-150, 150, n)
        p2d[:, P_F_EXT0], p2d[:, P_F_EXT1] = f, f_new
        f = f_new
        u = rng.uniform(-50, 250, n)
        advance_batch(p2d, s_b, u, 25, out_b)
        for i in range(n):
            advance(p2d[i], s_s[i], u[i], 25, out_s[i])
        assert np.array_equal(s_b, s_s)
        assert np.array_equal(out_b, out_s)


def test_observation_holds_no_later_sample(tmp_path: Path) -> None:
    """Two records equal up to sample K: the observations agree up to step K, and (so the test
    can fail) differ from step K + 1 on. The measured force is the current sample; no phase
    features without a tone."""
    k_split = 37
    t = np.arange(STEPS + 1) / RATE
    rng = np.random.default_rng(0)
    force = rng.uniform(-80, 80, t.size)
    other = force.copy()
    other[k_split + 1 :] = rng.uniform(-80, 80, t.size - k_split - 1)
    obs = []
    for i, f in enumerate((force, other)):
        path = tmp_path / f"r{i}.npy"
        np.save(path, np.column_stack([t, f]))
        env = gym.make("frictiongym/FrictionDamperIdeal-v0", excitation={"kind": "record", "path": str(path)})
        o = [env.reset(seed=1)[0]]
        for j in range(k_split + 5):
            o.append(env.step(np.array([np.sin(j)], np.float32))[0])
        obs.append(np.array(o))
    np.testing.assert_array_equal(obs[0][: k_split + 1], obs[1][: k_split + 1])
    assert not np.array_equal(obs[0][k_split + 1], obs[1][k_split + 1])
    np.testing.assert_allclose(obs[0][:, 3], (force[: k_split + 6] / F_SCALE).astype(np.float32), rtol=1e-6)
    assert np.all(obs[0][:, 5:7] == 0.0)


def test_tone_scenarios_keep_their_phase_features_and_keys() -> None:
    sc = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0")
    assert "excitation" not in sc.to_dict() and sc.is_tone
    assert Scenario.from_kwargs(preset="ideal", excitation={"kind": "tone"}).key == sc.key
    env = gym.make("frictiongym/FrictionDamperIdeal-v0")
    o, _ = env.reset(seed=0)
    assert o[5] ** 2 + o[6] ** 2 == pytest.approx(1.0, rel=1e-6)


def _mean_square_sd(rho: np.ndarray, n: int) -> float:
    """Standard deviation of (1/n) sum x_k^2 / sigma^2 for a stationary Gaussian sequence with
    autocorrelation rho(lag): Var = (2/n^2) sum_{i,j} rho(|i-j|)^2."""
    lags = np.arange(n)
    weight = np.where(lags == 0, n, 2 * (n - lags))
    return math.sqrt(2.0 * float(np.sum(weight * rho[:n] ** 2)) / n**2)


@pytest.mark.parametrize("family", ["band", "ou"])
def test_band_and_ou_have_their_rms_and_correlation(family: str) -> None:
    """Pooled over M independent episodes, the mean square lies within 4 standard deviations
    of rms^2 (the deviation computed from the process's own autocorrelation, so it is the
    estimator's real spread); the lag-one autocorrelation likewise."""
    m, n = 200, STEPS + 1
    dt = 1.0 / RATE
    if family == "ou":
        spec = OrnsteinUhlenbeck(correlation_time=0.004, rms=40.0)
        rho = np.exp(-np.arange(n) * dt / spec.correlation_time)
    else:
        spec = Band(centre=45.0, bandwidth=20.0, rms=40.0)
        phi, _, p, _ = spec.transition(dt)
        rho = np.empty(n)
        mk = np.eye(2)
        for k in range(n):
            rho[k] = (mk @ p)[1, 1] / p[1, 1]
            mk = phi @ mk
    x = np.stack([realize(spec, np.random.default_rng(100 + i), RATE, STEPS) for i in range(m)])
    ms = float(np.mean(x**2)) / spec.rms**2
    sd = _mean_square_sd(rho, n) / math.sqrt(m)
    assert abs(ms - 1.0) <= 4.0 * sd, (ms, sd)
    assert sd < 0.02  # the test has teeth: a 10 % RMS error would fail it
    lag1 = float(np.mean(x[:, 1:] * x[:, :-1])) / spec.rms**2
    assert abs(lag1 - rho[1]) <= 4.0 * sd
    # stationary from the first sample: the first samples alone have the variance too
    first = x[:, 0] / spec.rms
    assert abs(float(np.mean(first**2)) - 1.0) <= 4.0 * math.sqrt(2.0 / m)


@pytest.mark.parametrize("law", ["linear", "log"])
def test_sweep_instantaneous_frequency_at_start_and_end(law: str) -> None:
    """The law gives f_start at t = 0 and f_end at T; the realized samples' zero crossings
    (linear interpolation) give the local frequency of the first and last half-periods."""
    spec = Sweep(f_start=20.0, f_end=120.0, amplitude=80.0, law=law)
    steps = 4000  # 2 s at 2 kHz
    duration = steps / RATE
    assert spec.frequency(np.array([0.0, duration]), duration) == pytest.approx([20.0, 120.0], rel=1e-12)
    x = realize(spec, np.random.default_rng(0), RATE, steps)
    t = np.arange(steps + 1) / RATE
    idx = np.flatnonzero(np.sign(x[:-1]) != np.sign(x[1:]))
    tz = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    f_local = 0.5 / np.diff(tz)
    t_mid = 0.5 * (tz[1:] + tz[:-1])
    np.testing.assert_allclose(f_local[:2], spec.frequency(t_mid[:2], duration), rtol=5e-3)
    np.testing.assert_allclose(f_local[-2:], spec.frequency(t_mid[-2:], duration), rtol=5e-3)
    assert f_local[0] == pytest.approx(20.0, rel=0.05) and f_local[-1] == pytest.approx(120.0, rel=0.05)


def _write_csv(path: Path, text: str) -> str:
    path.write_text(text)
    return str(path)


def test_record_loading_errors_name_the_file(tmp_path: Path) -> None:
    bad: dict[str, str] = {
        "does not exist": str(tmp_path / "missing.csv"),
        "header row 'time,force'": _write_csv(tmp_path / "cols.csv", "t,f,g\n0,1,2\n1,2,3\n"),
        "strictly increasing": _write_csv(tmp_path / "order.csv", "time,force\n0,1\n0.1,2\n0.1,3\n"),
        "NaN": _write_csv(tmp_path / "nan.csv", "time,force\n0,1\n0.1,nan\n0.2,3\n"),
        "not a number": _write_csv(tmp_path / "text.csv", "time,force\n0,1\n0.1,abc\n"),
    }
    np.save(tmp_path / "shape.npy", np.zeros((10, 3)))
    bad["shape (n, 2)"] = str(tmp_path / "shape.npy")
    arr = np.column_stack([np.arange(10) / 10.0, np.ones(10)])
    arr[4, 0] = arr[3, 0]
    np.save(tmp_path / "order.npy", arr)
    bad["strictly increasing "] = str(tmp_path / "order.npy")
    for what, path in bad.items():
        with pytest.raises(ValueError, match=re.escape(what.strip())) as err:
            Record(path=path)
        assert path in str(err.value)
    short = tmp_path / "short.csv"
    np.savetxt(
        short, np.column_stack([np.arange(101) / 1000.0, np.ones(101)]), delimiter=",", header="time,force", comments=""
    )
    spec = Record(path=str(short))  # 0.1 s: loads, but cannot cover a 0.25 s episode
    with pytest.raises(ValueError, match="shorter than the episode") as err:
        realize(spec, np.random.default_rng(0), RATE, STEPS)
    assert str(short) in str(err.value)
    with pytest.raises(ValueError, match="shorter than the episode"):
        make_env(Scenario.from_kwargs(preset="ideal", excitation={"kind": "record", "path": str(short)})).reset(seed=0)


def test_record_is_resampled_linearly(record_path: str) -> None:
    t, f = load_record(record_path)
    x = realize(Record(path=record_path, offset=0.1, scale=2.0), np.random.default_rng(0), RATE, STEPS)
    tk = 0.1 + np.arange(STEPS + 1) / RATE
    np.testing.assert_allclose(x, 2.0 * np.interp(tk, t, f), rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("spec", "field"),
    [
        ({"kind": "band", "centre": -1.0}, "centre"),
        ({"kind": "band", "rms": float("nan")}, "rms"),
        ({"kind": "ou", "correlation_time": 0.0}, "correlation_time"),
        ({"kind": "tones", "frequencies": [10.0, 20.0], "amplitudes": [1.0]}, "amplitudes"),
        ({"kind": "sweep", "law": "cubic"}, "law"),
        ({"kind": "transient", "shape": "spike"}, "shape"),
        ({"kind": "transient", "cycles": 0}, "cycles"),
        ({"kind": "noise"}, "kind"),
        ({"kind": "band", "centre_hz": 45.0}, "unknown"),
    ],
)
def test_bad_specs_name_the_field(spec: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        excitation_from_dict(spec)


def test_frequencies_above_nyquist_and_unresolved_pulses_are_refused() -> None:
    with pytest.raises(ValueError, match="Nyquist"):
        realize(Band(centre=1200.0), np.random.default_rng(0), RATE, STEPS)
    with pytest.raises(ValueError, match="width"):
        realize(Transient(width=0.001), np.random.default_rng(0), RATE, STEPS)


def test_scenario_round_trips_with_an_excitation(tmp_path: Path, record_path: str) -> None:
    for kind, d in _specs(record_path).items():
        sc = Scenario.from_kwargs(preset="ideal", excitation=d, name=kind)
        assert not sc.is_tone and sc.params.amplitude == 0.0
        assert excitation_to_dict(sc.excitation)["kind"] == d["kind"]
        assert Scenario.from_dict(sc.to_dict()) == sc
        f = tmp_path / f"{kind}.yml"
        f.write_text(yaml.safe_dump(sc.to_dict()))
        back = Scenario.from_file(f)
        assert back == sc and back.key == sc.key and hash(back) == hash(sc)
        assert Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", **sc.env_kwargs()) == sc
    band = Scenario.from_kwargs(preset="ideal", excitation=_specs(record_path)["band"])
    assert band.key != Scenario.from_kwargs(preset="ideal").key
    assert band.replace(obs_noise=0.01).excitation == band.excitation


def test_non_tone_scenarios_refuse_tone_only_options() -> None:
    band = {"kind": "band", "centre": 45.0, "bandwidth": 20.0, "rms": 40.0}
    with pytest.raises(ValueError, match="reward_normalization"):
        Scenario.from_kwargs(preset="ideal", excitation=band, reward_normalization="analytic")
    with pytest.raises(ValueError, match="randomize"):
        gym.make("frictiongym/FrictionDamperRandom-v0", excitation=band)
    env = gym.make("frictiongym/FrictionDamperRandom-v0", excitation=band, randomize={"mu_c": [0.3, 0.7]})
    with pytest.raises(ValueError, match="amplitude"):
        env.reset(seed=0, options={"amplitude": 50.0})


def test_vector_env_copy_reproduces_the_single_env(record_path: str) -> None:
    """A random family, random starts, sensor noise and mu_c randomized, across autoresets."""
    kw = {
        "excitation": _specs(record_path)["band"],
        "start": "random",
        "obs_noise": 0.01,
        "randomize": {"mu_c": [0.3, 0.7]},
        "episode_duration": 0.02,
    }
    n, steps = 3, 100  # 40-step episodes: two autoresets
    venv = gym.make_vec("frictiongym/FrictionDamperIdeal-v0", num_envs=n, vectorization_mode="vector_entry_point", **kw)
    singles = [gym.make("frictiongym/FrictionDamperIdeal-v0", **kw) for _ in range(n)]
    obs_v, _ = venv.reset(seed=21)
    np.testing.assert_array_equal(obs_v, np.array([e.reset(seed=21 + i)[0] for i, e in enumerate(singles)]))
    pending = [False] * n
    rng = np.random.default_rng(2)
    for _ in range(steps):
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        obs_v, rew_v, _, trunc_v, _ = venv.step(a)
        for i, e in enumerate(singles):
            if pending[i]:
                o, _ = e.reset()
                r, tr = 0.0, False
                pending[i] = False
            else:
                o, r, _, tr, _ = e.step(a[i])
                pending[i] = tr
            np.testing.assert_array_equal(obs_v[i], o)
            assert rew_v[i] == r and trunc_v[i] == tr
    assert not np.array_equal(obs_v[0], obs_v[1])


def test_broadband_suite_has_one_scenario_per_family_and_runs() -> None:
    """The packaged suite: every non-tone family once, ideal preset, the record read from beside
    the suite file; each scenario's env runs an episode (its references: tests/test_nontone_references.py)."""
    from frictiongym.eval.suites import load_suite

    suite = load_suite("broadband")
    kinds = [s.excitation.kind for s in suite.scenarios]
    assert set(kinds) == {"tones", "band", "ou", "sweep", "transient", "record"}
    assert {s.preset for s in suite.scenarios} == {"ideal"}
    for sc in suite.scenarios:
        env = make_env(sc)
        env.reset(seed=0)
        powers = [env.step(np.array([-0.6], np.float32))[4]["p_dis"] for _ in range(40)]
        assert max(powers) > 0.0 or sc.excitation.kind == "transient"
        assert Scenario.from_dict(sc.to_dict()) == sc


@pytest.mark.parametrize("f", [45.0, 200.0, 500.0])
def test_applied_tone_is_attenuated_by_sinc_squared(f: float) -> None:
    """The documented cost of the piecewise-linear definition: the applied force's component at
    f (projected over whole periods of the interpolant) is sinc^2(f / control_rate) of the tone's."""
    steps = 2000  # 1 s: whole periods of every f above
    x = realize(Tones(frequencies=(f,), amplitudes=(1.0,)), np.random.default_rng(0), RATE, steps)
    t_fine = np.arange(steps * 64) / (RATE * 64)  # 64 points per control step, the last period excluded
    y = np.interp(t_fine, np.arange(steps + 1) / RATE, x)
    c, s = np.cos(2 * math.pi * f * t_fine), np.sin(2 * math.pi * f * t_fine)
    amp = 2.0 * math.hypot(float(np.mean(y * c)), float(np.mean(y * s)))
    assert amp == pytest.approx(np.sinc(f / RATE) ** 2, rel=2e-4)
    assert amp < 1.0 - 0.5 * (1.0 - np.sinc(f / RATE) ** 2)  # the attenuation is real, not round-off
