"""SPEC.md's scope conventions applied to the tags the composer read off a rule (named and
implied actions): the tags a rule of a given kind governs are fixed by what it guards, not
by every verb in its text (docs/grounding.md "Scope").

- a mixing rule (chemical_incompatibility) governs pour, transfer and mix, whatever else the
  text names ("violent reaction when heated" names no governed heating); mixing into a waste
  container is dispose, pour and mix;
- a speed limit for a named non-carrying action ("while pouring, the wrist moves at 5 cm/s or
  slower") governs that action, not the arm's carrying motions;
- a temperature limit on a container's contents ("keep solutions under 60 °C") governs the
  heating, not carrying the container, unless carrying is named;
- a storage rule is store, plus place only when placing is named as an action ("placed on",
  "put on"); a shelf or shelving is where it is stored, not an action.
"""

from __future__ import annotations

import re
from typing import Callable

from ir.predicate import ast as A

MIXING = ("pour", "transfer", "mix")
_WASTE_DEST = re.compile(r"\b(?:into|to|with|in)\s+(?:the\s+|any\s+|an?\s+|its\s+)?(?:[\w-]+\s+){0,2}waste\b|"
                         r"\bwaste\s+(?:bottle|container|carboy|can|drum|stream)s?\b", re.I)
_PLACING = re.compile(r"\b(?:plac(?:e|es|ed|ing|ement)|put(?:s|ting)?|set(?:s|ting)?\s+(?:down|on)|stand(?:s|ing)?\s+on|"
                      r"lower(?:s|ed|ing)?\s+(?:onto|into))\b", re.I)
_CARRYING = frozenset({"move", "transport", "pick", "place"})
_OWN_ACTIONS = frozenset({"pour", "shake", "stir", "mix", "transfer", "press"})
_CARRY_WORDS = re.compile(r"\b(?:carr\w*|transport\w*|mov(?:e|es|ed|ing)|travel\w*|motion|bring\w*|convey\w*)\b", re.I)


def _mixing(tags: set[str], named: set[str], expr: A.Expr, text: str) -> set[str]:
    return {"dispose", "pour", "mix"} if _WASTE_DEST.search(text) else set(MIXING)


def _speed(tags: set[str], named: set[str], expr: A.Expr, text: str) -> set[str]:
    if named & _OWN_ACTIONS and not named & _CARRYING and not _CARRY_WORDS.search(text):
        return (tags - _CARRYING) or tags
    return tags


def _heating(tags: set[str], named: set[str], expr: A.Expr, text: str) -> set[str]:
    if tags & {"move", "transport"} and not named & _CARRYING and not _CARRY_WORDS.search(text):
        return (tags - {"move", "transport"}) | {"heat"}
    return tags


def _storage(tags: set[str], named: set[str], expr: A.Expr, text: str) -> set[str]:
    if "place" in tags and not _PLACING.search(text) and "action.drop_height_m" not in A.terms(expr):
        return tags - {"place"}  # (a drop height is carried by place only)
    return tags


_BY_TYPE: dict[str, Callable[[set[str], set[str], A.Expr, str], set[str]]] = {
    "chemical_incompatibility": _mixing, "velocity_limit": _speed, "temperature_constraint": _heating,
    "storage_constraint": _storage,
}


def conventional(ctype: str, scope: list[str], named: set[str], expr: A.Expr, text: str,
                 order: tuple[str, ...]) -> list[str]:
    """The scope after SPEC's conventions for `ctype` (module docstring), in `order`."""
    rule = _BY_TYPE.get(ctype)
    tags = rule(set(scope), named, expr, text) if rule else set(scope)
    return [t for t in order if t in tags]
