"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import ast
from pathlib import Path
from typing import Any

#: lower-case YAML literals accepted as values besides Python's (``obs_frequency=true``)
YAML_LITERALS: dict[str, Any] = {"true": True, "false": False, "null": None}


def parse_key_values(items: list[str] | None, flag: str = "--env-kwargs") -> dict[str, Any]:
    """Parse ``key=value`` pairs (values as Python literals or YAML's true/false/null, else strings), rl-zoo style.

    Raises ``ValueError`` with a one-line message naming the malformed item."""
    result: dict[str, Any] = {}
    for item in items or []:
        key, sep, raw = item.partition("=")
        if not sep or not key.strip() or not key.strip().isidentifier():
            raise ValueError(f"{flag} expects key=value pairs with an identifier as key, got {item!r}")
        try:
            value: Any = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            # YAML spellings, as in the scenario and hyperparameter files
            value = YAML_LITERALS.get(raw.strip().lower(), raw)
        result[key.strip()] = value
    return result


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """The scenario flags every simulation-based subcommand accepts."""
    parser.add_argument(
        "--preset", choices=("paper", "ideal"), default="paper", help="parameter preset (default: paper)"
    )
    parser.add_argument("--frequency", type=float, default=None, help="excitation frequency in Hz (default: 80)")
    parser.add_argument("--amplitude", type=float, default=None, help="excitation amplitude F in N (default: preset's)")
    parser.add_argument(
        "--friction-model", choices=("lugre", "coulomb"), default=None, help="friction law (default: lugre)"
    )
    parser.add_argument(
        "--param",
        nargs="*",
        default=None,
        metavar="KEY=VALUE",
        help="any DamperParams field, e.g. mu_c=0.4 preload=100",
    )


def scenario_overrides(args: argparse.Namespace) -> dict[str, Any]:
    kw = parse_key_values(getattr(args, "param", None), "--param")
    for name in ("frequency", "amplitude", "friction_model"):
        value = getattr(args, name, None)
        if value is not None:
            kw[name] = value
    return kw


def scenario_from_cli(env_id: str | None, env_kwargs: list[str] | None, scenario_file: str | None = None) -> Any:
    """The :class:`~frictiongym.envs.scenario.Scenario` of ``--env ID --env-kwargs K=V ...`` or of
    ``--scenario FILE`` (with ``--env-kwargs`` on top). Bad values: ``ValueError``, one line."""
    from frictiongym.envs.scenario import Scenario

    kwargs = parse_key_values(env_kwargs, "--env-kwargs")
    for reserved in ("env_id", "name", "scenario"):
        if reserved in kwargs:
            raise ValueError(f"--env-kwargs cannot set {reserved}")
    if scenario_file is not None:
        # the file's own errors name the file (Scenario.from_file); only what --env-kwargs adds
        # on top is blamed on --env-kwargs
        base = Scenario.from_file(scenario_file)
        if not kwargs:
            return base
        try:
            return base.replace(**kwargs)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"--env-kwargs (on top of --scenario {scenario_file}): {exc}") from None
    if env_id is None:
        raise ValueError("give --env ID or --scenario FILE")
    try:
        return Scenario.from_env_id(env_id, **kwargs)
    except TypeError as exc:  # a keyword of the wrong type: still the user's input
        raise ValueError(f"--env-kwargs: {exc}") from None


def figures_possible(command: str, wanted: bool = True) -> bool:
    """Whether figures can be drawn (matplotlib importable); if they were ``wanted`` but cannot
    be, says so in one line on stderr (the command then writes its tables only)."""
    if not wanted:
        return False
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        import sys

        print(
            f"frictiongym {command}: figures skipped: they need matplotlib, pip install 'frictiongym[plot]'",
            file=sys.stderr,
        )
        return False
    return True


def _home_relative(path: Path) -> str:
    home = str(Path.home())
    text = str(path)
    return "~" + text[len(home) :] if home not in ("", "/") and text.startswith(home + "/") else text


def add_cache_arguments(parser: argparse.ArgumentParser) -> None:
    """``--cache-dir`` and ``--no-cache``: the tuning cache of the baselines (best constants,
    tuned gains, schedules), by default the per-user folder that every run shares."""
    from frictiongym.agents.cache import CACHE_DIR_ENV, user_cache_dir

    parser.add_argument(
        "--cache-dir",
        type=Path,
        default=None,
        metavar="DIR",
        help=f"tuning cache of the baselines, shared by every run that names it (default: ${CACHE_DIR_ENV} if set, "
        f"else the per-user cache folder, here {_home_relative(user_cache_dir())})",
    )
    parser.add_argument("--no-cache", action="store_true", help="do not read or write the tuning cache on disk")


def cache_dir_from_args(args: argparse.Namespace) -> Path | None:
    """The cache folder the options name (None with ``--no-cache``)."""
    from frictiongym.agents.cache import user_cache_dir

    if args.no_cache:
        return None
    return Path(args.cache_dir) if args.cache_dir is not None else user_cache_dir()


def cache_announcement(command: str, folder: Path | None, quiet: bool = False) -> str | None:
    """The line a command prints once, when it first uses the cache folder (None: say nothing)."""
    return None if folder is None or quiet else f"frictiongym {command}: tuning cache in {folder}"
