"""The record of a ``frictiongym compare`` run that the README's main-job table is made from.

Reads ``RUN/eval/results.json`` and ``RUN/summary.json`` of a finished comparison and writes
``benchmarks/results/compare.json``: per scenario the references (analytic optimum, best
constant, best known programme, proved bound, in W) and per agent the score with its 95 %
half-width, the raw P_dis, and the ratios to the best constant, the best known programme and
the bound, verbatim from the run; with the run's folder, the machine, the load and the commit.
Usage::

    frictiongym compare --out runs/compare && python benchmarks/compare_record.py runs/compare/compare_<stamp>
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from _results import start, write


def _mean(x: Any) -> Any:
    return x["mean"] if isinstance(x, dict) else x


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="the comparison's folder (holds summary.json and eval/results.json)")
    args = ap.parse_args()
    run = start("compare")
    results = json.loads((args.run / "eval" / "results.json").read_text(encoding="utf-8"))
    summary = json.loads((args.run / "summary.json").read_text(encoding="utf-8"))
    scenarios = []
    for s in results["scenarios"]:
        best_known = s.get("best_known") or {}
        agents = []
        for a in s["agents"]:
            score = a["score_w"]
            agents.append(
                {
                    "agent": a["agent"].split(":")[0] if a["agent"].startswith("ppo:") else a["agent"],
                    "score_w": score["mean"],
                    "score_ci95_w": score["half_width"],
                    "p_dis_w": a["p_dis_w"],
                    "stored_energy_drop_j": a["stored_energy_drop_j"],
                    "ratio_best_constant": _mean(a["ratio_best_constant"]),
                    "ratio_best_known": _mean(a["ratio_best_known"]),
                    "ratio_bound": _mean(a["ratio_bound"]),
                    "ratio_analytic": _mean(a["ratio_analytic"]),
                    "a_over_f": a["a_over_f"],
                }
            )
        scenarios.append(
            {
                "scenario": s["label"],
                "analytic_w": s["analytic_optimum"]["power"],
                "best_constant_w": s["best_constant"]["power"],
                "best_known_w": best_known.get("power"),
                "best_known_fixed_table_w": best_known.get("power_fixed"),
                "bound_w": best_known.get("power_bound"),
                "agents": agents,
            }
        )
    write(
        run,
        {
            "run": str(args.run),
            "command": "frictiongym compare",
            "summary": summary,
            "eval_settings": results["settings"],
            "eval_wall_s": results["wall_time_s"],
            "scenarios": scenarios,
        },
    )


if __name__ == "__main__":
    main()
