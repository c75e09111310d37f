"""Pretrained policies shipped with the package, loadable by name.

Each shipped policy is a folder ``agents/data/pretrained/<NAME>/`` (``frictiongym/agents/data/
pretrained/<NAME>/`` when installed) in the layout of a ``frictiongym train`` run folder:

* ``model.zip``: the stable-baselines3 model with the optimizer state stripped (the Adam
  moments are dropped: the policy acts exactly as trained, and training it further starts a
  fresh optimizer);
* ``vecnormalize.pkl``: the frozen observation statistics of the training run;
* ``config.yaml``: the run's resolved training config (scenario, algorithm, hyperparameters);
* ``card.json``: its model card: the scenario (its full dict), algorithm, hyperparameters, seed,
  frames, wall time, machine, commit, library versions, and the score with its 95 % interval
  under a stated protocol (the episode seeds, episodes per seed, evaluation duration and
  unmeasured start of ``frictiongym eval``); ``card.md`` renders it (:func:`render_card`).

``load_pretrained(NAME)`` returns the policy as an agent with the project's ``predict``
(:class:`~frictiongym.agents.sb3_loader.SB3Agent`); ``frictiongym eval --agents pretrained:NAME``
evaluates it and ``frictiongym models`` lists them with their scores. The files ship with the
package: nothing is downloaded. A model file is a pickle (SB3's zip holds pickled objects, as
does ``vecnormalize.pkl``): loading one runs code from it, so load only files you trust; the
folders shipped here were written by ``benchmarks/ship_pretrained.py`` from training runs of
this repository.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .sb3_loader import SB3Agent

#: The folder of the shipped policies.
PRETRAINED_DIR = Path(__file__).resolve().parent / "data" / "pretrained"
CARD_FILE = "card.json"
CARD_MARKDOWN = "card.md"
#: The spec prefix of ``frictiongym eval --agents pretrained:NAME``.
SPEC_PREFIX = "pretrained"
#: The card's keys every shipped policy must have.
CARD_KEYS = ("name", "algorithm", "scenario", "hyperparameters", "seed", "frames", "score", "protocol")


def available(root: Path | None = None) -> list[str]:
    """The names of the shipped policies (folders under ``root`` holding a card), sorted."""
    folder = PRETRAINED_DIR if root is None else Path(root)
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if (p / CARD_FILE).is_file())


def policy_dir(name: str, root: Path | None = None) -> Path:
    """The folder of the shipped policy ``name``; ValueError listing the shipped names otherwise."""
    names = available(root)
    if not isinstance(name, str) or name not in names:
        listed = ", ".join(names) if names else "none are installed"
        raise ValueError(f"unknown pretrained policy {name!r}; name must be one of: {listed} (frictiongym models)")
    return (PRETRAINED_DIR if root is None else Path(root)) / name


def load_card(name: str, root: Path | None = None) -> dict[str, Any]:
    """The model card (``card.json``) of the shipped policy ``name``."""
    path = policy_dir(name, root) / CARD_FILE
    card = json.loads(path.read_text(encoding="utf-8"))
    missing = [k for k in CARD_KEYS if k not in card]
    if missing:
        raise ValueError(f"model card {path} lacks {', '.join(missing)}")
    return card


def load_pretrained(name: str, device: str = "cpu", root: Path | None = None) -> SB3Agent:
    """The shipped policy ``name`` as an agent (``predict`` as SB3's; observation normalization
    and options as at training). Its ``spec`` is ``pretrained:NAME`` and its ``card`` the model
    card. Unpickles the shipped files: see the module docstring."""
    folder = policy_dir(name, root)
    card = load_card(name, root)
    agent = SB3Agent(str(card["algorithm"]), folder, device=device)
    agent.spec = f"{SPEC_PREFIX}:{name}"
    agent.card = card  # type: ignore[attr-defined]
    return agent


# ---------------------------------------------------------------------------- cards
def _fmt(value: Any, spec: str = ".4g") -> str:
    return "-" if value is None else format(value, spec) if isinstance(value, (int, float)) else str(value)


def score_text(card: dict[str, Any]) -> str:
    """``39.37 W +- 0.09 (95 %, 6 episodes)``: the card's score and its interval."""
    s = card["score"]
    half = s.get("ci95_w")
    return f"{s['mean_w']:.4g} W" + ("" if half is None else f" +- {half:.2g}") + f" (95 %, {s['episodes']} episodes)"


