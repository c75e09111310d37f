"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import ast
from pathlib import Path
from typing import Any

#: lower-case YAML literals accepted as values besides Python's (``obs_frequency=true``)
YAML_LITERALS: dict[str, Any] = {"true": True, "false": False, "null": None}


def parse_key_values(items: list[str] | None, flag: str = "--env-kwargs", nested: bool = False) -> dict[str, Any]:
    """Parse ``key=value`` pairs (values as Python literals or YAML's true/false/null, else strings), rl-zoo style.

    With ``nested``, a dotted key sets an entry of a mapping: ``params.frequency=100`` is
    ``{"params": {"frequency": 100}}`` (the scenario's one spelling of a DamperParams field).
    Raises ``ValueError`` with a one-line message naming the malformed item."""
    result: dict[str, Any] = {}
    for item in items or []:
        key, sep, raw = item.partition("=")
        key = key.strip()
        parts = key.split(".") if nested else [key]
        if not sep or not all(part.isidentifier() for part in parts) or len(parts) > 2:
            what = "an identifier (or params.FIELD)" if nested else "an identifier"
            raise ValueError(f"{flag} expects key=value pairs with {what} as key, got {item!r}")
        try:
            value: Any = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            # YAML spellings, as in the scenario and hyperparameter files
            value = YAML_LITERALS.get(raw.strip().lower(), raw)
        if len(parts) == 1 and not (nested and isinstance(value, dict) and isinstance(result.get(key), dict)):
            result[key] = value
            continue
        # a dotted key, or a whole mapping after dotted keys: merged, a field never given twice
        outer, entries = (parts[0], {parts[1]: value}) if len(parts) == 2 else (key, value)
        inner = result.setdefault(outer, {})
        if not isinstance(inner, dict):
            raise ValueError(f"{flag}: {outer} given both as a value and as {key}")
        twice = sorted(k for k in entries if k in inner)
        if twice:
            raise ValueError(f"{flag}: {outer}.{twice[0]} given twice")
        inner.update(entries)
    return result


#: The env id of ``train`` and ``optimum`` without ``--env``.
DEFAULT_ENV_ID = "frictiongym/FrictionDamperIdeal-v0"

#: The one definition (metavar, nargs, default) of each flag that several commands take; each
#: command words its help for what the flag means there (:func:`add_flag`).
SHARED_FLAGS: dict[str, dict[str, Any]] = {
    "--env": {"default": DEFAULT_ENV_ID, "metavar": "ID"},
    "--env-kwargs": {"nargs": "*", "default": None, "metavar": "KEY=VALUE"},
    "--scenario": {"default": None, "metavar": "FILE"},
    "--n-envs": {"default": None},
    "--timesteps": {"default": None},
    "--seed": {"default": 0},  # read by train.seed_value / non_negative_int: one-line errors
    "--hyperparams": {"default": None, "metavar": "FILE.yml"},
    "--frame-stack": {"default": None, "metavar": "N"},
    "--device": {"default": "cpu", "help": "torch device: cpu or auto (default: cpu)"},
    "--out": {"default": "runs", "metavar": "DIR"},
    "--name": {"default": None},
    "--quiet": {"action": "store_true"},
}


def add_flag(parser: argparse.ArgumentParser | Any, flag: str, help: str | None = None, **overrides: Any) -> None:
    """``flag`` of :data:`SHARED_FLAGS` on ``parser`` (or an argument group), with this command's
    ``help`` (default: the shared one) and ``overrides`` of its definition."""
    spec = {**SHARED_FLAGS[flag], **overrides}
    if help is not None:
        spec["help"] = help
    parser.add_argument(flag, **spec)


def add_env_arguments(
    parser: argparse.ArgumentParser, env_help: str, env_kwargs_help: str, scenario_help: str, many: bool = False
) -> None:
    """``--env ID``, ``--env-kwargs KEY=VALUE ...`` and ``--scenario FILE``, the flags that
    :func:`scenario_from_cli` reads; ``many``: several env ids or files, no default env (``eval``)."""
    several: dict[str, Any] = {"nargs": "+", "default": None} if many else {}
    add_flag(parser, "--env", env_help, **several)
    add_flag(parser, "--env-kwargs", env_kwargs_help)
    add_flag(parser, "--scenario", scenario_help, **several)


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """The scenario flags of ``simulate``: a preset or a scenario file, and the physics flags,
    DamperParams fields that :func:`scenario_from_flags` puts in the scenario's ``params``."""
    parser.add_argument("--preset", choices=("paper", "ideal"), default=None, help="parameter preset (default: paper)")
    parser.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="a scenario file (YAML/JSON, Scenario.to_dict form) instead of --preset; the physics flags apply on top",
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


