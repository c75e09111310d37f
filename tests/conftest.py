"""Shared test setup: the commands' tuning cache lives in a folder of this test session, not in
the user's cache folder (``frictiongym eval`` and ``compare`` keep it per user by default)."""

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


def pytest_unconfigure(config: pytest.Config) -> None:
    if _SESSION_CACHE is not None:
        shutil.rmtree(_SESSION_CACHE, ignore_errors=True)
