"""Your own controller (issue 12, "Your own controller in three lines"): ``as_agent`` for a plain
callable, an object with ``predict`` and an in-memory SB3 model, the CLI ``module:Name`` form, and
the worked example. Each form is checked against a built-in agent doing the same thing on the
same episodes (equal power), not only for running."""

from __future__ import annotations

import csv
import subprocess
import sys
import textwrap
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from frictiongym.agents.adapters import CallableAgent, PredictAgent, as_agent
from frictiongym.agents.registry import make_agent, parse_spec
from frictiongym.cli import main
from frictiongym.envs.scenario import Scenario
from frictiongym.envs.spaces import command_to_action
from frictiongym.eval.evaluate import EvalSettings, evaluate_agent

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
TINY = EvalSettings(seeds=(0,), episodes=2, episode_duration=0.15, transient=0.05)
REF = (1.0, 1.0)  # reference powers: the ratios are not under test
ROOT = Path(__file__).resolve().parents[1]
#: 150 N on the ideal actuator (0-200 N) as an action
ACTION_150 = float(command_to_action(150.0, 0.0, 200.0))


@pytest.fixture(scope="module")
def constant_150() -> np.ndarray:
    return evaluate_agent(
        make_agent("constant:150", Scenario.from_env_id(IDEAL)), Scenario.from_env_id(IDEAL), TINY, REF
    ).p_dis


def _power(agent) -> np.ndarray:
    return evaluate_agent(agent, Scenario.from_env_id(IDEAL), TINY, REF).p_dis


def test_plain_callable_one_observation_per_call(constant_150: np.ndarray) -> None:
    shapes = set()

    def law(obs: np.ndarray) -> float:
        shapes.add(obs.shape)
        return ACTION_150

    agent = as_agent(law)
    assert isinstance(agent, CallableAgent) and agent.spec == "law"
    a, _ = agent.predict(np.zeros((3, 7), np.float32))
    assert a.shape == (3, 1) and a.dtype == np.float32
    assert agent.predict(np.zeros(7))[0].shape == (1,)
    np.testing.assert_array_equal(_power(agent), constant_150)
    assert shapes == {(7,)}


def test_batched_callable_gets_the_whole_batch(constant_150: np.ndarray) -> None:
    shapes = set()

    def law(obs: np.ndarray) -> np.ndarray:
        shapes.add(obs.shape)
        return np.full(obs.shape[0], ACTION_150)

    np.testing.assert_array_equal(_power(as_agent(law, batched=True)), constant_150)
    assert len(shapes) == 1 and next(iter(shapes))[0] == 2  # one (n_episodes, obs_dim) call per step
    law.batched = True  # type: ignore[attr-defined]
    assert as_agent(law).batched


def test_object_with_predict(constant_150: np.ndarray) -> None:
    class Mine:
        calls = 0

        def predict(self, obs, state=None, episode_start=None, deterministic=False):
            self.calls += 1
            return np.full((len(obs), 1), ACTION_150), state

    mine = Mine()
    agent = as_agent(mine, name="mine")
    assert isinstance(agent, PredictAgent) and agent.spec == "mine"
    np.testing.assert_array_equal(_power(agent), constant_150)
    assert mine.calls > 0


def test_actions_are_clipped_and_bad_returns_are_one_line_errors() -> None:
    assert as_agent(lambda o: 5.0).predict(np.zeros(7))[0][0] == 1.0
    for fn, match in ((lambda o: np.nan, "non-finite"), (lambda o: [1.0, 2.0], "one action per observation")):
        with pytest.raises(ValueError, match=match) as info:
            as_agent(fn).predict(np.zeros((2, 7)))
        assert "\n" not in str(info.value)
    with pytest.raises(ValueError, match="returned 1 actions for 3"):
        as_agent(lambda o: 0.0, batched=True).predict(np.zeros((3, 7)))
    with pytest.raises(ValueError, match="cannot use a int as an agent"):
        as_agent(3)


