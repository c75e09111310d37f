"""MkDocs hook: the Sphinx roles of the docstrings as links.

The docstrings cross-reference with Sphinx roles (``:class:`~frictiongym.envs.scenario.Scenario```),
which Markdown renders as the role's name before a code span. This hook turns each into the
code span alone and, for a fully qualified name, into an optional mkdocs-autorefs reference:
a link where the API reference documents that object, plain code where it does not (no
warning). A leading ``~`` shows the last component only, as in Sphinx.
"""

from __future__ import annotations

import html
import re
from typing import Any

ROLE = re.compile(r":(?:py:)?(?:mod|class|func|meth|data|attr|exc|obj|const):<code>(?P<target>[^<]+)</code>")


def _replace(match: re.Match[str]) -> str:
    target = html.unescape(match["target"]).strip()
    short = target.startswith("~")
    target = target.lstrip("~")
    shown = html.escape(target.rsplit(".", 1)[-1] if short else target)
    if target.startswith("frictiongym."):
        return f'<autoref identifier="{html.escape(target)}" optional><code>{shown}</code></autoref>'
    return f"<code>{shown}</code>"


def on_page_content(html_text: str, page: Any, config: Any, files: Any) -> str:
    return ROLE.sub(_replace, html_text)
