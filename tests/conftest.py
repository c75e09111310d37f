"""Shared test setup and fixtures.

* The commands' tuning cache lives in a folder of this test session, not in the user's cache
  folder (``frictiongym eval`` and ``compare`` keep it per user by default).
* ``ideal_id`` / ``paper_id``: the registered ids of the two presets at 80 Hz.
* ``tiny_eval_flags``: the smallest ``frictiongym eval`` protocol a test can run (one seed, two
  episodes of 0.15 s measured after 0.05 s, quick references, no progress bar).
"""

from __future__ import annotations

import os
import shutil
import tempfile

import pytest

_SESSION_CACHE: str | None = None


def pytest_configure(config: pytest.Config) -> None:
    global _SESSION_CACHE
    if not os.environ.get("FRICTIONGYM_CACHE_DIR"):
        _SESSION_CACHE = tempfile.mkdtemp(prefix="frictiongym-test-cache-")
        os.environ["FRICTIONGYM_CACHE_DIR"] = _SESSION_CACHE


@pytest.fixture
def ideal_id() -> str:
    return "frictiongym/FrictionDamperIdeal-v0"


@pytest.fixture
def paper_id() -> str:
    return "frictiongym/FrictionDamper-v0"


@pytest.fixture
def tiny_eval_flags() -> list[str]:
    return [
        "--seeds", "0", "--episodes", "2", "--episode-duration", "0.15", "--transient", "0.05",
        "--quick", "--no-progress",
    ]  # fmt: skip


def pytest_unconfigure(config: pytest.Config) -> None:
    if _SESSION_CACHE is not None:
        shutil.rmtree(_SESSION_CACHE, ignore_errors=True)
