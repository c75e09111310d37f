"""frictiongym.agents: the baselines and the loader of trained models, behind SB3's ``predict``.

Build agents from specs with :func:`make_agent` (``"constant:0"``, ``"analytic"``,
``"best-constant"``, ``"switching"``, ``"modulated"``, ``"lyapunov"``, ``"clipped-optimal"``,
``"open-loop"``, ``"ppo:RUN"``, ``"sb3:RUN"``, ``"module:Name"``); see
:mod:`frictiongym.agents.registry`. Wrap your own controller (a callable, an object with
``predict``, an SB3 model) with :func:`as_agent` (:mod:`frictiongym.agents.adapters`). Names are
imported on first use, so ``import frictiongym.agents`` stays light.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "Agent": "base",
    "CommandAgent": "base",
    "ConstantAgent": "constant",
    "AnalyticOptimumAgent": "analytic",
    "BestConstantAgent": "best_constant",
    "find_best_constant": "best_constant",
    "SwitchingAgent": "switching",
    "ModulatedFrictionAgent": "modulated",
    "LyapunovAgent": "lyapunov",
    "ClippedOptimalAgent": "clipped_optimal",
    "OpenLoopAgent": "open_loop",
    "SB3Agent": "sb3_loader",
    "as_agent": "adapters",
    "TuningCache": "cache",
    "TuningSetup": "tuning",
    "make_agent": "registry",
    "parse_spec": "registry",
    "load_pretrained": "pretrained",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