def physics_flags(args: argparse.Namespace) -> dict[str, Any]:
    """The DamperParams fields the physics flags set (``--param``, ``--frequency``, ``--amplitude``,
    ``--friction-model``): the scenario's ``params``, in SI units. A field given both ways with
    different values is a ``ValueError``."""
    kw = parse_key_values(getattr(args, "param", None), "--param")
    for name in ("frequency", "amplitude", "friction_model"):
        value = getattr(args, name, None)
        if value is None:
            continue
        if name in kw and kw[name] != value:
            flag = "--" + name.replace("_", "-")
            raise ValueError(f"{flag} {value!r} and --param {name}={kw[name]!r} disagree; give one")
        kw[name] = value
    return kw


def param_flag(items: list[str] | None, flag: str = "--param") -> dict[str, Any]:
    """The DamperParams fields of ``--param KEY=VALUE ...`` (SI), their types checked as the
    scenario builder checks a scenario's ``params`` (:func:`~frictiongym.envs.scenario.check_params`)."""
    from ...envs.scenario import check_params

    try:
        return dict(check_params(parse_key_values(items, flag)))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{flag}: {exc}") from None


def preset_physics(preset: str, items: list[str] | None, flag: str = "--param") -> Any:
    """The DamperParams of ``preset`` with ``--param`` on top, built as a scenario's physics
    (:meth:`~frictiongym.envs.scenario.Scenario.params`), so the same flags mean the same physics
    in ``paper`` as in ``simulate``, ``eval`` and ``gym.make``."""
    from ...envs.scenario import Scenario

    params = param_flag(items, flag)
    try:
        return Scenario.from_kwargs(preset=preset, params=params).params
    except TypeError as exc:
        raise ValueError(f"{flag}: {exc}") from None


def scenario_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """Deprecated name of :func:`physics_flags`."""
    return physics_flags(args)


def scenario_from_flags(args: argparse.Namespace) -> Any:
    """The :class:`~frictiongym.envs.scenario.Scenario` of ``simulate``'s flags: ``--scenario FILE``
    or ``--preset``, the physics flags on top, through the one scenario builder
    (:func:`~frictiongym.envs.scenario.scenario_from_kwargs`). Bad values: ``ValueError``, one line."""
    from ...envs.scenario import Scenario

    params = physics_flags(args)
    scenario_file = getattr(args, "scenario", None)
    if scenario_file is not None and getattr(args, "preset", None) is not None:
        raise ValueError("give --preset or --scenario, not both (the scenario file names its preset)")
    try:
        if scenario_file is not None:
            base = Scenario.from_file(scenario_file)
            return base.replace(params=params) if params else base
        return Scenario.from_kwargs(preset=args.preset or "paper", params=params)
    except TypeError as exc:  # a value of the wrong type: still the user's input
        raise ValueError(f"--param: {exc}") from None


def scenario_from_cli(
    env_id: str | None,
    env_kwargs: list[str] | None,
    scenario_file: str | None = None,
    params: dict[str, Any] | None = None,
) -> Any:
    """The :class:`~frictiongym.envs.scenario.Scenario` of ``--env ID --env-kwargs K=V ...`` or of
    ``--scenario FILE`` (with ``--env-kwargs`` on top), with ``params`` (DamperParams fields, SI,
    e.g. from ``eval --frequency``) merged into its ``params`` last. Every path goes through the
    one scenario builder. Bad values: ``ValueError``, one line."""
    from ...envs.scenario import Scenario

    kwargs = parse_key_values(env_kwargs, "--env-kwargs", nested=True)
    for reserved in ("env_id", "name", "scenario"):
        if reserved in kwargs:
            raise ValueError(f"--env-kwargs cannot set {reserved}")
    if scenario_file is not None:
        # the file's own errors name the file (Scenario.from_file); only what --env-kwargs adds
        # on top is blamed on --env-kwargs
        base = Scenario.from_file(scenario_file)
        try:
            base = base.replace(**kwargs) if kwargs else base
        except (TypeError, ValueError) as exc:
            raise ValueError(f"--env-kwargs (on top of --scenario {scenario_file}): {exc}") from None
    elif env_id is None:
        raise ValueError("give --env ID or --scenario FILE")
    else:
        try:
            base = Scenario.from_env_id(env_id, **kwargs)
        except TypeError as exc:  # a keyword of the wrong type: still the user's input
            raise ValueError(f"--env-kwargs: {exc}") from None
    try:
        return base.replace(params=params) if params else base
    except TypeError as exc:
        raise ValueError(str(exc)) from None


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
    from ...agents.cache import CACHE_DIR_ENV, user_cache_dir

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
    from ...agents.cache import user_cache_dir

    if args.no_cache:
        return None
    return Path(args.cache_dir) if args.cache_dir is not None else user_cache_dir()


def cache_announcement(command: str, folder: Path | None, quiet: bool = False) -> str | None:
    """The line a command prints once, when it first uses the cache folder (None: say nothing)."""
    return None if folder is None or quiet else f"frictiongym {command}: tuning cache in {folder}"
