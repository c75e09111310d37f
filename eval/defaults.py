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
    "optimal",
)
#: The default agents that need the single tone (its frequency, amplitude or phase).
TONE_ONLY_AGENTS = ("analytic", "open-loop", "optimal")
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
