"""``frictiongym eval`` end to end on a tiny budget, and its one-line errors."""

from __future__ import annotations

import csv
import json

import pytest

from frictiongym.cli import main

IDEAL = "frictiongym/FrictionDamperIdeal-v0"


@pytest.mark.slow
def test_eval_cli_writes_every_file_it_promises(tmp_path, capsys, tiny_eval_flags) -> None:
    out = tmp_path / "eval"
    cache = tmp_path / "cache"
    agents = ["constant:0", "analytic", "best-constant", "switching:f_high=200,f_low=0"]
    rc = main(
        [
            "eval",
            "--agents",
            *agents,
            "--env",
            IDEAL,
            "--frequency",
            "60",
            "80",
            "--out",
            str(out),
            "--cache-dir",
            str(cache),
            *tiny_eval_flags,
        ]
    )
    assert rc == 0
    printed = capsys.readouterr().out
    for a in agents:
        assert a in printed
    assert "ideal-60Hz" in printed and "ideal-80Hz" in printed
    for name in ("results.csv", "episodes.csv", "results.json"):
        assert (out / name).is_file()
    for label in ("ideal-60Hz", "ideal-80Hz"):
        for kind in ("bars", "power_vs_normal_force", "loops", "time"):
            assert (out / "figures" / f"{kind}_{label}.png").stat().st_size > 1000
    with open(out / "results.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * len(agents)
    best = [r for r in rows if r["agent"] == "best-constant"]
    assert all(abs(float(r["ratio_best_constant"]) - 1.0) < 0.01 for r in best)  # the env agrees with the search
    with open(out / "episodes.csv") as fh:
        assert len(list(csv.DictReader(fh))) == 2 * len(agents) * 2
    data = json.loads((out / "results.json").read_text())
    assert data["settings"]["episode_duration_s"] == 0.15
    assert list(cache.glob("best-constant-*.json"))  # the tuning cache on disk


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--agents", "nonsense"], "unknown agent 'nonsense'"),
        (["--agents", "constant:999"], "must lie in [0, 200] N"),
        (["--env", "frictiongym/Nope-v0"], "unknown env id"),
        (["--env-kwargs", "=3"], "--env-kwargs expects key=value"),
        (["--env-kwargs", "episode_duration=3"], "use --episode-duration"),
        (["--transient", "1.0"], "transient must lie in"),
    ],
)
def test_eval_cli_bad_input_is_one_line(tmp_path, capsys, argv, match, tiny_eval_flags) -> None:
    base = ["eval", "--agents", "constant:0", "--env", IDEAL, "--out", str(tmp_path), "--no-cache", *tiny_eval_flags]
    rc = main(base + argv)
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert match in err
    assert len(err.splitlines()) == 1 and err.startswith("frictiongym eval: error:")
