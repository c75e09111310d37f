"""frictiongym: reinforcement learning on a semi-active dry-friction vibration damper.

Importing the package registers the Gymnasium environments:

* ``frictiongym/FrictionDamper-v0``: the paper's device (piezo stacks, voltage action) at 80 Hz;
* ``frictiongym/FrictionDamperIdeal-v0``: the ideal actuator (normal force action);
* ``frictiongym/FrictionDamperRandom-v0``: frequency 30-120 Hz, amplitude and mu drawn per episode.

Each has a native vector env (``gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")``). Every experiment is a
:class:`~frictiongym.envs.scenario.Scenario`.

The repository root is this package's folder: ``cli/``, ``envs/`` (with ``envs/core/``),
``agents/``, ``eval/`` and ``train/`` are its subpackages, and imports between them are
relative (``docs/architecture.md`` has the map).
"""

from __future__ import annotations

from typing import Any

from .envs.registration import ENV_IDS, register_envs

__version__ = "0.3.0.dev0"

register_envs()


def __getattr__(name: str) -> Any:
    # Scenario is imported on first use: it pulls in numba, and ``import frictiongym`` (e.g.
    # rl-zoo3's --gym-packages) only needs the registration
    if name == "Scenario":
        from .envs.scenario import Scenario

        return Scenario
    raise AttributeError(f"module 'frictiongym' has no attribute {name!r}")


__all__ = ["ENV_IDS", "Scenario", "__version__"]
