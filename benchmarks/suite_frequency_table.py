"""The ``frequency`` suite's per-scenario table: the record of one suite evaluation.

Reads the folder that ``frictiongym eval --suite frequency --optimum`` wrote (``results.json``
and ``suite.json``), with the classical laws and a PPO policy trained on the Random id, e.g.::

    frictiongym train --env frictiongym/FrictionDamperRandom-v0 --seed 0 --out runs/rtrain --name random_ppo_s0
    frictiongym eval --suite frequency --optimum --agents best-constant switching clipped-optimal \\
        ppo:runs/rtrain/random_ppo_s0 --no-figures --out runs/sf_eval
    python benchmarks/suite_frequency_table.py runs/sf_eval --eval-command "frictiongym eval ..."

and writes ``benchmarks/results/suite_frequency.json``: per scenario the best constant, the best
known programme and the bound (W), and every agent's score (the dissipated power less any drop
of stored energy over the measured window, :func:`frictiongym.envs.rollout.window_score`; the
raw dissipated power beside it) with its ratios to the three; the suite aggregates of
``suite.json`` verbatim; and the PPO run's training (frames, wall time, the command) where its
folder is found. ``eval`` does not record its own command line, so ``--eval-command`` names it.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import yaml
from _results import result_path, start, write


def _mean(value: dict[str, Any] | None) -> float | None:
    return None if value is None else float(value["mean"])


def _policy(agent: str) -> dict[str, Any] | None:
    """The training facts of a ``ppo:RUN`` agent from its run folder (``status.json``, ``config.yaml``)."""
    folder = Path(agent.split(":", 1)[1])
    facts: dict[str, Any] = {"agent": agent, "run": str(folder)}
    if (folder / "status.json").is_file():
        facts["status"] = json.loads((folder / "status.json").read_text())
    if (folder / "config.yaml").is_file():
        config = yaml.safe_load((folder / "config.yaml").read_text())
        facts["config"] = {k: config.get(k) for k in ("algo", "total_timesteps", "seed", "n_envs", "hyperparams")}
        facts["config"]["env_id"] = (config.get("scenario") or {}).get("env_id")
    return facts


def collect(folder: Path) -> dict[str, Any]:
    """The table's data from one evaluation folder (see the module docstring)."""
    results = json.loads((folder / "results.json").read_text())
    suite = json.loads((folder / "suite.json").read_text())
    scenarios = []
    for sc in results["scenarios"]:
        best_known = sc.get("best_known")
        agents = []
        bound = None
        for a in sc["agents"]:
            score = a["score_w"]
            if a.get("ratio_bound") and score["mean"]:
                bound = score["mean"] / a["ratio_bound"]["mean"]
            agents.append(
                {
                    "agent": a["agent"],
                    "score_w": score["mean"],
                    "score_ci95_w": score["half_width"],
                    "p_dis_w": a["p_dis_w"],
                    "ratio_best_constant": _mean(a["ratio_best_constant"]),
                    "ratio_best_known": _mean(a.get("ratio_best_known")),
                    "ratio_best_known_ci95": None
                    if a.get("ratio_best_known") is None
                    else a["ratio_best_known"]["half_width"],
                    "ratio_bound": _mean(a.get("ratio_bound")),
                    "ratio_analytic": _mean(a.get("ratio_analytic")),
                    "a_over_f": a.get("a_over_f"),
                    "x_rms_m": a["x_rms_m"],
                    "f_n_mean_n": a["f_n_mean_n"],
                }
            )
        scenarios.append(
            {
                "scenario": sc["label"],
                "analytic_w": sc["analytic_optimum"].get("power"),
                "best_constant_w": sc["best_constant"]["power"],
                "best_known_w": None if best_known is None else best_known["power"],
                "bound_w": bound,
                "agents": agents,
                "skipped_agents": sc.get("skipped_agents", []),
            }
        )
    ppo = next((a["agent"] for sc in results["scenarios"] for a in sc["agents"] if a["agent"].startswith("ppo")), None)
    return {
        "run": str(folder),
        "eval_settings": results["settings"],
        "eval_wall_s": results.get("wall_time_s"),
        "policy": None if ppo is None else _policy(ppo),
        "suite": suite,
        "scenarios": scenarios,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder", type=Path, help="the --out folder of frictiongym eval --suite frequency --optimum")
    p.add_argument("--eval-command", required=True, help="the eval command line that wrote the folder")
    p.add_argument("--train-command", help="the command that trained the PPO policy")
    p.add_argument("--out", type=Path, default=result_path("suite_frequency"))
    args = p.parse_args(argv)
    run = start(args.out.stem, None if argv is None else [sys.argv[0], *argv])
    data = collect(args.folder)
    data["eval_command"] = args.eval_command
    data["train_command"] = args.train_command
    for row in data["scenarios"]:
        cells = "  ".join(
            f"{a['agent'].split(':')[0]} {a['ratio_best_known']:.3f}"
            for a in row["agents"]
            if a["ratio_best_known"] is not None
        )
        print(
            f"{row['scenario']:14s} best const {row['best_constant_w']:8.3f} W  best known {row['best_known_w']:8.3f} W  {cells}"
        )
    for agg in data["suite"]["aggregates"]:
        print(
            f"{agg['agent']} / {agg['reference']}: IQM {agg['iqm']:.3f}, worst {agg['worst']:.3f} ({agg['worst_scenario']})"
        )
    print(f"wrote {write(run, data, path=args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
