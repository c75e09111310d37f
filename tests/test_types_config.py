"""The mypy configuration keeps types on everywhere (issue 23, item 4): no module has its errors
switched off, and the simulator core is checked with every flag of ``mypy --strict``.

``make types`` runs mypy itself; these tests keep the configuration from being loosened."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

tomllib = pytest.importorskip("tomllib")  # Python 3.11+

ROOT = Path(__file__).resolve().parents[1]
CORE = "frictiongym.envs.core.*"

#: What ``--strict`` switches on (mypy 1.x-2.x), as (option, value); used when mypy's own list
#: cannot be read
STRICT_FALLBACK = [
    ("disallow_any_generics", True),
    ("disallow_subclassing_any", True),
    ("disallow_untyped_calls", True),
    ("disallow_untyped_defs", True),
    ("disallow_incomplete_defs", True),
    ("check_untyped_defs", True),
    ("disallow_untyped_decorators", True),
    ("warn_redundant_casts", True),
    ("warn_unused_ignores", True),
    ("warn_return_any", True),
    ("implicit_reexport", False),
    ("strict_equality", True),
    ("extra_checks", True),
]


def _mypy_config() -> dict[str, Any]:
    with open(ROOT / "pyproject.toml", "rb") as fh:
        config: dict[str, Any] = tomllib.load(fh)["tool"]["mypy"]
    return config


def _options(section: dict[str, Any]) -> dict[str, Any]:
    """A config section as mypy's options: ``no_x = true`` is ``x = False``."""
    out = {}
    for key, value in section.items():
        if key.startswith("no_") and isinstance(value, bool):
            out[key[3:]] = not value
        else:
            out[key] = value
    return out


def _strict_flags() -> list[tuple[str, Any]]:
    try:
        from mypy.main import define_options

        flags = list(define_options()[2])
    except Exception:  # another mypy's internals, or no mypy: the list of mypy 2.x
        return STRICT_FALLBACK
    return flags or STRICT_FALLBACK


def test_no_module_has_its_errors_switched_off() -> None:
    config = _mypy_config()
    assert "ignore_errors" not in config
    for override in config.get("overrides", []):
        assert not override.get("ignore_errors", False), override["module"]
        assert "ignore_errors" not in override and "disable_error_code" not in override, override["module"]


def test_the_core_is_checked_with_every_strict_flag() -> None:
    config = _mypy_config()
    (core,) = [o for o in config.get("overrides", []) if CORE in o["module"]]
    assert "frictiongym.envs.core" in core["module"]  # the package's own __init__ too
    options = _options(core)
    glob = _options(config)
    for name, value in _strict_flags():
        # a global-only option (warn_redundant_casts) must be set globally; the others in the override
        where = options if name in options else glob
        assert where.get(name) == value, f"{name} = {value} missing for {CORE}"
    # a later override matching the core could loosen it again
    for override in config["overrides"]:
        if override is not core:
            modules = override["module"] if isinstance(override["module"], list) else [override["module"]]
            assert not any(_covers_core(m) for m in modules), modules


def _covers_core(pattern: str) -> bool:
    """Whether mypy's module ``pattern`` (``a.b`` or ``a.b.*``) matches a module of the core."""
    core = "frictiongym.envs.core"
    if pattern.endswith(".*"):
        base = pattern[:-2]
        return core.startswith(base + ".") or core == base or base.startswith(core + ".")
    return pattern == core or pattern.startswith(core + ".")
