"""The generalists of the ``frequency`` suite, per frequency: the issue-14 table.

Reads the comparison folder that ``frictiongym compare --suite frequency`` wrote (one PPO
generalist per actuator, trained over 20-200 Hz with the suite's options and hyperparameters),
e.g.::

    frictiongym compare --suite frequency --agents best-constant switching clipped-optimal --out runs/fq --name ppo
    python benchmarks/generalist_table.py runs/fq/ppo

and writes, per scenario, the best constant and the best known programme (W; the packaged
table, a lower bound on the optimum), every agent's score (the dissipated power less any drop
of stored energy over the measured window, :func:`frictiongym.envs.rollout.window_score`) and
its ratio to both (the generalist that acts there and the baselines), and the suite aggregates
(interquartile mean and worst case over the scenarios, with their 95 % bootstrap intervals,
as ``eval/suite.json`` holds them), plus each generalist's training cost, to
``benchmarks/results/generalist.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from _results import result_path, start, write


def _mean(value: Any) -> float | None:
    return None if value is None else float(value["mean"])


def _p_dis(agent: dict[str, Any]) -> float | None:
    """The raw dissipated power (W): a float from 0.3 on; before, ``p_dis_w`` was the mean-CI score."""
    value = agent.get("p_dis_w")
    return value["mean"] if isinstance(value, dict) else value


def collect(folder: Path) -> dict[str, Any]:
    """The table's data from one comparison folder (see the module docstring).

    Reads the results of 0.2 as well (``optimum``/``ratio_optimum``, the names before 0.3)."""
    summary = json.loads((folder / "summary.json").read_text())
    results = json.loads((folder / "eval" / "results.json").read_text())
    suite = json.loads((folder / "eval" / "suite.json").read_text())
    scenarios = {}
    for sc in results["scenarios"]:
        best_known = sc.get("best_known", sc.get("optimum"))
        scenarios[sc["label"]] = {
            "best_constant_w": sc["best_constant"]["power"],
            "best_known_w": None if best_known is None else best_known["power"],
            "agents": {
                a["agent"]: {
                    "score_w": _mean(a["score_w"] if "score_w" in a else a["p_dis_w"]),
                    "p_dis_w": _p_dis(a),
                    "ratio_best_constant": _mean(a["ratio_best_constant"]),
                    "ratio_best_known": _mean(a.get("ratio_best_known", a.get("ratio_optimum"))),
                    "ratio_bound": _mean(a.get("ratio_bound")),
                }
                for a in sc["agents"]
            },
        }
    policies = [
        {k: p[k] for k in ("label", "frames", "training_wall_s", "frame_stack")}
        | {"training_scenario": p["training_scenario"]}
        for p in summary["policies"]
    ]
    return {
        "folder": str(folder),
        "command": summary.get("command"),
        "settings": results["settings"],
        "policies": policies,
        "scenarios": scenarios,
        "aggregates": suite["aggregates"],
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder", type=Path, help="comparison folder of compare --suite frequency")
    p.add_argument("--out", type=Path, default=result_path("generalist"))
    args = p.parse_args(argv)
    # the record is named after its file (benchmarks/results/<name>.json)
    run = start(args.out.stem, None if argv is None else [sys.argv[0], *argv])
    data = collect(args.folder)
    labels = [x["label"] for x in data["policies"]]
    for name, row in data["scenarios"].items():
        (label,) = [x for x in labels if x in row["agents"]] or [None]
        pol = row["agents"].get(label) if label else None
        cell = "-" if pol is None else f"{pol['ratio_best_constant']:.3f} / {pol['ratio_best_known']:.3f}"
        print(f"{name:14s} best const {row['best_constant_w']:8.3f} W  best known {row['best_known_w']:8.3f} W  {cell}")
    for agg in data["aggregates"]:
        if agg["agent"] in labels:
            print(
                f"{agg['agent']} / {agg['reference']}: IQM {agg['iqm']:.3f}, worst {agg['worst']:.3f} ({agg['worst_scenario']})"
            )
    print(f"wrote {write(run, data, path=args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
