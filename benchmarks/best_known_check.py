"""Does any agent score above the best known programme? The record of a suite evaluation.

Reads ``RUN/results.json`` of ``frictiongym eval --suite frequency --optimum --agents ...`` and
writes ``benchmarks/results/best_known_check.json``: per scenario the best known programme
(W), every agent's ratio to it with its 95 % half-width over the episodes, and the largest ratio
with the amount by which it exceeds 1 beyond its half-width (0 when within it). Usage::

    frictiongym eval --suite frequency --optimum --agents switching clipped-optimal clipped-optimal-lugre best-known \\
        --no-figures --out runs/eval_freq && python benchmarks/best_known_check.py runs/eval_freq
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from _results import start, write


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="the evaluation's --out folder (holds results.json)")
    args = ap.parse_args()
    run = start("best_known_check")
    results = json.loads((args.run / "results.json").read_text(encoding="utf-8"))
    rows = []
    for s in results["scenarios"]:
        ratios = {a["agent"]: a["ratio_best_known"] for a in s["agents"] if a.get("ratio_best_known")}
        top = max(ratios, key=lambda k: ratios[k]["mean"])
        r = ratios[top]
        rows.append(
            {
                "scenario": s["label"],
                "best_known_w": s["best_known"]["power"],
                "ratios": {k: {"mean": v["mean"], "half_width": v["half_width"]} for k, v in ratios.items()},
                "top_agent": top,
                "top_ratio": r["mean"],
                "top_half_width": r["half_width"],
                "excess_beyond_interval": max(0.0, r["mean"] - (r["half_width"] or 0.0) - 1.0),
            }
        )
        print(f"{s['label']:<14} top {top:<22} {r['mean']:.4f} +- {r['half_width']:.4f}")
    worst = max(rows, key=lambda x: x["excess_beyond_interval"])
    print(f"largest excess beyond the interval: {worst['excess_beyond_interval']:.4f} ({worst['scenario']})")
    write(
        run,
        {"run": str(args.run), "settings": results["settings"], "wall_time_s": results["wall_time_s"], "rows": rows},
    )


if __name__ == "__main__":
    main()
