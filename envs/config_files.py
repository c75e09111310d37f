"""The one loader of frictiongym's four YAML (or JSON) file kinds, with a schema per kind.

=================  ======================================  ==============================
kind               read by                                 schema
=================  ======================================  ==============================
training config    ``TrainConfig.from_yaml`` (run folders)  :data:`TRAIN_CONFIG`
suite file         ``eval.suites.load_suite``               :data:`SUITE_FILE`
study file         ``train.sweep.load_study``               :data:`STUDY_FILE`
scenario file      ``Scenario.from_file``                   :data:`SCENARIO_FILE` (its keys
                                                            given by the reader)
=================  ======================================  ==============================

:func:`load_config` reads a file through the safe reader (:mod:`.userfiles`: size bound, UTF-8,
``SafeLoader``, alias expansion bounded), then checks its top-level mapping against the kind's
:class:`Schema` (allowed keys, the type of each value). Every error is a ``ValueError`` that
names the file, the line and the key::

    suite file 'my.yml', line 4, key 'version': must be an integer, got 'two'
    study file 'study.yml', line 7, key 'seeds': unknown key; the keys are name, scenarios, ...
    scenario file 'sc.yml', line 3: not valid YAML in key 'params': ...

The returned :class:`ConfigFile` keeps the line of every key and list entry
(:meth:`ConfigFile.where`), so a reader's own later checks name the line too. A mapping built
in code (no file) is checked by :func:`check_config` with the same messages, less the line.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from .userfiles import parse_json_text, parse_yaml_text, read_user_text, short

#: A key's admissible types (``None`` in the tuple: the key may be null).
Types = tuple[type | None, ...]
#: Any value: the reader checks it.
ANY: Types = (object,)
_NAMES = {str: "a string", int: "an integer", float: "a number", bool: "true or false", list: "a list"}
_NAMES.update({dict: "a mapping", type(None): "null"})


@dataclass(frozen=True)
class Schema:
    """The top-level keys of one file kind and the type of each value."""

    kind: str  # "suite file": how errors name the file
    keys: Mapping[str, Types]
    #: an empty file reads as an empty mapping (else: an error)
    allow_empty: bool = False

    def with_keys(self, names: tuple[str, ...] | list[str], known: Mapping[str, Types] | None = None) -> Schema:
        """This kind with the keys ``names`` (typed by ``known`` where listed there, else :data:`ANY`)."""
        types = dict(known if known is not None else self.keys)
        return replace(self, keys={n: types.get(n, ANY) for n in names})


_INT: Types = (int,)
_STR: Types = (str,)
_DICT: Types = (dict,)
_LIST: Types = (list,)

#: ``config.yaml`` of a run folder (:class:`frictiongym.train.config.TrainConfig`; ``env_id`` and
#: ``env_kwargs`` are the 0.1.0 spelling of the scenario).
TRAIN_CONFIG = Schema(
    "training config",
    {
        "algo": _STR,
        "scenario": _DICT,
        "n_envs": _INT,
        "total_timesteps": _INT,
        "seed": _INT,
        "device": _STR,
        "policy": _STR,
        "hyperparams": _DICT,
        "normalize": (dict, None),
        "frame_stack": _INT,
        "eval_freq": _INT,
        "eval_episodes": _INT,
        "eval_seed": _INT,
        "checkpoint_freq": _INT,
        "torch_threads": _INT,
        "numba_threads": _INT,
        "hyperparams_source": _STR,
        "versions": _DICT,
        "env_id": _STR,
        "env_kwargs": (dict, None),
    },
)
#: A scenario suite (:mod:`frictiongym.eval.suites`).
SUITE_FILE = Schema(
    "suite file",
    {
        "name": _STR,
        "version": _INT,
        "description": (str, None),
        "scenarios": (list, None),
        "sweeps": (list, None),
        "draws": (list, None),
        "train": (list, str, None),
        "hyperparams": (dict, None),
    },
)
#: A sweep study (:mod:`frictiongym.train.sweep`).
STUDY_FILE = Schema(
    "study file",
    {
        "name": (str, None),
        "scenarios": ANY,  # a list of env ids or Scenario dicts (the reader says what is wrong)
        "suite": _STR,
        "entries": (list, None),  # benchmark entries (train.sweep.Entry), instead of scenarios or suite
        "algos": (list, str),
        "seeds": (list, int),
        "timesteps": (int, float, dict, None),  # frames per trial, or per algorithm {ppo: 500000, sac: 100000}
        "n_envs": (int, float, None),
        "eval_freq": (int, float, dict, None),  # frames between held-out evaluations, or per algorithm
        "eval_episodes": (int, float, None),
        "hyperparams": (str, dict, None),
        "grid": (dict, None),
        "search": (dict, None),
        "evaluate": (dict, bool, None),
        "frames_per_s": (dict, None),  # per-algorithm training rate of one trial, for --dry-run's estimate
    },
    allow_empty=True,
)
#: A scenario file (:meth:`frictiongym.envs.scenario.Scenario.from_file`): the reader gives the
#: keys (:meth:`Schema.with_keys` with the scenario's keywords); these are the typed ones.
SCENARIO_FILE = Schema(
    "scenario file",
    {"env_id": _STR, "name": (str, None), "preset": _STR, "params": (dict, None)},
)
#: Every kind, by name.
SCHEMAS = {s.kind: s for s in (TRAIN_CONFIG, SUITE_FILE, STUDY_FILE, SCENARIO_FILE)}


@dataclass
class ConfigFile:
    """A checked file: its mapping and the line (1-based) of each key path."""

    path: Path
    schema: Schema
    data: dict[str, Any]
    #: ``("scenarios", 2, "params")`` -> line of that entry (empty for JSON that YAML cannot read)
    lines: dict[tuple[Any, ...], int] = field(default_factory=dict)

    def line(self, *keys: Any) -> int | None:
        """The line of the deepest listed prefix of ``keys`` (None if unknown)."""
        for n in range(len(keys), 0, -1):
            if keys[:n] in self.lines:
                return self.lines[keys[:n]]
        return None

    def where(self, *keys: Any) -> str:
        """``<kind> '<path>', line N, key 'a.b[2]'`` for an error message."""
        return _where(self.schema.kind, str(self.path), self.line(*keys), _key_text(keys))


def _key_text(keys: tuple[Any, ...]) -> str:
    text = ""
    for k in keys:
        text += f"[{k}]" if isinstance(k, int) else (f".{k}" if text else str(k))
    return text


def _where(kind: str, source: str, line: int | None, key: str | None) -> str:
    parts = [f"{kind} {source!r}" if source != "<dict>" else kind]
    if line is not None:
        parts.append(f"line {line}")
    if key:
        parts.append(f"key {key!r}")
    return ", ".join(parts)


def _type_names(types: Types) -> str:
    names = [_NAMES.get(t, getattr(t, "__name__", str(t))) if t is not None else "null" for t in types]
    return " or ".join(names)


def _fits(value: Any, types: Types) -> bool:
    if object in types:
        return True
    if value is None:
        return None in types
    if isinstance(value, bool):
        return bool in types
    if isinstance(value, int) and int not in types and float in types:
        return True
    return any(t is not None and isinstance(value, t) for t in types)


def _number_hint(value: Any, types: Types) -> str:
    """Why a number written ``1e6`` was refused: YAML 1.1 reads it as text (``1.0e+6`` is a number)."""
    if not (isinstance(value, str) and (int in types or float in types)):
        return ""
    try:
        float(value)
    except ValueError:
        return ""
    return f" (YAML reads {value} as text; a number needs a dot and a signed exponent, 1.0e+6, or digits, 1000000)"


def check_config(
    data: Any, schema: Schema, source: str = "<dict>", lines: Mapping[tuple[Any, ...], int] | None = None
) -> None:
    """Refuse ``data`` unless it is a mapping of ``schema``'s keys with values of their types;
    the ValueError names ``source``, the line (from ``lines``, where known) and the key."""
    lines = lines or {}
    if not isinstance(data, Mapping):
        raise ValueError(
            f"{_where(schema.kind, source, 1 if lines else None, None)}: must hold a mapping at the top level, "
            f"got {type(data).__name__}"
        )
    for key, value in data.items():
        where = _where(schema.kind, source, lines.get((key,)), str(key))
        if key not in schema.keys:
            raise ValueError(f"{where}: unknown key; the keys are {', '.join(schema.keys)}")
        types = schema.keys[key]
        if not _fits(value, types):
            raise ValueError(f"{where}: must be {_type_names(types)}, got {short(value)}{_number_hint(value, types)}")


def _line_map(node: Any, prefix: tuple[Any, ...], out: dict[tuple[Any, ...], int]) -> None:
    import yaml

    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            if isinstance(key_node, yaml.ScalarNode):
                path = (*prefix, key_node.value)
                out.setdefault(path, key_node.start_mark.line + 1)
                _line_map(value_node, path, out)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            out.setdefault((*prefix, i), item.start_mark.line + 1)
            _line_map(item, (*prefix, i), out)


def key_lines(text: str) -> dict[tuple[Any, ...], int]:
    """The line of every key path of a YAML (or JSON) document (empty if it cannot be composed;
    call after the document was read safely: composing does not expand aliases)."""
    import yaml

    out: dict[tuple[Any, ...], int] = {}
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except (yaml.YAMLError, RecursionError):
        return out
    _line_map(node, (), out)
    return out


_TOP_KEY = re.compile(r"^([^\s#:'\"-][^:#]*?)\s*:")
_JSON_KEY = re.compile(r'^\s*[{,]?\s*"([^"]+)"\s*:')
_LINE = re.compile(r", line (\d+)")


def _enclosing_key(text: str, line: int, json: bool) -> str | None:
    """The key whose block holds ``line`` (a malformed file's error names it): the last top-level
    key of a YAML file, the last key of a JSON file, at or before the line."""
    pattern = _JSON_KEY if json else _TOP_KEY
    key = None
    for row in text.splitlines()[:line]:
        m = pattern.match(row)
        if m:
            key = m.group(1).strip()
    return key


def _with_key(exc: ValueError, text: str, json: bool) -> ValueError:
    """A parse error (``<file>, line N: not valid YAML: ...``) with the key it lies in."""
    message = str(exc)
    m = _LINE.search(message)
    key = _enclosing_key(text, int(m.group(1)), json) if m else None
    if key is None:
        return exc
    head, _, rest = message.partition(": ")
    what, _, detail = rest.partition(": ")
    return ValueError(f"{head}: {what} in key {key!r}: {detail}")


def load_config(path: str | Path, schema: Schema) -> ConfigFile:
    """``path`` read safely and checked against ``schema`` (see the module docstring)."""
    p = Path(path)
    text = read_user_text(p, schema.kind)
    where = f"{schema.kind} {str(p)!r}"
    json = p.suffix.lower() == ".json"
    try:
        data = parse_json_text(text, where) if json else parse_yaml_text(text, where)
    except ValueError as exc:  # name the key whose block the bad line is in
        raise _with_key(exc, text, json) from None
    if data is None and schema.allow_empty:
        data = {}
    lines = key_lines(text)
    check_config(data, schema, str(p), lines)
    return ConfigFile(p, schema, dict(data), lines)


__all__ = [
    "ANY",
    "SCENARIO_FILE",
    "SCHEMAS",
    "STUDY_FILE",
    "SUITE_FILE",
    "TRAIN_CONFIG",
    "ConfigFile",
    "Schema",
    "check_config",
    "key_lines",
    "load_config",
]
