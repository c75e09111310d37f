"""The simulator core: parameters, jitted kernel, analytic model (Section 3.3)."""

from .numba_cache import allow_uncached, fork_safe_threading, guard_numba_cache, stamp_with_jitted_siblings

# before any kernel is defined or compiled: a corrupted cache file recompiles instead of
# crashing, a read-only install runs uncached, and forked children can step the parallel kernel
guard_numba_cache()
stamp_with_jitted_siblings()
allow_uncached()
fork_safe_threading()

from .params import DamperParams, ideal_params, make_params, paper_params  # noqa: E402

__all__ = ["DamperParams", "ideal_params", "make_params", "paper_params"]
