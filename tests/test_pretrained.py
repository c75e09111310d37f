"""The pretrained policies shipped with the package: each scores its model card's number.

Each shipped policy is evaluated under its card's protocol (the card's fixed episode seeds,
episodes, duration and unmeasured start) and must reproduce the card's score within 0.5 %, so
a change of the physics, the env or the score that invalidates the shipped cards fails here.
No training: a few seconds per policy."""

from __future__ import annotations

import json
import zipfile
from collections.abc import Iterator

import pytest

from frictiongym.agents.pretrained import (
    CARD_KEYS,
    available,
    load_card,
    load_pretrained,
    policy_dir,
    render_card,
)
from frictiongym.agents.registry import make_agent, parse_spec
from frictiongym.cli import main
from frictiongym.envs.scenario import Scenario
from frictiongym.eval.evaluate import EvalSettings, evaluate_agent

pytest.importorskip("stable_baselines3")  # loading a policy needs the train extra

NAMES = available()
#: The policies the package must ship (issue 26 item 5: PPO specialists of both nominal ids).
REQUIRED = ("ppo-ideal-80hz", "ppo-paper-80hz")
VERSIONS = ("python", "torch", "stable_baselines3", "gymnasium", "numpy", "numba")


@pytest.fixture(autouse=True, scope="module")
def one_torch_thread() -> Iterator[None]:
    """One torch thread, as in training: on a busy machine more spin-wait (70 ms per step)."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def test_the_nominal_specialists_ship() -> None:
    import frictiongym.agents

    assert set(REQUIRED) <= set(NAMES)
    assert frictiongym.agents.load_pretrained is load_pretrained  # the package-level name


def _settings(card: dict) -> EvalSettings:
    p = card["protocol"]
    return EvalSettings(
        seeds=tuple(p["seeds"]),
        episodes=int(p["episodes"]),
        episode_duration=float(p["episode_duration_s"]),
        transient=float(p["transient_s"]),
        confidence=float(p["confidence"]),
        deterministic=bool(p["deterministic"]),
    )


@pytest.mark.parametrize("name", NAMES)
def test_policy_scores_its_card(name: str) -> None:
    card = load_card(name)
    scenario = Scenario.from_dict(card["scenario"])
    agent = load_pretrained(name)
    assert agent.spec == f"pretrained:{name}" and agent.card == card
    result = evaluate_agent(agent, scenario, _settings(card), reference_power=(None, card["score"]["best_constant_w"]))
    assert result.power.n == card["score"]["episodes"]
    assert result.power.mean == pytest.approx(card["score"]["mean_w"], rel=0.005)
    assert result.ratio_best_constant.mean == pytest.approx(card["score"]["ratio_best_constant"], rel=0.005)


@pytest.mark.parametrize("name", NAMES)
def test_card_is_complete(name: str) -> None:
    card = load_card(name)
    assert set(CARD_KEYS) <= set(card)
    assert set(VERSIONS) <= set(card["versions"])
    assert card["frames"] >= card["budget_frames"] > 0
    assert card["training"]["wall_s"] > 0 and card["commit"]
    s = card["score"]
    assert (
        s["ci95_w"] > 0
        and len(s["per_episode_w"]) == s["episodes"] == len(card["protocol"]["seeds"]) * card["protocol"]["episodes"]
    )
    assert s["mean_w"] == pytest.approx(sum(s["per_episode_w"]) / s["episodes"])
    # the rendered card is the card's (regenerated, it is the committed file)
    assert (policy_dir(name) / "card.md").read_text() == render_card(card)


@pytest.mark.parametrize("name", NAMES)
def test_optimizer_state_is_stripped(name: str) -> None:
    import io

    import torch

    with zipfile.ZipFile(policy_dir(name) / "model.zip") as zf:
        # PPO saves policy.optimizer.pth; TD3 and SAC one per network (actor, critic, entropy)
        files = [f for f in zf.namelist() if f.endswith("optimizer.pth")]
        states = [torch.load(io.BytesIO(zf.read(f)), weights_only=True) for f in files]
    assert files, "the model holds no optimizer file to check"
    assert all(state["state"] == {} for state in states), "the shipped model carries optimizer moments"
    card = load_card(name)
    assert card["files"]["model_bytes"] < card["files"]["trained_model_bytes"]


def test_models_lists_them(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["models"]) == 0
    out = capsys.readouterr().out
    for name in NAMES:
        assert f"| {name} |" in out
        assert f"{load_card(name)['score']['mean_w']:.4g}" in out
    assert main(["models", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == NAMES
    assert main(["models", NAMES[0]]) == 0
    assert capsys.readouterr().out.startswith(f"# Model card: {NAMES[0]}")


def test_unknown_name_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ValueError, match="unknown pretrained policy 'nope'.*ppo-ideal-80hz"):
        load_pretrained("nope")
    with pytest.raises(ValueError, match="unknown pretrained policy"):
        parse_spec("pretrained:nope")
    with pytest.raises(ValueError, match="needs a name"):
        parse_spec("pretrained:")
    assert main(["models", "nope"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "unknown pretrained policy 'nope'" in err


def test_spec_builds_the_policy_and_checks_the_actuator() -> None:
    from frictiongym.agents.base import AgentDoesNotFit

    ideal = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0")
    agent = make_agent("pretrained:ppo-ideal-80hz", ideal)
    assert agent.spec == "pretrained:ppo-ideal-80hz" and agent.actuator == "ideal"
    with pytest.raises(AgentDoesNotFit, match="actuator"):
        make_agent("pretrained:ppo-ideal-80hz", Scenario.from_env_id("frictiongym/FrictionDamper-v0"))
