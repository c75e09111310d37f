"""Hostile inputs at every entry point (issue 11): prints a Markdown table of what each returns.

Writes the same rows to ``benchmarks/results/hostile_inputs.json``.
Usage: ``python benchmarks/hostile_inputs.py``.
"""

import subprocess
import sys
import tempfile

import gymnasium as gym
import numpy as np
from _results import start, write
from frictiongym.envs.scenario import Scenario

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
    ("vector reset seed='a'", lambda: Scenario.from_env_id(IDEAL).make_vec(2).reset(seed="a")),
    ("vector reset seed=[1]", lambda: Scenario.from_env_id(IDEAL).make_vec(2).reset(seed=[1])),
    ("vector reset seed=-1", lambda: Scenario.from_env_id(IDEAL).make_vec(2).reset(seed=-1)),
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
for name, fn in cases:
    try:
        r = fn()
        out = r if isinstance(r, str) else "accepted (no error)"
    except Exception as exc:  # noqa: BLE001
        out = f"{type(exc).__name__}: {' '.join(str(exc).split())[:150]}"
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
]
for args in cli:
    p = subprocess.run(
        [sys.executable, "-m", "frictiongym.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tempfile.gettempdir(),
    )
    err = " ".join(p.stderr.strip().splitlines()[-1:])[:170]
    rows.append({"input": f"frictiongym {' '.join(args)}", "outcome": f"exit {p.returncode}: {err}"})
    print(f"| `frictiongym {' '.join(args)}` | exit {p.returncode}: {err} |")
write(run, {"rows": rows})
