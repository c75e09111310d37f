"""The per-family table of the ``broadband`` suite: references and trained policy variants.

Reads the comparison folders that ``frictiongym compare --suite broadband`` wrote, one per
policy variant (plain PPO, PPO on stacked frames, RecurrentPPO), e.g.::

    frictiongym compare --suite broadband --timesteps 200000 --name ppo --out runs/bb
    frictiongym compare --suite broadband --timesteps 200000 --frame-stack 8 --name ppo-stack8 --out runs/bb
    frictiongym compare --suite broadband --timesteps 200000 --algo ppo_lstm --name ppo_lstm --out runs/bb
    python benchmarks/broadband_table.py runs/bb/ppo runs/bb/ppo-stack8 runs/bb/ppo_lstm

and writes, per scenario (one per excitation family), the in-sample references of its
evaluation (best constant, best classical law, clairvoyant best found, the ceiling no
controller exceeds; :func:`frictiongym.eval.evaluate.broadband_reference`) and the mean score
of each variant (the dissipated power less any drop of stored energy over the measured window,
:func:`frictiongym.envs.rollout.window_score`; the raw power beside it) with its ratios, plus each variant's training cost (frames and wall time) to
``benchmarks/results/broadband.json``. Every folder must have been evaluated on the same
episodes (the same evaluation settings): the references are then identical, and a mismatch
is an error rather than a silently mixed table.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import yaml
from _results import result_path, start, write

#: Relative tolerance of the check that two folders hold the same references.
SAME_REFERENCE = 1e-9


def _score(agent: dict[str, Any]) -> dict[str, float]:
    """The agent's score (mean and half-width, W); before 0.3 ``p_dis_w`` held the raw power so."""
    score = agent["score_w"] if "score_w" in agent else agent["p_dis_w"]
    return {k: score[k] for k in ("mean", "half_width")}


def collect(folders: list[Path]) -> dict[str, Any]:
    """The table's data from the comparison folders (see the module docstring)."""
    variants: list[dict[str, Any]] = []
    scenarios: dict[str, dict[str, Any]] = {}
    settings = None
    for folder in folders:
        summary = json.loads((folder / "summary.json").read_text())
        results = json.loads((folder / "eval" / "results.json").read_text())
        if settings is None:
            settings = results["settings"]
        elif results["settings"] != settings:
            raise ValueError(f"{folder} was evaluated with other settings than {folders[0]}")
        label = summary["policies"][0]["label"]
        trained = yaml.safe_load((Path(summary["policies"][0]["run"]) / "config.yaml").read_text())
        variants.append(
            {
                "label": label,
                "folder": str(folder),
                "command": summary.get("command"),
                "frames": sum(p["frames"] for p in summary["policies"]),
                "training_wall_s": sum(p["training_wall_s"] for p in summary["policies"]),
                "policies": len(summary["policies"]),
                "frame_stack": summary["policies"][0].get("frame_stack", 1),
                # how the policies were trained (the hyperparameters resolved at the time)
                "hyperparams_source": trained.get("hyperparams_source"),
                "gamma": trained["hyperparams"].get("gamma"),
                "gae_lambda": trained["hyperparams"].get("gae_lambda"),
            }
        )
        for sc in results["scenarios"]:
            refs = {
                "family": sc["scenario"]["excitation"]["kind"],
                "best_constant_w": sc["best_constant"]["power"],
                "best_constant_command": sc["best_constant"].get("command"),
                "best_classical": sc["best_classical"]["law"],
                "best_classical_w": sc["best_classical"]["power"],
                "clairvoyant_w": sc["clairvoyant"]["power"],
                "ceiling_w": sc["clairvoyant"]["ceiling"],
            }
            row = scenarios.setdefault(sc["label"], {**refs, "policies": {}})
            for key in ("best_constant_w", "best_classical_w", "clairvoyant_w", "ceiling_w"):
                if not math.isclose(row[key], refs[key], rel_tol=SAME_REFERENCE):
                    raise ValueError(f"{folder}: {sc['label']} has {key} {refs[key]} against {row[key]} before")
            (agent,) = [a for a in sc["agents"] if a["agent"] == label]
            row["policies"][label] = {
                "score_w": _score(agent),
                "p_dis_w": agent["p_dis_w"] if not isinstance(agent["p_dis_w"], dict) else None,
                "ratio_best_constant": agent["ratio_best_constant"]["mean"],
                "ratio_best_classical": agent["ratio_best_classical"]["mean"],
                "ratio_clairvoyant": agent["ratio_clairvoyant"]["mean"],
            }
    return {"settings": settings, "variants": variants, "scenarios": scenarios}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+", type=Path, help="comparison folders of compare --suite broadband")
    p.add_argument("--out", type=Path, default=result_path("broadband"))
    args = p.parse_args(argv)
    # the record is named after its file (benchmarks/results/<name>.json)
    run = start(args.out.stem, None if argv is None else [sys.argv[0], *argv])
    data = collect(args.folders)
    labels = [v["label"] for v in data["variants"]]
    print(
        f"{'scenario':24s} {'best const':>10s} {'best law':>24s} "
        + " ".join(f"{x:>12s}" for x in labels)
        + "  clairvoyant"
    )
    for name, row in data["scenarios"].items():
        law = f"{row['best_classical']} {row['best_classical_w']:.2f}"
        cells = " ".join(f"{row['policies'][x]['score_w']['mean']:12.3f}" for x in labels)
        print(f"{name:24s} {row['best_constant_w']:10.3f} {law:>24s} {cells}  {row['clairvoyant_w']:.3f}")
    for v in data["variants"]:
        print(
            f"{v['label']}: {v['frames']} frames in {v['training_wall_s']:.0f} s over {v['policies']} trainings"
            f" (gamma {v['gamma']}, gae_lambda {v['gae_lambda']})"
        )
    print(f"wrote {write(run, data, path=args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
