"""Strict parsing of untrusted JSON and YAML text: one loader for every user file.

`json.loads` and `yaml.safe_load` silently keep the *last* of two equal keys, so
`{"intervention": "block", "intervention": "log"}` reads as a log rule. Here a repeated key
in any mapping, at any depth, is an error naming the key and its line (`DuplicateKeyError`,
a ValueError). YAML is read with a `SafeLoader` subclass that also

- resolves only `true`/`false` as booleans (YAML 1.2), so `hotplate: {on: false}` keeps the
  key `on` (YAML 1.1 would read `on`/`off`/`yes`/`no` as booleans);
- rejects aliases (`*name`) and merge keys (`<<`): an alias can repeat one node exponentially
  often within a small file (a "billion laughs" bomb for whatever walks the data), and a merge
  silently overrides keys, the ambiguity this module exists to remove;
- constructs no tags beyond the safe core schema (it is a `SafeLoader`).

JSON accepts `NaN`/`Infinity` literals as numbers (callers decide what to do with them).
"""

from __future__ import annotations

import json
import re
from typing import Any

import yaml

__all__ = ["DuplicateKeyError", "StrictLoadError", "loads_json", "loads_yaml", "loads_json_or_yaml"]


class StrictLoadError(ValueError):
    """Text that cannot be read as unambiguous JSON/YAML; one line, with the line number."""


class DuplicateKeyError(StrictLoadError):
    def __init__(self, key: str, line: int | None, first_line: int | None = None) -> None:
        where = f"line {line}" if line is not None else "unknown line"
        first = f" (first on line {first_line})" if first_line is not None else ""
        super().__init__(f"duplicate key {key!r} at {where}{first}")
        self.key = key
        self.line = line


# ----- JSON ----------------------------------------------------------------------------------
class _Dup(Exception):
    def __init__(self, key: str) -> None:
        self.key = key


def _pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise _Dup(k)
        out[k] = v
    return out


_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[{}\[\]:,]')


def _locate_duplicate(text: str) -> tuple[str, int, int] | None:
    """(key, line, first line) of the first repeated key of some object in JSON `text`
    (called only after a duplicate was found, so speed does not matter)."""
    stack: list[dict[str, int] | None] = []  # one seen-key map per open object, None for arrays
    prev: tuple[str, int] | None = None
    for m in _TOKEN.finditer(text):
        tok = m.group()
        if tok == "{":
            stack.append({})
        elif tok == "[":
            stack.append(None)
        elif tok in "}]":
            if stack:
                stack.pop()
        elif tok == ":" and prev is not None and stack and stack[-1] is not None:
            key, pos = prev
            line = text.count("\n", 0, pos) + 1
            seen = stack[-1]
            if key in seen:
                return key, line, seen[key]
            seen[key] = line
        if tok.startswith('"'):
            try:
                prev = (json.loads(tok), m.start())
            except ValueError:
                prev = None
        elif tok != ":":
            prev = None
    return None


def loads_json(text: str, line_offset: int = 0) -> Any:
    """`json.loads` that rejects repeated keys (`DuplicateKeyError` naming key and line;
    `line_offset` is added to line numbers, for one line of a JSONL file pass its number - 1).
    Other syntax errors raise `json.JSONDecodeError` as usual."""
    try:
        return json.loads(text, object_pairs_hook=_pairs)
    except _Dup as d:
        hit = _locate_duplicate(text)
        if hit is None:
            raise DuplicateKeyError(d.key, None) from None
        key, line, first = hit
        raise DuplicateKeyError(key, line + line_offset, first + line_offset) from None


# ----- YAML ----------------------------------------------------------------------------------
class StrictYamlLoader(yaml.SafeLoader):
    """SafeLoader: YAML 1.2 booleans, no aliases, no merge keys, no repeated keys."""

    def compose_node(self, parent: Any, index: Any) -> Any:  # noqa: D102
        if self.check_event(yaml.AliasEvent):
            ev = self.peek_event()
            raise StrictLoadError(f"YAML alias *{ev.anchor} at line {ev.start_mark.line + 1}: "
                                  "aliases are not accepted")
        return super().compose_node(parent, index)

    def construct_mapping(self, node: Any, deep: bool = False) -> dict[Any, Any]:  # noqa: D102
        if not isinstance(node, yaml.MappingNode):
            return super().construct_mapping(node, deep)
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            line = key_node.start_mark.line + 1
            if key_node.tag == "tag:yaml.org,2002:merge":
                raise StrictLoadError(f"YAML merge key '<<' at line {line}: merges are not accepted")
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                raise StrictLoadError(f"unhashable mapping key at line {line}") from None
            if key in seen:
                raise DuplicateKeyError(str(key), line, seen[key])
            seen[key] = line
        return super().construct_mapping(node, deep)


StrictYamlLoader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:bool"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
StrictYamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))


def loads_yaml(text: str) -> Any:
    """`yaml.safe_load` semantics with the restrictions above (`StrictLoadError` on
    duplicates, aliases, merges; `yaml.YAMLError` on syntax errors)."""
    return yaml.load(text, Loader=StrictYamlLoader)  # noqa: S506 - a SafeLoader subclass


def loads_json_or_yaml(text: str, json_first: bool) -> Any:
    """JSON when `json_first` (a .json file), else YAML (a superset of JSON)."""
    return loads_json(text) if json_first else loads_yaml(text)
