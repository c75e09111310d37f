"""The shipped best-known table still holds on the current kernel.

Every entry of ``agents/data/best_known.json`` (written by ``python benchmarks/best_known_table.py``)
is read back by :func:`frictiongym.agents.optimum.find_best_known` for its scenario, so a change of
the simulator that moved the physics would leave stale references behind. Each entry's per-phase
programmes are therefore re-scored here, from rest over the finder's own windows, and must give the
shipped per-phase scores; the table must also be what the finder returns for those scenarios, and
no figure in it may lie above its proved bound.
"""

from __future__ import annotations

import numpy as np
import pytest

from frictiongym.agents import optimum as opt
from frictiongym.agents.best_known_table import shipped_entries
from frictiongym.agents.cache import TuningCache
from frictiongym.envs.core.certificates import certified_bound
from frictiongym.envs.scenario import Scenario

ENTRIES = shipped_entries()


def test_the_table_covers_the_packaged_suites():
    assert len(ENTRIES) == 20
    assert {e["suite"] for e in ENTRIES} == {"nominal", "frequency"}


@pytest.mark.parametrize("entry", ENTRIES, ids=[f"{e['suite']}-{e['scenario']}" for e in ENTRIES])
def test_shipped_programmes_rescore_on_the_current_kernel(entry):
    sc = Scenario.from_kwargs(**entry["physics"])
    res = entry["result"]
    # the lookup: the finder with the default settings returns the shipped entry
    assert opt.find_best_known(sc, cache=TuningCache()).power == res["power"]
    lay = opt._layout(sc, opt.BestKnownSettings(**res["settings"]))
    assert (lay.mode, lay.bins, lay.settle_steps, lay.measure_steps) == (
        res["mode"],
        res["bins"],
        res["settle_steps"],
        res["measure_steps"],
    )
    ev = opt._Evaluator(lay)
    got = ev.run(np.array(res["tables"]), np.array(res["offsets"]), lay.settle_steps, lay.measure_steps).score
    assert np.allclose(got, res["power_offsets"], rtol=1e-9, atol=0.0)
    bound, name = certified_bound(sc.params)
    assert entry["bound_w"] == bound and entry["bound_name"] == name
    assert res["power"] <= bound and res["structured_power"] <= res["power"] and res["power_fixed"] <= res["power"]
