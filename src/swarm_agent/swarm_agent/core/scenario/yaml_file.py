"""Reading a scenario file into plain YAML data, safely: bounded size, UTF-8
only, bounded nesting, aliases allowed only while the document they expand to
stays small (a "billion laughs" file expands without limit), no duplicate
keys (the last one would silently win). Every problem is one ScenarioError
naming the file and the fix.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from swarm_agent.core.errors import ScenarioError

MAX_FILE_BYTES = 1_000_000  # scenario files are a few kB; generated large swarms stay well under this
MAX_NESTING = 20  # YAML collections within collections (a scenario needs 5)
MAX_EXPANDED_VALUES = 1_000_000  # values of the document with every alias written out


class _StrictLoader(yaml.SafeLoader):
    """yaml.SafeLoader without duplicate keys, with limits on nesting and on alias expansion."""

    def __init__(self, stream: str):
        super().__init__(stream)
        self._depth = 0
        self._expanded: dict[int, int] = {}  # id(node) -> values in it with its aliases written out

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        if self.check_event(yaml.AliasEvent):
            return super().compose_node(parent, index)  # the anchored node, already counted
        mark = self.peek_event().start_mark
        self._depth += 1
        if self._depth > MAX_NESTING:
            raise ScenarioError(f"line {mark.line + 1}: nested more than {MAX_NESTING} levels deep; a scenario needs a few")
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        children = node.value if isinstance(node, yaml.SequenceNode) else []
        if isinstance(node, yaml.MappingNode):
            children = [part for pair in node.value for part in pair]
        size = 1 + sum(self._expanded[id(child)] for child in children)
        if size > MAX_EXPANDED_VALUES:
            raise ScenarioError(
                f"line {mark.line + 1}: with its aliases (*name) written out this document holds more than "
                f"{MAX_EXPANDED_VALUES} values; write the values out"
            )
        self._expanded[id(node)] = size
        return node

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: set = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, (list, dict)):
                raise ScenarioError(f"line {key_node.start_mark.line + 1}: a key must be a name, not {key!r}")
            if key in seen:
                raise ScenarioError(f"line {key_node.start_mark.line + 1}: duplicate key {key!r}; keep one")
            seen.add(key)
        return super().construct_mapping(node, deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _StrictLoader.construct_mapping)


def parse_yaml(text: str) -> Any:
    """YAML text to data with the scenario rules; raises ScenarioError (without the file name)."""
    try:
        loader = _StrictLoader(text)  # the reader checks the characters here (a NUL byte, say)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"not valid YAML: {_problem(exc)}") from None
    try:
        return loader.get_single_data()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(f"not valid YAML{at}: {_problem(exc)}") from None
    finally:
        loader.dispose()


def _problem(exc: yaml.YAMLError) -> str:
    """What yaml says is wrong, in one line; a reader error names the character and where it is."""
    if isinstance(exc, yaml.reader.ReaderError):
        return f"character #x{exc.character:04x} at character {exc.position + 1} is not allowed in YAML; remove it"
    return getattr(exc, "problem", None) or str(exc).splitlines()[0]


def read_scenario_data(path: Path) -> Any:
    """The parsed YAML of a scenario file; raises ScenarioError naming the file."""
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the scenario file ({exc.strerror})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ScenarioError(f"{path}: larger than the limit of {MAX_FILE_BYTES} bytes for a scenario file")
    if raw.startswith(b"\xef\xbb\xbf"):
        raise ScenarioError(f"{path}: starts with a byte-order mark; save it as UTF-8 without one")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {exc.start}); save it as UTF-8") from None
    if not text.strip():
        raise ScenarioError(f"{path}: the file is empty; a scenario is a YAML mapping (see docs/scenarios.md)")
    try:
        return parse_yaml(text)
    except ScenarioError as exc:
        raise ScenarioError(f"{path}: {exc}") from None
