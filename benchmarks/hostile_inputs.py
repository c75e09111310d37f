"""Hostile inputs at every entry point (issues 11 and 24): prints a Markdown table of what each returns.

Issue 24 added the data files (YAML alias bombs, garbage bytes, oversized files, binary, .npz,
complex and out-of-bound records, relative record paths), errors that must blame the right
field, the conformance contracts (infos, spec, seeds, indices), the caches and the outputs.

Writes the same rows to ``benchmarks/results/hostile_inputs.json``.
Usage: ``python benchmarks/hostile_inputs.py``.
"""

import subprocess
import sys
import tempfile
from pathlib import Path

import gymnasium as gym
import numpy as np
from _results import start, write

import frictiongym
from frictiongym.agents.adapters import as_agent
from frictiongym.agents.sb3_loader import load_vecnormalize
from frictiongym.envs.core.params import DamperParams
from frictiongym.envs.excitation import load_record
from frictiongym.envs.make import make_vec
from frictiongym.envs.scenario import Scenario
from frictiongym.eval.suites import load_suite
from frictiongym.train.sweep import load_study

run = start("hostile_inputs")
rows: list[dict[str, str]] = []

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
cases = [
    ("gym.make frequency=True", lambda: gym.make(IDEAL, frequency=True)),
    ("gym.make frequency='80'", lambda: gym.make(IDEAL, frequency="80")),
    ("gym.make frequency=1e-6", lambda: gym.make(IDEAL, frequency=1e-6)),
    ("gym.make frequency=5000", lambda: gym.make(IDEAL, frequency=5000.0)),
    ("gym.make amplitude=1e9", lambda: gym.make(IDEAL, amplitude=1e9)),
    ("gym.make amplitude=complex", lambda: gym.make(IDEAL, amplitude=1 + 2j)),
    ("gym.make control_rate=1e-6", lambda: gym.make(IDEAL, control_rate=1e-6)),
    ("gym.make control_rate=True", lambda: gym.make(IDEAL, control_rate=True)),
    ("gym.make full_state='yes'", lambda: gym.make(IDEAL, full_state="yes")),
    ("gym.make obs_noise=nan", lambda: gym.make(IDEAL, obs_noise=float("nan"))),
    ("gym.make obs_noise=100", lambda: gym.make(IDEAL, obs_noise=100.0)),
    ("gym.make start=['rest']", lambda: gym.make(IDEAL, start=["rest"])),
    ("gym.make preset={'a':1}", lambda: gym.make(IDEAL, preset={"a": 1})),
    ("gym.make params=[1,2]", lambda: gym.make(IDEAL, params=[1, 2])),
    ("gym.make params={'mass': True}", lambda: gym.make(IDEAL, params={"mass": True})),
    ("gym.make params={'phase': 1.0}", lambda: gym.make(IDEAL, params={"phase": 1.0})),
    (
        "gym.make params={'frequency':50} frequency=60",
        lambda: gym.make(IDEAL, params={"frequency": 50.0}, frequency=60.0),
    ),
    ("gym.make episode_duration=0", lambda: gym.make(IDEAL, episode_duration=0.0)),
    ("gym.make episode_duration=1e9", lambda: gym.make(IDEAL, episode_duration=1e9)),
    ("gym.make randomize={'frequency': (100, 50)}", lambda: gym.make(IDEAL, randomize={"frequency": (100, 50)})),
    ("gym.make randomize={'mass': (1, 2)}", lambda: gym.make(IDEAL, randomize={"mass": (1, 2)})),
    ("gym.make randomize='yes'", lambda: gym.make(IDEAL, randomize="yes")),
    ("reset options='x'", lambda: gym.make(IDEAL).reset(options="x")),
    ("reset options={'x0': 1.0}", lambda: gym.make(IDEAL).reset(options={"x0": 1.0})),
    ("reset options={'v0': nan}", lambda: gym.make(IDEAL).reset(options={"v0": float("nan")})),
    ("reset options={'params': 'mass'}", lambda: gym.make(IDEAL).reset(options={"params": "mass"})),
    ("reset options={'params': {'dt': 1e-5}}", lambda: gym.make(IDEAL).reset(options={"params": {"dt": 1e-5}})),
    ("reset options={'bogus': 1}", lambda: gym.make(IDEAL).reset(options={"bogus": 1})),
    ("vector reset seed='a'", lambda: make_vec(Scenario.from_env_id(IDEAL), 2).reset(seed="a")),
    ("vector reset seed=[1]", lambda: make_vec(Scenario.from_env_id(IDEAL), 2).reset(seed=[1])),
    ("vector reset seed=-1", lambda: make_vec(Scenario.from_env_id(IDEAL), 2).reset(seed=-1)),
    ("Scenario.from_dict unknown key", lambda: Scenario.from_dict({"env_id": IDEAL, "frequncy": 50})),
    ("Scenario.from_env_id unknown id", lambda: Scenario.from_env_id("nope/Nope-v0")),
]


