"""A griffe extension that turns the reST of the project's Sphinx-style docstrings into Markdown.

The docstrings follow SB3's style (``:param x:`` fields, parsed by mkdocstrings' ``docstring_style: sphinx``),
and their text uses two pieces of reST that Markdown does not know:

* roles, ``:class:`~sb3_olpomdp.options.OLPOMDPOptions``` -> ```OLPOMDPOptions``` (inline code; ``~`` keeps the
  last name, as Sphinx does);
* literal blocks, a paragraph ending in ``::`` followed by an indented block -> the paragraph ends in ``:`` and
  the block stays an indented (Markdown) code block.

Loaded by ``mkdocs.yml`` (``plugins.mkdocstrings.handlers.python.options.extensions``); it changes only what the
site shows, never the docstrings in the code.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

#: ``:role:`target``` or ``:domain:role:`target``` (``:py:class:``); the target may carry ``~`` or ``text <target>``
ROLE = re.compile(r":(?:[a-z]+:)?[a-z]+:`(~?)([^`<]*?)(?:\s*<([^`>]+)>)?`")
#: a line ending in ``::`` (reST's literal-block marker); a lone ``::`` line is dropped
LITERAL_MARKER = re.compile(r"(?m)^(.*?)(\s*)::[ \t]*$")


def _role(match: re.Match[str]) -> str:
    tilde, target, _explicit = match.group(1), match.group(2).strip(), match.group(3)
    shown = target.rsplit(".", 1)[-1] if tilde else target
    return f"`{shown}`"


def _literal_marker(match: re.Match[str]) -> str:
    text = match.group(1)
    if not text.strip():
        return ""
    return text + ("" if match.group(2) else ":")


def to_markdown(text: str) -> str:
    """``text`` with reST roles as inline code and ``::`` literal-block markers as ``:``."""
    return LITERAL_MARKER.sub(_literal_marker, ROLE.sub(_role, text))


class SphinxTextToMarkdown(griffe.Extension):
    """Rewrite each docstring's reST roles and literal-block markers as it is loaded."""

    def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = to_markdown(obj.docstring.value)
