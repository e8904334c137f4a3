"""YAML read as bounded data: the one reader of specs, hyperparameter files and rl-zoo3 log folders.

PyYAML's ``safe_load`` builds no Python objects beyond plain data, but it still lets a small file describe a
huge tree: aliases share nodes, so nine levels of nine aliases (a "billion laughs") become 9^9 leaves for
whatever walks the result, an anchor used inside itself becomes a cycle (a ``RecursionError`` for any walk),
and deep nesting exhausts the composer's stack. :class:`BoundedSafeLoader` refuses, while composing:

* a file larger than :data:`MAX_BYTES`;
* a document whose tree, with every alias expanded, has more than :data:`MAX_NODES` nodes;
* an alias inside the node its anchor names (a recursive anchor);
* nesting deeper than :data:`MAX_DEPTH`;
* any tag beyond plain YAML (``!!python/...`` and the like), naming the tag and its line.

:class:`LogFolderLoader` reads what rl-zoo3 itself writes into a log folder (``config.yml``, ``args.yml``):
plain YAML plus its two harmless tags, ``!!python/object/apply:collections.OrderedDict`` (a list of key-value
pairs) and ``!!python/tuple``; every other tag is refused as above. Each refusal is a
:class:`~sb3_olpomdp.errors.UsageError` of one line naming the file.
"""

from __future__ import annotations

import collections
from pathlib import Path
from typing import IO, Any

import yaml

from sb3_olpomdp.errors import UsageError

#: largest YAML file read (bytes): the largest shipped spec or rl-zoo3 hyperparameter file is ~13 kB
MAX_BYTES = 1 << 20
#: most nodes of a document with its aliases expanded (the largest shipped file has ~1,300)
MAX_NODES = 100_000
#: deepest nesting of sequences and mappings
MAX_DEPTH = 64

_ORDERED_DICT_TAG = "tag:yaml.org,2002:python/object/apply:collections.OrderedDict"
_TUPLE_TAG = "tag:yaml.org,2002:python/tuple"


class YAMLLimitError(yaml.YAMLError):
    """A YAML document outside the bounds of :class:`BoundedSafeLoader` (the message is one line)."""


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [child for pair in node.value for child in pair]
    return []


def _line(node_or_event: Any) -> str:
    mark = getattr(node_or_event, "start_mark", None)
    return f"line {mark.line + 1}" if mark is not None else "somewhere"


class BoundedSafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that counts the expanded size and depth of what it composes (see the module docstring).

    :param stream: the YAML text (or a file open for reading)
    """

    max_nodes = MAX_NODES
    max_depth = MAX_DEPTH

    def __init__(self, stream: str | IO[str]) -> None:
        super().__init__(stream)
        #: node -> number of nodes of its subtree with every alias expanded
        self._sizes: dict[yaml.Node, int] = {}
        #: anchors of the nodes being composed (an alias to one of them is a cycle)
        self._open: set[str] = set()
        self._depth = 0

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node:  # noqa: D102 - see the class
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) and event.anchor in self._open:
            raise YAMLLimitError(
                f"recursive anchor &{event.anchor} ({_line(event)}): an alias inside the node it "
                "names makes a cycle; write the value out"
            )
        anchor = getattr(event, "anchor", None) or ""
        self._depth += 1
        if self._depth > self.max_depth:
            raise YAMLLimitError(f"nesting deeper than {self.max_depth} levels ({_line(event)})")
        if anchor and not isinstance(event, yaml.AliasEvent):
            self._open.add(anchor)
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
            self._open.discard(anchor)
        if node not in self._sizes:  # an alias returns a node already counted
            self._sizes[node] = 1 + sum(self._sizes.get(child, 1) for child in _children(node))
        if self._sizes[node] > self.max_nodes:
            raise YAMLLimitError(
                f"the document expands to more than {self.max_nodes:,} nodes ({_line(node)}: "
                "aliases of aliases, a 'billion laughs'?); write the values out"
            )
        return node

    def construct_undefined(self, node: yaml.Node) -> Any:
        """Refuse a tag this loader does not read (``!!python/...``), naming it and its line."""
        raise YAMLLimitError(f"the tag {node.tag!r} ({_line(node)}) is not allowed: {self.allowed_tags}")

    allowed_tags = "only plain YAML is read (a file is data, not code)"


BoundedSafeLoader.add_constructor(None, BoundedSafeLoader.construct_undefined)


class LogFolderLoader(BoundedSafeLoader):
    """:class:`BoundedSafeLoader` that also reads rl-zoo3's ``OrderedDict`` and ``tuple`` tags (its
    ``config.yml`` and ``args.yml``)."""

    allowed_tags = "a log folder is data: only plain YAML and rl-zoo3's OrderedDict and tuple tags are read"

    def construct_ordered_dict(self, node: yaml.Node) -> collections.OrderedDict:
        """``!!python/object/apply:collections.OrderedDict [[[key, value], ...]]``, as ``yaml.dump`` writes one."""
        args = self.construct_sequence(node, deep=True) if isinstance(node, yaml.SequenceNode) else None
        pairs = args[0] if args is not None and len(args) == 1 and isinstance(args[0], list) else None
        if pairs is None or not all(isinstance(p, list) and len(p) == 2 for p in pairs):
            raise YAMLLimitError(f"the OrderedDict at {_line(node)} is not a list of [key, value] pairs")
        try:
            return collections.OrderedDict(pairs)
        except TypeError as err:  # an unhashable key
            raise YAMLLimitError(f"the OrderedDict at {_line(node)} has a key that cannot be one: {err}") from None

    def construct_tuple(self, node: yaml.Node) -> tuple:
        """``!!python/tuple [a, b]``."""
        if not isinstance(node, yaml.SequenceNode):
            raise YAMLLimitError(f"the tuple at {_line(node)} is not a sequence")
        return tuple(self.construct_sequence(node, deep=True))


LogFolderLoader.add_constructor(_ORDERED_DICT_TAG, LogFolderLoader.construct_ordered_dict)
LogFolderLoader.add_constructor(_TUPLE_TAG, LogFolderLoader.construct_tuple)


def _first_line(err: BaseException) -> str:
    if isinstance(err, yaml.MarkedYAMLError) and err.problem:
        where = f" (line {err.problem_mark.line + 1})" if err.problem_mark is not None else ""
        context = f"{err.context}: " if err.context else ""
        return f"{context}{err.problem}{where}"
    text = str(err).strip()
    return text.splitlines()[0] if text else type(err).__name__


def load_yaml_text(text: str, what: str, loader: type[BoundedSafeLoader] = BoundedSafeLoader) -> Any:
    """The data of the YAML document ``text``.

    :param text: the document
    :param what: names it in the error (e.g. ``"spec file 'x.yml'"``)
    :param loader: :class:`BoundedSafeLoader` or :class:`LogFolderLoader`
    :raises UsageError: not YAML, outside the bounds, or a tag the loader does not read (one line)
    """
    if len(text) > MAX_BYTES:
        raise UsageError(f"{what} is larger than {MAX_BYTES // 1024} KiB; a spec or hyperparameter file is far smaller")
    try:
        return yaml.load(text, Loader=loader)  # noqa: S506 - a bounded subclass of SafeLoader
    except YAMLLimitError as err:
        raise UsageError(f"{what}: {err}") from None
    except yaml.YAMLError as err:
        raise UsageError(f"{what} is not valid YAML: {_first_line(err)}") from None
    except RecursionError:  # pragma: no cover - MAX_DEPTH stops nesting long before the stack ends
        raise UsageError(f"{what} is nested too deeply") from None


def read_yaml_stream(stream: IO[str], what: str, loader: type[BoundedSafeLoader] = BoundedSafeLoader) -> Any:
    """:func:`load_yaml_text` of an open text file, reading at most :data:`MAX_BYTES` + 1 characters of it."""
    try:
        text = stream.read(MAX_BYTES + 1)
    except (OSError, UnicodeDecodeError) as err:
        raise UsageError(f"{what} cannot be read as text: {err}") from None
    return load_yaml_text(text if isinstance(text, str) else text.decode("utf-8", "replace"), what, loader)


def read_yaml_file(path: str | Path, what: str, loader: type[BoundedSafeLoader] = BoundedSafeLoader) -> Any:
    """:func:`load_yaml_text` of the file ``path`` (``what`` names it in the error, e.g. ``"spec file"``).

    :raises UsageError: missing, not a file, unreadable, or refused by :func:`load_yaml_text`
    """
    label = f"{what} {str(path)!r}"
    path = Path(path)
    if not path.exists():
        raise UsageError(f"{label} does not exist")
    if not path.is_file():
        raise UsageError(f"{label} is not a file")
    try:
        with open(path, encoding="utf-8") as f:
            return read_yaml_stream(f, label, loader)
    except OSError as err:
        raise UsageError(f"{label} cannot be read: {err.strerror or err}") from None
