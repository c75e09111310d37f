"""The shipped table of best known programmes: one entry per scenario of the packaged suites.

``agents/data/best_known.json`` holds, for every single-tone scenario of the
``nominal`` and ``frequency`` suites, the full :class:`~frictiongym.agents.optimum.BestKnownResult`
of :func:`~frictiongym.agents.optimum.find_best_known` with the default settings, with the
proved bound (:func:`~frictiongym.envs.core.certificates.certified_bound`), the gap and the
wall time of the search, written by ``python benchmarks/best_known_table.py`` (the file
records that command and its commit). :func:`shipped_best_known` returns an entry when the
scenario's physics (:meth:`~frictiongym.envs.scenario.Scenario.physics_dict`) and the search
settings match exactly, so an evaluation of a suite scenario does not repeat a search of about
a minute; any other scenario or setting is searched (and cached) as before.
``tests/test_best_known_table.py`` re-scores the shipped programmes on the current kernel.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path
from typing import Any

from ..envs.scenario import Scenario

#: Where the table lies in the package.
TABLE_PATH = Path(__file__).resolve().parent / "data" / "best_known.json"


@lru_cache(maxsize=1)
def _load(path: str) -> tuple[dict[str, Any], ...]:
    p = Path(path)
    if not p.exists():
        return ()
    data = json.loads(p.read_text(encoding="utf-8"))
    return tuple(data.get("entries", []))


def shipped_entries(path: Path | None = None) -> list[dict[str, Any]]:
    """Every entry of the shipped table (``[]`` when there is none)."""
    return list(_load(str(path or TABLE_PATH)))


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, default=repr)


def shipped_best_known(
    scenario: Scenario, settings_key: dict[str, Any], path: Path | None = None
) -> dict[str, Any] | None:
    """The shipped result (``BestKnownResult`` fields) for ``scenario`` searched with
    ``settings_key`` (settings, seed, start; the code fingerprint is not compared: the entry
    records the commit it was computed at), or ``None``."""
    physics = _canonical(scenario.physics_dict())
    key = _canonical({k: v for k, v in settings_key.items() if k != "fingerprint"})
    for entry in _load(str(path or TABLE_PATH)):
        if _canonical(entry["physics"]) == physics and _canonical(entry["settings_key"]) == key:
            return dict(entry["result"])
    return None


__all__ = ["TABLE_PATH", "shipped_best_known", "shipped_entries"]
