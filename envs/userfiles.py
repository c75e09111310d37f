"""One safe reader for every file a user hands in (scenario, suite, study, hyperparameter files).

Each file is read the same way, before anything walks or prints its content:

* at most :data:`MAX_FILE_BYTES` (1 MiB); a larger file is refused, naming it and its size;
* decoded as UTF-8; a file that is not (a binary file, an ``.npz``) is refused, naming it and
  the line of the first bad byte;
* parsed as JSON (``.json``) or YAML (anything else); a parse error names the file and the line;
* YAML anchors and aliases are allowed (the packaged hyperparameter files use anchors and merge
  keys), but the document's size *with aliases expanded* is bounded before it is constructed:
  at most :data:`MAX_YAML_NODES` nodes and :data:`MAX_YAML_DEPTH` levels. A 700-byte "billion
  laughs" file is refused in microseconds instead of expanding into gigabytes.

:func:`short` cuts a value to :data:`MAX_MESSAGE_VALUE` characters for an error message, so no
message repeats a huge value. Nothing here executes code: YAML is read with ``SafeLoader`` (or
a subclass of it the caller gives) and JSON with :mod:`json`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

#: Largest user file read (bytes).
MAX_FILE_BYTES = 1 << 20
#: Most YAML nodes a document may hold with its aliases expanded.
MAX_YAML_NODES = 100_000
#: Deepest nesting of a YAML document (aliases expanded).
MAX_YAML_DEPTH = 32
#: Longest value (characters) an error message repeats.
MAX_MESSAGE_VALUE = 200


def short(value: Any, limit: int = MAX_MESSAGE_VALUE) -> str:
    """``repr(value)`` cut to ``limit`` characters (with the full length said) for a message."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text)} characters)"


def read_user_bytes(path: str | Path, what: str, max_bytes: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a user file of at most ``max_bytes``; errors name ``what`` and the file."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{what} {str(p)!r} does not exist")
    size = p.stat().st_size
    if size > max_bytes:
        raise ValueError(f"{what} {str(p)!r} is {size} bytes; at most {max_bytes} are read")
    with open(p, "rb") as fh:
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:  # grew while read
        raise ValueError(f"{what} {str(p)!r} is over {max_bytes} bytes; at most {max_bytes} are read")
    return data


def decode_user_text(data: bytes, path: str | Path, what: str) -> str:
    """``data`` decoded as UTF-8 (a BOM dropped); an error names the file and the line."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ValueError(
            f"{what} {str(path)!r}, line {line}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
            f"{exc.start}); is it a binary file?"
        ) from None


def read_user_text(path: str | Path, what: str, max_bytes: int = MAX_FILE_BYTES) -> str:
    """A user text file (UTF-8, at most ``max_bytes``); errors name ``what`` and the file."""
    return decode_user_text(read_user_bytes(path, what, max_bytes), path, what)


def _check_expansion(node: Any, where: str) -> None:
    """Refuse a composed YAML node graph whose alias-expanded size or depth is over the bounds.

    Aliases share nodes in the graph, so the expanded size is computed once per distinct node
    (memoized): linear in the file, however large the expansion."""
    import yaml

    sizes: dict[int, tuple[int, int]] = {}
    active: set[int] = set()

    def visit(n: Any) -> tuple[int, int]:
        key = id(n)
        if key in sizes:
            return sizes[key]
        if key in active:
            raise ValueError(f"{where}: a YAML alias refers to its own anchor (a recursive document)")
        active.add(key)
        count, depth = 1, 1
        if isinstance(n, yaml.SequenceNode):
            children = list(n.value)
        elif isinstance(n, yaml.MappingNode):
            children = [c for pair in n.value for c in pair]
        else:
            children = []
        for child in children:
            c, d = visit(child)
            count += c
            depth = max(depth, d + 1)
            if count > MAX_YAML_NODES:
                raise ValueError(
                    f"{where}: the YAML document expands (aliases included) to over {MAX_YAML_NODES} nodes; "
                    "is it an alias bomb?"
                )
            if depth > MAX_YAML_DEPTH:
                raise ValueError(f"{where}: the YAML document nests deeper than {MAX_YAML_DEPTH} levels")
        active.discard(key)
        sizes[key] = (count, depth)
        return count, depth

    visit(node)


def parse_yaml_text(text: str, where: str, loader: Any = None) -> Any:
    """The YAML document ``text`` (``where`` names it in errors: the file), its expansion
    bounded before it is constructed. ``loader``: a ``yaml.SafeLoader`` subclass (the default)."""
    import yaml

    cls = loader or yaml.SafeLoader
    if not issubclass(cls, yaml.SafeLoader):
        raise TypeError("loader must be yaml.SafeLoader or a subclass of it (nothing read as data runs code)")
    ldr = cls(text)
    try:
        try:
            node = ldr.get_single_node()
        except RecursionError:
            raise ValueError(f"{where}: the YAML document nests deeper than {MAX_YAML_DEPTH} levels") from None
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            line = f", line {mark.line + 1}" if mark is not None else ""
            problem = " ".join(str(p) for p in (exc.context, exc.problem) if p)
            raise ValueError(f"{where}{line}: not valid YAML: {short(problem)}") from None
        except yaml.YAMLError as exc:
            raise ValueError(f"{where}: not valid YAML: {short(str(exc).splitlines()[0])}") from None
        if node is None:
            return None
        _check_expansion(node, where)
        try:
            return ldr.construct_document(node)
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            line = f", line {mark.line + 1}" if mark is not None else ""
            raise ValueError(f"{where}{line}: not valid YAML: {short(str(exc.problem))}") from None
        except RecursionError:
            raise ValueError(f"{where}: the YAML document nests deeper than {MAX_YAML_DEPTH} levels") from None
    finally:
        ldr.dispose()


def parse_json_text(text: str, where: str) -> Any:
    """The JSON document ``text``; a parse error names ``where`` and the line."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{where}, line {exc.lineno}: not valid JSON: {exc.msg}") from None
    except RecursionError:
        raise ValueError(f"{where}: the JSON document nests too deeply") from None


def load_user_data(path: str | Path, what: str, loader: Any = None) -> Any:
    """A user YAML (or ``.json``) file's content, read safely (see the module docstring)."""
    p = Path(path)
    text = read_user_text(p, what)
    where = f"{what} {str(p)!r}"
    if p.suffix.lower() == ".json":
        return parse_json_text(text, where)
    return parse_yaml_text(text, where, loader)


def load_mapping_file(path: str | Path, what: str) -> dict[str, Any]:
    """A YAML or JSON file's top-level mapping, read safely; errors name the file."""
    data = load_user_data(path, what)
    if not isinstance(data, dict):
        raise ValueError(f"{what} {str(Path(path))!r} must hold a mapping at the top level, got {type(data).__name__}")
    return data


__all__ = [
    "MAX_FILE_BYTES",
    "MAX_MESSAGE_VALUE",
    "MAX_YAML_DEPTH",
    "MAX_YAML_NODES",
    "decode_user_text",
    "load_mapping_file",
    "load_user_data",
    "parse_json_text",
    "parse_yaml_text",
    "read_user_bytes",
    "read_user_text",
    "short",
]