def step_nan():
    e = gym.make(IDEAL)
    e.reset(seed=0)
    e.step(np.array([np.nan], np.float32))


def step_big():
    e = gym.make(IDEAL)
    e.reset(seed=0)
    *_, info = e.step(np.array([5.0], np.float32))
    return f"ok, info['action_saturated']={info['action_saturated']}"


cases += [("step action NaN", step_nan), ("step action 5.0", step_big)]

# ---------------------------------------------------------------------- issue 24
TMP = Path(tempfile.mkdtemp(prefix="hostile24-"))
BOMB = "\n".join(
    ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    + [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    + ["preset: *a8"]
)


def _file(name: str, data: str | bytes) -> Path:
    path = TMP / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data if isinstance(data, bytes) else data.encode())
    return path


def vec_action(shape: tuple[int, ...], dtype: object = np.float64) -> None:
    v = make_vec(Scenario.from_env_id(IDEAL), 4)
    v.reset(seed=0)
    v.step(np.zeros(shape, dtype))


def single_complex() -> None:
    e = gym.make(IDEAL)
    e.reset(seed=0)
    e.step(0.5 + 1j)


def spec_steps() -> str:
    e = gym.make(IDEAL, episode_duration=1.0, control_rate=1000.0)
    return f"ok, spec.max_episode_steps={e.spec.max_episode_steps}"


def seed_42() -> str:
    v = gym.make_vec(IDEAL, 2, vectorization_mode="vector_entry_point")
    v.reset(seed=42)
    return f"ok, np_random_seed={v.np_random_seed!r}"


def reset_info() -> str:
    v = gym.make_vec(frictiongym.ENV_IDS[2], 2, vectorization_mode="vector_entry_point")
    _, info = v.reset(seed=0)
    return f"ok, reset info keys {sorted(info)}"


def sb3_terminal_ledger() -> str:
    from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv

    v = FrictionDamperSB3VecEnv(2, env_id=IDEAL, episode_duration=0.005)
    v.seed(0)
    v.reset()
    for _ in range(10):
        *_, dones, infos = v.step(np.zeros((2, 1), np.float32))
    return f"ok, done={dones.tolist()}, terminal-step ledger w_exc={infos[0]['ledger']['w_exc']:.3g} J"


def sb3_indices() -> str:
    from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv

    v = FrictionDamperSB3VecEnv(3, env_id=IDEAL)
    v.reset()
    return f"ok, get_attr('params', indices=[-1]) gives {len(v.get_attr('params', indices=[-1]))} value"


def sb3_set_attr() -> None:
    from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv

    FrictionDamperSB3VecEnv(2, env_id=IDEAL).set_attr("params", None)


def relative_record() -> str:
    (TMP / "sub").mkdir(exist_ok=True)
    _file("sub/rec.csv", "time,force\n0,5\n1,5\n")
    _file("sub/s.yml", "preset: ideal\nexcitation: {kind: record, path: rec.csv}\n")
    sc = Scenario.from_file(TMP / "sub" / "s.yml")
    return f"ok, read from beside the file: {Path(sc.excitation.path).relative_to(TMP)}"


def study_grid() -> None:
    from frictiongym.train.sweep import study_from_dict

    study_from_dict({"name": "s", "scenarios": [IDEAL], "grid": {"learnin_rate": [1e-3]}}, "study.yml")


def bad_cache_entry() -> str:
    import json
    import warnings

    from frictiongym.agents.cache import TuningCache

    folder = TMP / "cache"
    TuningCache(folder).put("best-constant", "k" * 64, {"u": 0.5})
    path = next(folder.glob("*.json"))
    entry = json.loads(path.read_text())
    entry["result"] = {"u": "broken"}
    path.write_text(json.dumps(entry))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        hit = TuningCache(folder).get("best-constant", "k" * 64)
    return f"miss (hit={hit}), warning: {' '.join(str(caught[0].message).split())[:150]}"


def unwritable_cache() -> str:
    import warnings

    from frictiongym.agents.cache import TuningCache

    blocker = _file("blocker", "x")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        TuningCache(blocker / "cache").put("best-constant", "k" * 64, {"u": 0.5})
    return f"warning: {' '.join(str(caught[0].message).split())[:150]}"


def complex_npy() -> None:
    path = TMP / "c.npy"
    np.save(path, np.array([[0.0, 1.0], [0.1, 2.0]]) + 1j)
    load_record(path)


def npz_record() -> None:
    path = TMP / "r.npz"
    np.savez(path, a=np.zeros((4, 2)))
    load_record(path)


