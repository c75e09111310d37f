"""``frictiongym models``: the pretrained policies shipped with the package, with their scores."""

from __future__ import annotations

import argparse
import json
from typing import Any


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "models",
        help="list the pretrained policies shipped with the package (pretrained:NAME), with their scores",
        description="List the pretrained policies that ship with frictiongym: name, algorithm, training scenario, "
        "seed, frames and the score of the model card (mean over the fixed episodes of frictiongym eval, with its "
        "95 %% interval, and its ratios to the best constant and the best known programme). Evaluate one with "
        "frictiongym eval --agents pretrained:NAME; load it in Python with "
        "frictiongym.agents.load_pretrained(NAME). Model files are pickles: loading one runs code from it.",
    )
    p.add_argument("name", nargs="?", default=None, help="show this policy's model card (Markdown) instead")
    p.add_argument("--json", action="store_true", help="print JSON (the list, or the named policy's card)")
    p.set_defaults(func=run)


def _fmt(value: Any, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def table(rows: list[dict[str, Any]]) -> str:
    """The listing as a Markdown table."""
    lines = [
        "| name | algorithm | scenario | seed | frames | score (W) | 95 % CI (W) | / best constant | / best known |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['name']} | {r['algorithm']} | {r['scenario']} | {r['seed']} | {r['frames']} | "
            f"{r['score_w']:.4g} | +- {_fmt(r['score_ci95_w'], '.2g')} | {_fmt(r['ratio_best_constant'], '.3f')} | "
            f"{_fmt(r['ratio_best_known'], '.3f')} |"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from ...agents.pretrained import listing, load_card, render_card

    if args.name is not None:
        card = load_card(args.name)
        print(json.dumps(card, indent=2) if args.json else render_card(card))
        return 0
    rows = listing()
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    if not rows:
        print("frictiongym models: no pretrained policies are installed")
        return 0
    print(table(rows))
    print("\nevaluate one: frictiongym eval --agents pretrained:NAME [your agents ...] --env ENV_ID")
    return 0