def _trained_on(scenario: dict[str, Any]) -> str:
    """``env_id`` and what is drawn per episode (``frequency 14-280 Hz``) of a training scenario dict."""
    drawn = ", ".join(
        f"{k} {v[0]:g}-{v[1]:g}" + (" Hz" if k == "frequency" else "")
        for k, v in (scenario.get("randomize") or {}).items()
        if isinstance(v, (list, tuple)) and len(v) == 2
    )
    return f"{scenario.get('env_id', '-')}" + (f", {drawn} drawn per episode" if drawn else "")


def render_card(card: dict[str, Any]) -> str:
    """The model card as Markdown (``card.md``)."""
    p, s, t = card["protocol"], card["score"], card.get("training", {})
    lines = [
        f"# Model card: {card['name']}",
        "",
        str(card.get("description", "")),
        "",
        "| | |",
        "|---|---|",
        f"| algorithm | {card['algorithm']} |",
        f"| scenario | {card['scenario'].get('name') or card['scenario'].get('env_id')} (full dict below) |",
        *(
            [
                f"| trained on | {_trained_on(card['training_scenario'])} (a distribution; the score is on the scenario above) |"
            ]
            if "training_scenario" in card
            else []
        ),
        f"| seed | {card['seed']} |",
        f"| frames | {card['frames']} |",
        f"| training wall time | {_fmt(t.get('wall_s'), '.0f')} s on {t.get('machine', '-')} |",
        f"| commit | trained at {t.get('commit') or '-'}, card written at {card.get('commit', '-')} |",
        f"| score | {score_text(card)} |",
        f"| / best constant | {_fmt(s.get('ratio_best_constant'), '.4f')} (best constant {_fmt(s.get('best_constant_w'))} W) |",
        f"| / best known | {_fmt(s.get('ratio_best_known'), '.4f')} (best known {_fmt(s.get('best_known_w'))} W) |",
        f"| model file | {_fmt(card.get('files', {}).get('model_bytes'), 'd')} bytes (optimizer state stripped) |",
        "",
        "## Protocol",
        "",
        f"Episode seeds {p['seeds']}, {p['episodes']} episodes per seed, {p['episode_duration_s']} s episodes of "
        f"which the first {p['transient_s']} s are not measured, deterministic actions: the defaults of "
        "`frictiongym eval`. " + str(card.get("score_definition", "")),
        "",
        "Reproduce the score, and score your own agent beside it under the same protocol:",
        "",
        "```bash",
        str(card.get("eval_command", "")),
        "```",
        "",
        "## Library versions",
        "",
        *(f"- {k}: {v}" for k, v in card.get("versions", {}).items()),
        "",
        "## Hyperparameters",
        "",
        "```json",
        json.dumps(card["hyperparameters"], indent=2),
        "```",
        "",
        "## Scenario",
        "",
        "```json",
        json.dumps(card["scenario"], indent=2),
        "```",
        "",
        *(
            ["## Training scenario", "", "```json", json.dumps(card["training_scenario"], indent=2), "```", ""]
            if "training_scenario" in card
            else []
        ),
        "Trust what you load: the model file and the statistics are pickles, which run code when loaded.",
        "",
    ]
    return "\n".join(lines)


def listing(root: Path | None = None) -> list[dict[str, Any]]:
    """One row per shipped policy: name, algorithm, scenario, seed, frames and score (for ``frictiongym models``)."""
    rows = []
    for name in available(root):
        card = load_card(name, root)
        s = card["score"]
        rows.append(
            {
                "name": name,
                "algorithm": card["algorithm"],
                "scenario": card["scenario"].get("name") or card["scenario"].get("env_id"),
                "env_id": card["scenario"].get("env_id"),
                "seed": card["seed"],
                "frames": card["frames"],
                "score_w": s["mean_w"],
                "score_ci95_w": s.get("ci95_w"),
                "ratio_best_constant": s.get("ratio_best_constant"),
                "ratio_best_known": s.get("ratio_best_known"),
            }
        )
    return rows
