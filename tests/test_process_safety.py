"""Fork- and read-only-safety (issue 11.4): a forked child can step the parallel kernel after
its parent did, and a package whose every numba cache location is read-only imports and runs
uncached with one warning."""

from __future__ import annotations

import os
import subprocess
import sys

import numba
import numpy as np
import pytest

#: Step 128 copies (the parallel kernel) in the parent, then again in a forked child.
FORK = """
import os, sys
import numpy as np
import frictiongym
from frictiongym.envs.make import make_vec
from frictiongym.envs.scenario import Scenario
venv = make_vec(Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0"), 128)
venv.reset(seed=0)
venv.step(np.zeros((128, 1)))
pid = os.fork()
if pid == 0:
    venv.reset(seed=1)
    obs, r, *_ = venv.step(np.full((128, 1), 0.5))
    os._exit(0 if np.isfinite(r).all() else 3)
_, status = os.waitpid(pid, 0)
print("child", os.waitstatus_to_exitcode(status))
"""

#: Every cache location fails as on a read-only file system, before the package is imported.
READ_ONLY = """
import warnings
from numba.core import caching

def read_only(self):
    raise PermissionError(13, "Read-only file system")

caching._CacheLocator.ensure_cache_path = read_only
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import numpy as np
    import frictiongym
    from frictiongym.envs.core.kernel import advance, new_state
    from frictiongym.envs.core.layout import N_OUT
    from frictiongym.envs.core.params import paper_params
    p = paper_params().to_array()
    s = new_state(p)
    out = np.zeros(N_OUT)
    advance(p, s, 100.0, 50, out)
ours = [str(w.message) for w in caught if "no writable numba cache" in str(w.message)]
print(len(ours), s.tobytes().hex())
"""


def _run(code: str, **env: str) -> subprocess.CompletedProcess[str]:
    full = {**os.environ, **env}
    full.pop("NUMBA_THREADING_LAYER", None)
    return subprocess.run([sys.executable, "-c", code], env=full, capture_output=True, text=True, timeout=600)


@pytest.mark.slow
@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_a_forked_child_steps_the_parallel_kernel() -> None:
    proc = _run(FORK)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip().splitlines()[-1] == "child 0", proc.stdout + proc.stderr[-2000:]


def test_the_default_threading_layer_is_fork_safe() -> None:
    import frictiongym.envs.core  # noqa: F401
    from frictiongym.envs.core.numba_cache import DEFAULT_THREADING_LAYER

    if not os.environ.get("NUMBA_THREADING_LAYER"):
        assert numba.config.THREADING_LAYER == DEFAULT_THREADING_LAYER == "forksafe"


@pytest.mark.slow
def test_read_only_cache_locations_run_uncached_with_one_warning(tmp_path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    proc = subprocess.run([sys.executable, "-c", READ_ONLY], env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    count, bits = proc.stdout.split()
    assert count == "1"
    # the same bits as a cached run in this process
    from frictiongym.envs.core.kernel import advance, new_state
    from frictiongym.envs.core.layout import N_OUT
    from frictiongym.envs.core.params import paper_params

    p = paper_params().to_array()
    s = new_state(p)
    advance(p, s, 100.0, 50, np.zeros(N_OUT))
    assert bits == s.tobytes().hex()
