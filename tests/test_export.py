"""Exported policies (issue 28): NumPy, C99 and ONNX equal the SB3 policy they came from.

The runs are made without training (a fresh ``PPO`` of the packaged hyperparameters, its
action head scaled up so the actions sweep the whole range and saturate at times, and
VecNormalize statistics that are far from the identity): equivalence needs no good policy,
only a policy whose every part matters. The references are the SB3 policy in float64
(:func:`~frictiongym.agents.export.policy.sb3_reference_actions`); the observation sequences
are recorded from the env driven by the SB3 policy, on the ``nominal`` suite and (for a
generalist with ``obs_range="adaptive"`` and the frequency entry) on the ``frequency`` suite.
Errors are compared in the normalized action space, as a fraction of its range (2). The
frequency suite, the other algorithms and the closed loops are ``slow`` (about 2 minutes of the
file's 3 on a busy 2-core machine); ``-m "not slow"`` keeps the nominal suite, the frame stack,
the NaN/saturation answers, the artefacts and the refusals.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from frictiongym.envs.make import make_env

pytest.importorskip("stable_baselines3")
import torch  # noqa: E402

from frictiongym.agents.export import c_runtime  # noqa: E402
from frictiongym.agents.export.check import (  # noqa: E402
    ExportedAgent,
    closed_loop,
    max_action_error,
    readings_from_obs,
    record_episode,
)
from frictiongym.agents.export.policy import PolicySpec, sb3_reference_actions  # noqa: E402
from frictiongym.agents.export.runner import FLAG_CLIPPED, FLAG_FAULT, FLAG_SATURATED, NumpyPolicy  # noqa: E402
from frictiongym.agents.export.source import load_run, spec_of_run  # noqa: E402
from frictiongym.agents.export.write import write_format  # noqa: E402
from frictiongym.agents.sb3_loader import SB3ModelAgent  # noqa: E402
from frictiongym.cli import main  # noqa: E402
from frictiongym.envs.scenario import Scenario  # noqa: E402
from frictiongym.eval.suites import load_suite  # noqa: E402

HAS_CC = c_runtime.c_compiler() is not None
try:
    import onnxruntime  # noqa: F401

    HAS_ORT = True
except ImportError:
    HAS_ORT = False
NO_CC = "no C compiler (cc, gcc, clang or $CC) on this machine"
NO_ORT = "onnxruntime is not installed (pip install 'frictiongym[export]')"

#: Tolerances in the normalized action space, as a fraction of its range [-1, 1].
TOL = {"float64": 1e-6, "float32": 1e-4}
ACTION_RANGE = 2.0
#: Steps recorded per scenario (0.05 s at 2 kHz: about 4 periods at 80 Hz).
STEPS = 100


# ---------------------------------------------------------------------------- runs
def make_run(
    root: Path,
    scenario: Scenario,
    frame_stack: int = 1,
    hyperparams: str | None = None,
    algo: str = "ppo",
    head_gain: float = 250.0,
    seed: int = 0,
) -> Path:
    """A run folder as ``frictiongym train`` writes it (config.yaml, model.zip, vecnormalize.pkl)
    with an untrained model: random weights, an action head scaled by ``head_gain`` (and centred), and
    statistics drawn away from the identity."""
    from frictiongym.train.callbacks import save_model
    from frictiongym.train.config import resolve_config, resolve_hyperparams_file
    from frictiongym.train.run_dir import RunDir
    from frictiongym.train.trainer import make_training_env, new_model

    hp = None if hyperparams is None else resolve_hyperparams_file(hyperparams)
    config = resolve_config(
        algo, scenario, n_envs=4, timesteps=1000, seed=seed, hyperparams_file=hp, frame_stack=frame_stack
    )
    env = make_training_env(config, None)
    torch.manual_seed(seed)
    model = new_model(config, env, None)
    norm = env.venv if frame_stack > 1 else env
    rng = np.random.default_rng(seed)
    n = scenario.obs_size
    if hasattr(norm, "obs_rms"):
        norm.obs_rms.mean = rng.normal(0.0, 0.3, n)
        norm.obs_rms.var = rng.uniform(0.05, 2.0, n)
    with torch.no_grad():  # an action head that sweeps the range about its middle
        pol = model.policy
        if hasattr(pol, "action_net"):  # PPO, A2C, RecurrentPPO
            head, latent = pol.action_net, pol.mlp_extractor.forward_actor
            width = pol.lstm_actor.hidden_size if hasattr(pol, "lstm_actor") else n * frame_stack
        elif hasattr(pol.actor, "latent_pi"):  # SAC: tanh(mu)
            head, latent, width = pol.actor.mu, pol.actor.latent_pi, n * frame_stack
        else:  # TD3: mu = [..., Linear, Tanh]
            head, latent, width = pol.actor.mu[-2], pol.actor.mu[:-2], n * frame_stack
        head.weight.mul_(head_gain)
        z = torch.as_tensor(rng.uniform(-1.0, 1.0, (256, width)), dtype=torch.float32)
        head.bias.sub_(head(latent(z)).mean())
    run = RunDir.create(root, f"{algo}_s{seed}_k{frame_stack}")
    run.config.write_text(config.to_yaml())
    save_model(model, run.model, run.vecnormalize)
    env.close()
    return run.path


def record(agent: SB3ModelAgent, scenario: Scenario, steps: int = STEPS, seed: int = 1) -> np.ndarray:
    """The raw observations of one episode driven by the SB3 policy (the first at reset)."""
    return record_episode(agent, scenario, steps, seed)


class Controllers:
    """Every exported controller of one spec: name -> (factory(batch), dtype name)."""

    def __init__(self, spec: PolicySpec, folder: Path) -> None:
        self.spec = spec
        self.folder = folder
        self.formats: dict[str, tuple[Any, str]] = {}
        write_format(spec, "numpy", folder / "numpy")
        npz = folder / "numpy" / "policy.npz"
        self.formats["numpy-float64"] = (lambda b: NumpyPolicy.load(npz, np.float64, batch=b), "float64")
        self.formats["numpy-float32"] = (lambda b: NumpyPolicy.load(npz, np.float32, batch=b), "float32")
        if HAS_CC:
            write_format(spec, "c", folder / "c")
            for f32, dt in ((False, "float64"), (True, "float32")):
                lib = c_runtime.compile_shared(folder / "c" / "fg_policy.c", folder / "c" / f"lib_{dt}.so", float32=f32)
                self.formats[f"c-{dt}"] = (
                    lambda b, lib=lib, f32=f32: c_runtime.CPolicy(lib, "fg_policy", spec.n_obs, float32=f32, batch=b),
                    dt,
                )
        if HAS_ORT:
            from frictiongym.agents.export.onnx_graph import OnnxPolicy

            write_format(spec, "onnx", folder / "onnx")
            for file, dt in (("policy.onnx", "float32"), ("policy_float64.onnx", "float64")):
                path = folder / "onnx" / file
                self.formats[f"onnx-{dt}"] = (lambda b, path=path: OnnxPolicy(path, batch=b), dt)

    def make(self, key: str, batch: int = 1) -> Any:
        return self.formats[key][0](batch)


ALL_FORMATS = ["numpy-float64", "numpy-float32", "c-float64", "c-float32", "onnx-float32", "onnx-float64"]


def needs(key: str) -> None:
    if key.startswith("c-") and not HAS_CC:
        pytest.skip(NO_CC)
    if key.startswith("onnx-") and not HAS_ORT:
        pytest.skip(NO_ORT)


@pytest.fixture(scope="module")
def nominal(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A [64, 64] ReLU PPO run (ppo.yml) on the ideal preset, its exports and the nominal suite's sequences."""
    root = tmp_path_factory.mktemp("nominal")
    run = make_run(root, Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0"))
    loaded = load_run(run)
    spec = spec_of_run(loaded)
    agent = SB3ModelAgent(loaded.model, loaded.vecnormalize)
    seqs = []
    for sc in load_suite("nominal").scenarios:
        if sc.params.actuator != "ideal":  # the model acts in newtons: the ideal preset's scenarios
            continue
        seqs.append((sc, record(agent, sc)))
    # the paper preset's nominal scenario: observed on a run of its own actuator
    run_paper = make_run(root, Scenario.from_env_id("frictiongym/FrictionDamper-v0"), seed=1)
    loaded_paper = load_run(run_paper)
    return {
        "run": run,
        "loaded": loaded,
        "spec": spec,
        "seqs": seqs,
        "controllers": Controllers(spec, root / "export"),
        "paper": (loaded_paper, spec_of_run(loaded_paper), root / "export_paper"),
    }


# ---------------------------------------------------------------------------- equivalence
def max_error(loaded: Any, spec: PolicySpec, controllers: Controllers, key: str, seqs: list[Any]) -> float:
    return max_action_error(loaded.model, loaded.vecnormalize, spec, controllers.make(key), seqs)


@pytest.mark.parametrize("key", ALL_FORMATS)
def test_exports_equal_the_float64_sb3_policy_on_the_nominal_suite(nominal: dict[str, Any], key: str) -> None:
    needs(key)
    loaded, spec, controllers = nominal["loaded"], nominal["spec"], nominal["controllers"]
    seqs = list(nominal["seqs"])
    paper_loaded, paper_spec, paper_folder = nominal["paper"]
    paper_sc = next(sc for sc in load_suite("nominal").scenarios if sc.params.actuator == "piezo")
    paper_seq = record(SB3ModelAgent(paper_loaded.model, paper_loaded.vecnormalize), paper_sc)
    refs = np.concatenate([sb3_reference_actions(loaded.model, loaded.vecnormalize, o) for _, o in seqs])
    assert np.ptp(refs) > 1.0, "the test policy should sweep the action range"
    err = max_error(loaded, spec, controllers, key, seqs)
    paper_controllers = Controllers(paper_spec, paper_folder / key)
    err = max(err, max_error(paper_loaded, paper_spec, paper_controllers, key, [(paper_sc, paper_seq)]))
    assert err <= TOL[controllers.formats[key][1]], f"{key}: max error {err:.3g} of the action range"


def test_the_exported_command_is_the_envs_map_of_the_action(nominal: dict[str, Any]) -> None:
    spec = nominal["spec"]
    pol = NumpyPolicy(spec.arrays(), spec.meta())
    for sc, obs in nominal["seqs"]:
        for r in readings_from_obs(obs, spec.scale, spec.log_entry)[:50]:
            u, _ = pol.step(r)
            a = float(pol.action[0])
            assert u == pytest.approx(
                sc.params.u_min + 0.5 * (a + 1.0) * (sc.params.u_max - sc.params.u_min), abs=1e-12
            )


@pytest.fixture(scope="module", params=["ideal", "piezo"])
def generalist(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A [256, 256] PPO run (ppo_generalist.yml) with obs_range=adaptive and the frequency entry on
    the frequency suite's training scenario of one actuator, and its sequences on every scenario
    of the suite with that actuator (9 each: the suite's 18 over both parameters)."""
    root = tmp_path_factory.mktemp(f"generalist_{request.param}")
    suite = load_suite("frequency")
    train = next(sc for sc in suite.train if sc.params.actuator == request.param)
    run = make_run(root, train, hyperparams="ppo_generalist.yml", head_gain=200.0)
    loaded = load_run(run)
    spec = spec_of_run(loaded)
    agent = SB3ModelAgent(loaded.model, loaded.vecnormalize)
    options = train.observation_options()
    seqs = [
        (sc.replace(**options), record(agent, sc.replace(**options), steps=60))
        for sc in suite.scenarios
        if sc.params.actuator == request.param
    ]
    return {"loaded": loaded, "spec": spec, "seqs": seqs, "controllers": Controllers(spec, root / "export")}


@pytest.mark.slow
@pytest.mark.parametrize("key", ALL_FORMATS)
def test_exports_equal_the_sb3_generalist_on_the_frequency_suite(generalist: dict[str, Any], key: str) -> None:
    needs(key)
    spec = generalist["spec"]
    assert spec.obs_range == "adaptive" and spec.names[-1] == "frequency" and spec.net_arch == [256, 256]
    assert len(generalist["seqs"]) == 9
    loaded = generalist["loaded"]
    refs = [sb3_reference_actions(loaded.model, loaded.vecnormalize, o) for _, o in generalist["seqs"]]
    assert min(np.ptp(r) for r in refs) > 0.2, "the test policy should move the action in every scenario"
    err = max_error(generalist["loaded"], spec, generalist["controllers"], key, generalist["seqs"])
    assert err <= TOL[generalist["controllers"].formats[key][1]], f"{key}: max error {err:.3g} of the action range"


@pytest.mark.parametrize("key", ALL_FORMATS)
def test_a_frame_stacked_export_equals_the_sb3_policy(tmp_path: Path, key: str) -> None:
    needs(key)
    sc = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0")
    loaded = load_run(make_run(tmp_path, sc, frame_stack=3))
    spec = spec_of_run(loaded)
    assert spec.frame_stack == 3 and spec.layers[0].weight.shape[1] == 3 * spec.n_obs
    obs = record(SB3ModelAgent(loaded.model, loaded.vecnormalize, frame_stack=3), sc)
    err = max_error(loaded, spec, Controllers(spec, tmp_path / "export"), key, [(sc, obs)])
    assert err <= TOL["float32" if key.endswith("32") else "float64"], f"{key}: {err:.3g}"
    # the stack matters: the same export without its older frames would act otherwise
    ref = sb3_reference_actions(loaded.model, loaded.vecnormalize, obs, 3)
    single_frames = [sb3_reference_actions(loaded.model, loaded.vecnormalize, obs[t : t + 1], 3)[0] for t in (10, 50)]
    assert not np.allclose(single_frames, ref[[10, 50]], atol=1e-3)


# ---------------------------------------------------------------------------- closed loop
@pytest.mark.slow
@pytest.mark.skipif(not HAS_CC, reason=NO_CC)
def test_the_compiled_c_controller_reaches_the_sb3_policys_power_in_closed_loop(nominal: dict[str, Any]) -> None:
    loaded, spec, controllers = nominal["loaded"], nominal["spec"], nominal["controllers"]
    seeds = [11, 12, 13, 14]
    agent = ExportedAgent(controllers.make("c-float64", batch=len(seeds)), spec)
    sc = loaded.scenario
    result = closed_loop(agent, loaded.model, loaded.vecnormalize, sc, seeds, duration=0.25, transient=0.05)
    assert np.all(result.p_dis_sb3 > 1.0)
    assert abs(result.ratio - 1.0) <= 1e-3, f"P_dis ratio C / SB3 = {result.ratio:.6f}"
    flags = np.concatenate(agent.flag_history)
    assert not (flags & FLAG_FAULT).any()
    # the paper preset (volts) in closed loop, through its own run's export
    paper_loaded, paper_spec, paper_folder = nominal["paper"]
    paper = Controllers(paper_spec, paper_folder / "closed_loop")
    agent = ExportedAgent(paper.make("c-float64", batch=len(seeds)), paper_spec)
    result = closed_loop(agent, paper_loaded.model, paper_loaded.vecnormalize, paper_loaded.scenario, seeds)
    assert np.all(result.p_dis_sb3 > 1.0)
    assert abs(result.ratio - 1.0) <= 1e-3, f"paper preset: P_dis ratio C / SB3 = {result.ratio:.6f}"


# ---------------------------------------------------------------------------- NaN, clipping, saturation
@pytest.mark.parametrize("key", ALL_FORMATS)
def test_nan_and_infinite_readings_give_the_safe_command_and_keep_the_frame_stack(tmp_path: Path, key: str) -> None:
    needs(key)
    sc = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0")
    loaded = load_run(make_run(tmp_path, sc, frame_stack=2))
    spec = spec_of_run(loaded).with_safe_command(37.5)
    ctl = Controllers(spec, tmp_path / "export")
    obs = record(SB3ModelAgent(loaded.model, loaded.vecnormalize, frame_stack=2), sc, steps=6)
    readings = readings_from_obs(obs, spec.scale, spec.log_entry)
    clean = ctl.make(key)
    expected = [clean.step(r)[0] for r in readings]
    faulty = ctl.make(key)
    got = []
    for i, r in enumerate(readings):
        if i == 3:
            for bad in (np.nan, np.inf, -np.inf):
                broken = r.copy()
                broken[1] = bad
                u, flags = faulty.step(broken)
                assert flags == FLAG_FAULT
                assert float(u) == pytest.approx(37.5)
                assert float(np.asarray(faulty.action).reshape(-1)[0]) == pytest.approx(
                    2 * 37.5 / 200.0 - 1.0, abs=1e-6
                )
        got.append(faulty.step(r)[0])
    # the faulty samples never entered the stack: the clean steps act as without them
    tol = 1e-3 if key.endswith("32") else 1e-9
    assert np.allclose(np.asarray(got, np.float64), np.asarray(expected, np.float64), atol=tol)


@pytest.mark.parametrize("key", ALL_FORMATS)
def test_out_of_range_readings_clip_and_large_actions_saturate(nominal: dict[str, Any], key: str) -> None:
    needs(key)
    spec, ctl = nominal["spec"], nominal["controllers"]
    _, obs = nominal["seqs"][0]
    r = readings_from_obs(obs[20], spec.scale, spec.log_entry)
    at_bound = r.copy()
    at_bound[0] = 10.0 * spec.scale[0]
    beyond = r.copy()
    beyond[0] = 1e3 * spec.scale[0]  # a displacement of 1 m: clipped as the env clips it
    a = ctl.make(key)
    u_bound, flags_bound = a.step(at_bound)
    b = ctl.make(key)
    u_beyond, flags_beyond = b.step(beyond)
    assert flags_beyond & FLAG_CLIPPED and not flags_bound & FLAG_CLIPPED
    assert float(u_beyond) == pytest.approx(float(u_bound), rel=1e-5)
    # actions beyond [-1, 1] saturate (the head gain makes them common): the command at its range's ends
    c = ctl.make(key)
    saturated = 0
    for row in readings_from_obs(np.concatenate([o for _, o in nominal["seqs"]]), spec.scale, spec.log_entry):
        u, flags = c.step(row)
        if flags & FLAG_SATURATED:
            saturated += 1
            assert float(u) in (pytest.approx(spec.u_min), pytest.approx(spec.u_max))
        assert spec.u_min <= float(u) <= spec.u_max
    assert saturated > 0


@pytest.mark.skipif(not HAS_CC, reason=NO_CC)
def test_c_set_reference_and_safe_command_refuse_what_does_not_fit(nominal: dict[str, Any]) -> None:
    spec, ctl = nominal["spec"], nominal["controllers"]
    c = ctl.make("c-float64")
    assert c.set_reference(1e-3, 500.0) == -1  # a fixed-range policy: its scales are constants
    assert c.set_safe_command(spec.u_max + 1.0) == -1
    assert c.set_safe_command(spec.u_min) == 0
    u, flags = c.step(np.full(spec.n_obs, np.nan))
    assert flags == FLAG_FAULT and float(u) == spec.u_min


# ---------------------------------------------------------------------------- artefacts and CLI
@pytest.mark.parametrize("fmt", ["numpy", "c", "onnx"])
def test_the_cli_writes_each_format_with_its_provenance(
    nominal: dict[str, Any], tmp_path: Path, fmt: str, capsys: pytest.CaptureFixture[str]
) -> None:
    if fmt == "onnx":
        pytest.importorskip("onnx", reason=NO_ORT)
    out = tmp_path / fmt
    assert main(["export", str(nominal["run"]), "--format", fmt, "--out", str(out)]) == 0
    written = [Path(p) for p in capsys.readouterr().out.split()]
    assert written and all(p.is_file() for p in written)
    run = str(Path(nominal["run"]).resolve())
    if fmt == "numpy":
        meta = json.loads(str(np.load(out / "policy.npz")["meta"]))
        prov = meta["provenance"]
    elif fmt == "c":
        text = (out / "fg_policy.h").read_text() + (out / "fg_policy.c").read_text()
        assert run in text and "FrictionDamperIdeal-v0" in text and "net_arch" in text and "model_sha256" in text
        return
    else:
        import onnx

        model = onnx.load(str(out / "policy.onnx"))
        assert model.opset_import[0].version == 17
        prov = json.loads({p.key: p.value for p in model.metadata_props}["frictiongym.provenance"])
    assert prov["run"] == run and prov["scenario"]["env_id"] == "frictiongym/FrictionDamperIdeal-v0"
    assert prov["training"]["hyperparams"]["policy_kwargs"].startswith("dict(net_arch=[64, 64]")
    assert len(prov["model_sha256"]) == 64 and "export_commit" in prov


@pytest.mark.skipif(not HAS_CC, reason=NO_CC)
def test_the_c_name_and_the_safe_command_are_options(
    nominal: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = str(nominal["run"])
    argv = ["export", run, "--format", "c", "--out", str(tmp_path), "--name", "damper_ctl", "--safe-command", "20"]
    assert main(argv) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["damper_ctl.c", "damper_ctl.h"]
    lib = c_runtime.compile_shared(tmp_path / "damper_ctl.c", tmp_path / "libdamper.so", float32=True)
    ctl = c_runtime.CPolicy(lib, "damper_ctl", nominal["spec"].n_obs, float32=True)
    assert ctl.step(np.full(nominal["spec"].n_obs, np.nan)) == (pytest.approx(20.0), FLAG_FAULT)
    capsys.readouterr()
    assert main([*argv[:-1], "250"]) == 2
    err = capsys.readouterr().err
    assert "safe command must lie in the command range [0, 200] N" in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["numpy", "c", "onnx"])
def test_the_cli_closed_loop_check_on_another_scenario(
    nominal: dict[str, Any], tmp_path: Path, fmt: str, capsys: pytest.CaptureFixture[str]
) -> None:
    if fmt == "c" and not HAS_CC:
        pytest.skip(NO_CC)
    if fmt == "onnx" and not HAS_ORT:
        pytest.skip(NO_ORT)
    scenario = tmp_path / "scenario.json"
    scenario.write_text(json.dumps({"env_id": "frictiongym/FrictionDamperIdeal-v0", "params": {"frequency": 100.0}}))
    argv = ["export", str(nominal["run"]), "--format", fmt, "--out", str(tmp_path / fmt), "--check"]
    assert main([*argv, "--scenario", str(scenario), "--seeds", "2", "--duration", "0.1"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("closed loop, 2 episodes of 0.1 s") and "(within 0.1 %)" in line, line
    paper = tmp_path / "paper.json"
    paper.write_text(json.dumps({"env_id": "frictiongym/FrictionDamper-v0"}))
    assert main([*argv, "--scenario", str(paper)]) == 2
    assert "another actuator" in capsys.readouterr().err


def test_the_numpy_runner_loads_and_runs_without_torch(nominal: dict[str, Any], tmp_path: Path) -> None:
    write_format(nominal["spec"], "numpy", tmp_path)
    spec = nominal["spec"]
    _, obs = nominal["seqs"][0]
    r = readings_from_obs(obs[:5], spec.scale, spec.log_entry)
    np.save(tmp_path / "readings.npy", r)
    code = (
        "import sys; sys.modules['torch'] = None; sys.modules['stable_baselines3'] = None; sys.modules['frictiongym'] = None\n"
        "import numpy as np; from policy_runner import NumpyPolicy\n"
        "p = NumpyPolicy.load('policy.npz'); print([float(p.step(x)[0]) for x in np.load('readings.npy')])\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    in_process = NumpyPolicy(spec.arrays(), spec.meta())
    assert json.loads(done.stdout) == pytest.approx([float(in_process.step(x)[0]) for x in r], abs=0.0)


@pytest.fixture(scope="module", params=[("sac", 1), ("td3", 1), ("ppo_lstm", 1), ("ppo_lstm", 2)], ids=str)
def other_algo(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A run of every other algorithm ``frictiongym train`` knows (RecurrentPPO also frame-stacked),
    its exports and one recorded episode on the ideal preset."""
    algo, k = request.param
    root = tmp_path_factory.mktemp(f"{algo}_{k}")
    sc = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0")
    loaded = load_run(make_run(root, sc, algo=algo, frame_stack=k, head_gain=80.0 if algo == "ppo_lstm" else 20.0))
    spec = spec_of_run(loaded)
    obs = record(SB3ModelAgent(loaded.model, loaded.vecnormalize, frame_stack=k), sc)
    return {"loaded": loaded, "spec": spec, "seqs": [(sc, obs)], "controllers": Controllers(spec, root / "export")}


@pytest.mark.slow
@pytest.mark.parametrize("key", ALL_FORMATS)
def test_sac_td3_and_recurrent_ppo_export_equal_their_sb3_policy(other_algo: dict[str, Any], key: str) -> None:
    needs(key)
    loaded, spec = other_algo["loaded"], other_algo["spec"]
    assert spec.kind == {"sac": "sac", "td3": "td3", "ppo_lstm": "recurrent"}[loaded.algo]
    assert (spec.lstm is not None) == (loaded.algo == "ppo_lstm")
    ref = sb3_reference_actions(loaded.model, loaded.vecnormalize, other_algo["seqs"][0][1], spec.frame_stack)
    assert np.ptp(ref) > 0.2, "the test policy should move the action"
    err = max_error(loaded, spec, other_algo["controllers"], key, other_algo["seqs"])
    assert err <= TOL[other_algo["controllers"].formats[key][1]], f"{loaded.algo}/{key}: {err:.3g} of the range"


@pytest.mark.slow
@pytest.mark.skipif(not HAS_CC, reason=NO_CC)
def test_the_c_controllers_of_sac_td3_and_recurrent_ppo_match_in_closed_loop(other_algo: dict[str, Any]) -> None:
    loaded, spec = other_algo["loaded"], other_algo["spec"]
    seeds = [21, 22]
    agent = ExportedAgent(other_algo["controllers"].make("c-float64", batch=len(seeds)), spec)
    result = closed_loop(
        agent, loaded.model, loaded.vecnormalize, loaded.scenario, seeds, frame_stack=spec.frame_stack, duration=0.1
    )
    assert abs(result.ratio - 1.0) <= 1e-3, f"P_dis ratio C / SB3 = {result.ratio:.6f}"
    # a faulty reading leaves the state (LSTM, frames) as it was: the next sound step acts as without it
    _, obs = other_algo["seqs"][0]
    readings = readings_from_obs(obs[:8], spec.scale, spec.log_entry)
    clean, faulty = other_algo["controllers"].make("c-float64"), other_algo["controllers"].make("c-float64")
    for i, r in enumerate(readings):
        if i == 4:
            assert faulty.step(np.full(spec.n_obs, np.nan))[1] == FLAG_FAULT
        assert faulty.step(r)[0] == clean.step(r)[0]


def test_unsupported_runs_are_refused_naming_what_is_unsupported(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sc = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0")
    cases = {
        "pretrained:ideal-80hz": "no pretrained policies",
        str(tmp_path / "missing"): "no trained model",
    }
    other = make_run(tmp_path, sc, algo="ppo")
    (other / "config.yaml").write_text((other / "config.yaml").read_text().replace("algo: ppo", "algo: dqn"))
    cases[str(other)] = "the run trained dqn"
    for run, words in cases.items():
        assert main(["export", run, "--format", "numpy", "--out", str(tmp_path / "out")]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and words in err, err


def test_unsupported_policies_are_refused_naming_the_part(tmp_path: Path) -> None:
    from sb3_contrib import RecurrentPPO
    from stable_baselines3 import PPO
    from stable_baselines3.common.torch_layers import FlattenExtractor

    from frictiongym.agents.export.policy import spec_from_sb3

    class MyExtractor(FlattenExtractor):
        pass

    sc = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0")
    env = make_env(sc)
    cases = [
        (PPO("MlpPolicy", env, policy_kwargs={"features_extractor_class": MyExtractor}, device="cpu"), "MyExtractor"),
        (PPO("MlpPolicy", env, policy_kwargs={"activation_fn": torch.nn.GELU}, device="cpu"), "GELU"),
        (RecurrentPPO("MlpLstmPolicy", env, policy_kwargs={"n_lstm_layers": 2}, device="cpu"), "2 layers"),
    ]
    for model, words in cases:
        with pytest.raises(ValueError, match=words):
            spec_from_sb3(model, None, sc)
