"""MkDocs hook: the CLI reference page, generated from the argparse parsers of ``frictiongym``.

A page that contains the marker ``<!-- frictiongym-cli-reference -->`` gets it replaced by the
``--help`` text of ``frictiongym`` and of every subcommand, so the page cannot drift from the
code. The help is formatted at a fixed width (``COLUMNS=88``) so the build does not depend on
the terminal it runs in.
"""

from __future__ import annotations

import argparse
import os
from typing import Any

MARKER = "<!-- frictiongym-cli-reference -->"
WIDTH = "88"


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:  # argparse has no public accessor for the subparsers
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def cli_reference() -> str:
    """The Markdown of the reference: one section per subcommand, its help in a code block."""
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH
    try:
        from frictiongym.cli import build_parser

        parser = build_parser()
        parts = ["## `frictiongym`\n", f"```text\n{parser.format_help().rstrip()}\n```\n"]
        for name, sub in _subcommands(parser).items():
            parts.append(f"## `frictiongym {name}`\n")
            parts.append(f"```text\n{sub.format_help().rstrip()}\n```\n")
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old
    return "\n".join(parts)


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    if MARKER not in markdown:
        return markdown
    return markdown.replace(MARKER, cli_reference())
