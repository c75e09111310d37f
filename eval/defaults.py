"""Default settings of the evaluation (a light module: the CLI reads it to build ``--help``)."""

from __future__ import annotations

from typing import Any

#: The default scenarios: the ideal and the paper preset at their 80 Hz default.
DEFAULT_ENV_IDS = ("frictiongym/FrictionDamperIdeal-v0", "frictiongym/FrictionDamper-v0")
#: The default agents: every baseline but the arbitrary constant.
DEFAULT_AGENTS = (
    "analytic",
    "best-constant",
    "switching",
    "modulated",
    "lyapunov",
    "clipped-optimal",
    "clipped-optimal-lugre",
    "open-loop",
    "best-known",
)
#: The default agents that need the single tone (its frequency, amplitude or phase).
TONE_ONLY_AGENTS = ("analytic", "open-loop", "best-known", "optimal")
#: The default agents where no scenario has the single tone.
DEFAULT_BROADBAND_AGENTS = tuple(a for a in DEFAULT_AGENTS if a not in TONE_ONLY_AGENTS)
#: Seeds and episodes per seed.
DEFAULT_SEEDS = (0, 1, 2)
DEFAULT_EPISODES = 2
#: Evaluation episode length and the start-up transient not measured (s): after 0.1 s the
#: transient is below 0.1 % of the power at 80 Hz (see frictiongym.agents.tuning.TuningSetup),
#: so 0.4 s = 32 periods at 80 Hz are measured.
DEFAULT_EPISODE_DURATION = 0.5
DEFAULT_TRANSIENT = 0.1
#: Fixed draws that stand for a randomized scenario (the Random id) in an evaluation.
DEFAULT_DRAWS = 8
#: --quick: one seed of two short episodes, cheap tuning.
QUICK_SETTINGS: dict[str, Any] = {"seeds": (0,), "episodes": 2, "episode_duration": 0.25, "transient": 0.1}

#: The two definitions every report states (W).
SCORE_DEFINITION = (
    "Score: the measured score of an episode, (D - max(0, E(t0) - E(T))) / (T - t0): the contact dissipation D "
    "over the measured window [t0, T] less any drop of the stored energy E (kinetic, spring and bristle, from the "
    "energy ledger) across it, so no policy can score by spending energy stored before the window; in a steady state "
    "it equals the mean dissipated power P_dis. The RL reward is the dissipated power p_dis of each control step. "
    "Best known: the best periodic programme the project's search has found at the control rate (a lower bound on "
    "the optimum, re-optimized per grid phase). Bound: F^2/(8c), proved for every device and friction model in "
    "steady state (for a single tone, no score can exceed it)."
)