cases24 = [
    ("vector step shape (2, 2) for 4 copies", lambda: vec_action((2, 2))),
    ("vector step complex action", lambda: vec_action((4, 1), np.complex128)),
    ("single step complex action", single_complex),
    ("spec.max_episode_steps, episode_duration=1, control_rate=1000", spec_steps),
    ("native vector np_random_seed after reset(seed=42)", seed_42),
    ("native vector reset() info (Random id)", reset_info),
    ("SB3 adapter terminal-step ledger", sb3_terminal_ledger),
    ("SB3 adapter get_attr indices=[-1]", sb3_indices),
    ("SB3 adapter set_attr", sb3_set_attr),
    ("scenario file: 700-byte YAML alias bomb", lambda: Scenario.from_file(_file("bomb.yml", BOMB))),
    ("suite file: YAML alias bomb", lambda: load_suite(str(_file("bomb_suite.yml", BOMB)))),
    ("scenario file: garbage bytes", lambda: Scenario.from_file(_file("g.yml", b"preset: ideal\n\xff\xfe\x00"))),
    ("scenario file: 1.5 MiB", lambda: Scenario.from_file(_file("big.yml", "name: " + "x" * 1_572_864))),
    (
        "scenario file: YAML syntax error",
        lambda: Scenario.from_file(_file("bad.yml", "preset: ideal\nfrequency: [60\n")),
    ),
    (
        "scenario file: full_state: maybe",
        lambda: Scenario.from_file(_file("t.yml", "preset: ideal\nfull_state: maybe\n")),
    ),
    ("study file: garbage bytes", lambda: load_study(_file("st.yml", b"name: s\n\xff\xfe"))),
    ("record: binary file as .csv", lambda: load_record(_file("bin.csv", bytes(range(256)) * 4))),
    ("record: .npz", npz_record),
    ("record: complex .npy", complex_npy),
    ("record: force 1e300 N", lambda: load_record(_file("f300.csv", "time,force\n0,1\n0.1,1e300\n"))),
    ("record: force 1e6 N", lambda: load_record(_file("f6.csv", "time,force\n0,1\n0.1,1e6\n"))),
    (
        "record: one 200 KB field",
        lambda: load_record(_file("huge.csv", "time,force\n0,1\n0.1," + "9" * 200_000 + "\n")),
    ),
    ("record: relative path in a scenario file", relative_record),
    ("randomize={'mu_c': [0, 1]}", lambda: gym.make(IDEAL, randomize={"mu_c": [0, 1]})),
    ("DamperParams(actuator={})", lambda: DamperParams(actuator={})),
    ("preset='x' * 100000 (message length)", lambda: gym.make(IDEAL, preset="x" * 100_000)),
    ("study grid: unknown hyperparameter", study_grid),
    ("tuning cache: valid JSON, broken result", bad_cache_entry),
    ("tuning cache: unwritable folder", unwritable_cache),
    ("plug-in returning a string", lambda: as_agent(lambda o: "fast", name="my_law").predict(np.zeros(7, np.float32))),
    ("truncated vecnormalize.pkl", lambda: load_vecnormalize(_file("vecnormalize.pkl", b"\x80\x04\x95\x10"))),
]
cases += cases24
for name, fn in cases:
    try:
        r = fn()
        out = r if isinstance(r, str) else "accepted (no error)"
    except Exception as exc:  # noqa: BLE001
        out = f"{type(exc).__name__}: {' '.join(str(exc).split())[:220]}"
    out = out.replace(str(TMP), "<tmp>")
    rows.append({"input": name, "outcome": out})
    print(f"| `{name}` | {out} |")
cli = [
    ["eval", "--env", "nope/Env-v0"],
    ["eval", "--suite", "nosuch"],
    ["eval", "--suite", "frequency", "--env", "frictiongym/FrictionDamperIdeal-v0"],
    ["eval", "--scenario", "/nonexistent.yml"],
    ["eval", "--env-kwargs", "frequency=True", "--quick"],
    ["eval", "--draws", "0", "--quick"],
    ["train", "--name", "../escape", "--timesteps", "10"],
    ["train", "--env-kwargs", "obs_noise='x'"],
    ["optimum", "--control-rate", "-5"],
    ["optimum", "--env-kwargs", "frequency=1e5"],
    ["train", "--seed", str(2**62), "--timesteps", "8", "--out", str(TMP / "runs")],
    ["simulate", "--param", "friction_model=[1]"],
    ["eval", "--scenario", str(TMP / "t.yml"), "--quick"],
    ["eval", "--agents", "constant:0", "--quick", "--no-figures", "--out", str(_file("old/results.csv", "x").parent)],
]
for args in cli:
    p = subprocess.run(
        [sys.executable, "-m", "frictiongym.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tempfile.gettempdir(),
    )
    err = " ".join(p.stderr.strip().splitlines()[-1:]).replace(str(TMP), "<tmp>")[:220]
    shown = " ".join(args).replace(str(TMP), "<tmp>")
    rows.append({"input": f"frictiongym {shown}", "outcome": f"exit {p.returncode}: {err}"})
    print(f"| `frictiongym {shown}` | exit {p.returncode}: {err} |")
write(run, {"rows": rows})
