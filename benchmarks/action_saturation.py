"""How close to the amplifier's bounds each policy drives the normal force: the SAC/TD3 diagnosis.

    python benchmarks/action_saturation.py AGENT [AGENT ...] [--scenario ENV_ID] [--episodes N]

The best known programmes at 80 Hz are close to bang-bang (the force at its bounds for most of
the period, ``frictiongym.agents.best_known``), and so is TD3's policy; SAC's score stops near the
switching law's. This measures, per agent (any ``frictiongym eval --agents`` spec, e.g.
``sac:runs/sweeps/nominal_offpolicy/<trial>/run``), over the steady part of ``--episodes``
deterministic episodes (the first ``--skip`` control steps left out: the transient), the
fraction of control steps whose command is within 1 %, 2 % and 5 % of the action range from a
bound, the histogram of the command over the range (10 bins) and the mean dissipated power over
the same steps (W; a steady window, so it is close to the score).
Writes ``benchmarks/results/action_saturation.json``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import start, write  # noqa: E402

#: Distances from a bound, as fractions of the action range.
NEAR = (0.01, 0.02, 0.05)


def measure(spec: str, env_id: str, episodes: int, skip: int) -> dict[str, object]:
    """The fractions near the bounds, the histogram and the mean score of one agent, from the
    shared batched rollout (:func:`frictiongym.envs.rollout.run_episodes`: one copy per episode,
    every copy traced, so the command after saturation and the power of each control step)."""
    import frictiongym  # noqa: F401  (registers the ids)
    from frictiongym.agents.registry import make_agent
    from frictiongym.envs.make import make_vec
    from frictiongym.envs.rollout import run_episodes
    from frictiongym.envs.scenario import Scenario
    from frictiongym.eval.evaluate import scenario_seen_by

    scenario = Scenario.from_env_id(env_id)
    steps = scenario.episode_steps
    if steps <= skip:
        raise ValueError(f"the episode has {steps} control steps, not more than --skip {skip}")
    agent = make_agent(spec, scenario, quick=True)
    venv = make_vec(scenario_seen_by(agent, scenario, scenario.episode_duration), episodes)
    try:
        r = run_episodes(
            venv,
            lambda o, st, e: agent.predict(o, st, e, deterministic=True),
            steps,
            skip,
            seeds=[1000 + e for e in range(episodes)],
            trace_rows=range(episodes),
        )
    finally:
        venv.close()
    lo, hi = scenario.params.u_min, scenario.params.u_max
    u = ((r.trace["u_cmd"][skip:] - lo) / (hi - lo)).ravel()
    edge = np.minimum(u, 1.0 - u)
    return {
        "agent": spec,
        "steps": int(u.size),
        "near_bound": {f"{d:g}": float(np.mean(edge <= d)) for d in NEAR},
        "histogram": np.histogram(u, bins=10, range=(0.0, 1.0))[0].tolist(),
        "p_dis_steady_w": float(np.mean(r.p_dis)),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("agents", nargs="+", help="agent specs (frictiongym eval --agents form)")
    p.add_argument("--scenario", default="frictiongym/FrictionDamperIdeal-v0", help="env id (default: ideal, 80 Hz)")
    p.add_argument("--episodes", type=int, default=3, help="deterministic episodes per agent (default 3)")
    p.add_argument("--skip", type=int, default=200, help="control steps of transient left out (default 200)")
    args = p.parse_args(argv)
    if args.episodes < 1 or args.skip < 0:
        raise SystemExit("action_saturation: --episodes must be >= 1 and --skip >= 0")
    run = start("action_saturation", None if argv is None else ["benchmarks/action_saturation.py", *argv])
    rows = []
    for spec in args.agents:
        try:
            rows.append(measure(spec, args.scenario, args.episodes, args.skip))
        except (ValueError, FileNotFoundError) as exc:
            raise SystemExit(f"action_saturation: {spec}: {exc}") from None
        r = rows[-1]
        near = ", ".join(f"{float(k):.0%}: {v:.2f}" for k, v in r["near_bound"].items())  # type: ignore[union-attr]
        print(f"{spec}: P_dis {r['p_dis_steady_w']:.3f} W; fraction of steps within a bound by {near}")
    print(write(run, {"scenario": args.scenario, "episodes": args.episodes, "skip": args.skip, "agents": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