@pytest.mark.slow
def test_in_memory_sb3_model_uses_its_vecnormalize(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    import frictiongym  # noqa: F401

    venv = VecNormalize(DummyVecEnv([lambda: gym.make(IDEAL)]), norm_obs=True, clip_obs=5.0)
    rng = np.random.default_rng(1)
    venv.obs_rms.mean = rng.normal(size=7)
    venv.obs_rms.var = rng.uniform(0.1, 4.0, size=7)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=32, seed=0, device="cpu")
    obs = rng.uniform(-2, 2, size=(4, 7)).astype(np.float32)
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    agent = as_agent(model)
    assert agent.name == "ppo"
    np.testing.assert_array_equal(agent.predict(obs, deterministic=True)[0], np.clip(expected, -1, 1))
    # an explicit statistics file wins over the model's env (here: none, raw observations)
    raw, _ = model.predict(obs, deterministic=True)
    venv.save(str(tmp_path / "vn.pkl"))
    assert not np.array_equal(raw, expected)
    np.testing.assert_array_equal(
        as_agent(model, vecnormalize=tmp_path / "vn.pkl").predict(obs, deterministic=True)[0], np.clip(expected, -1, 1)
    )
    res = evaluate_agent(agent, Scenario.from_env_id(IDEAL), TINY, REF)
    assert np.all(np.isfinite(res.p_dis)) and venv.obs_rms.count == pytest.approx(1e-4)  # statistics frozen


# ---------------------------------------------------------------------------- CLI module:Name
USER_MODULE = '''
import numpy as np
from frictiongym.agents.constant import ConstantAgent


def level(obs, value=0.0):
    return value


class Fixed(ConstantAgent):
    """A factory class: built for the scenario with (scenario, **options)."""

    def __init__(self, scenario, newtons=0.0):
        super().__init__(scenario, float(newtons))


def make_fixed(scenario, newtons=0.0):
    return Fixed(scenario, newtons)
'''


@pytest.mark.slow
def test_cli_loads_user_code_as_module_or_file(tmp_path: Path, monkeypatch, capsys) -> None:
    (tmp_path / "mylaws.py").write_text(textwrap.dedent(USER_MODULE))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", str(tmp_path))])
    agents = [
        "constant:150",
        f"mylaws:level:value={ACTION_150!r}",
        "mylaws.py:Fixed:newtons=150",
        "mylaws:make_fixed:newtons=150",
    ]
    argv = [
        "eval",
        "--env",
        IDEAL,
        "--agents",
        *agents,
        "--out",
        str(tmp_path / "out"),
        "--no-cache",
        "--no-figures",
        "--seeds",
        "0",
        "--episodes",
        "2",
        "--episode-duration",
        "0.15",
        "--transient",
        "0.05",
        "--quick",
        "--no-progress",
    ]
    assert main(argv) == 0
    with open(tmp_path / "out" / "results.csv") as fh:
        rows = {r["agent"]: float(r["p_dis_w"]) for r in csv.DictReader(fh)}
    assert list(rows) == agents
    assert len(set(rows.values())) == 1, rows  # the same 150 N by four routes


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ("nosuchmodule_xyz:Law", "cannot import 'nosuchmodule_xyz'"),
        ("mylaws:Missing", "has no attribute 'Missing'"),
        ("mylaws:level:oops", "key=value"),
    ],
)
def test_cli_user_code_errors_are_one_line_exit_2(tmp_path: Path, monkeypatch, capsys, spec: str, match: str) -> None:
    (tmp_path / "mylaws.py").write_text(textwrap.dedent(USER_MODULE))
    monkeypatch.chdir(tmp_path)
    rc = main(
        [
            "eval",
            "--env",
            IDEAL,
            "--agents",
            spec,
            "--out",
            str(tmp_path / "o"),
            "--no-cache",
            "--quick",
            "--no-progress",
            "--no-figures",
        ]
    )
    err = capsys.readouterr().err.strip()
    assert rc == 2 and match in err and len(err.splitlines()) == 1, err


def test_unknown_names_stay_unknown() -> None:
    with pytest.raises(ValueError, match="unknown agent"):
        parse_spec("swtiching")
    assert parse_spec("pkg.mod:Law:a=1,b='x'").options == {"a": 1, "b": "x"}
    assert parse_spec("ppo:model").name == "ppo"  # a known prefix is never user code


@pytest.mark.slow
def test_worked_example_runs_in_quick_mode() -> None:
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "custom_controller.py"), "--quick"],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    for name in ("best-constant", "switching", "sign_law", "velocity-threshold:v_threshold=0.1"):
        assert f"  {name} " in proc.stdout
