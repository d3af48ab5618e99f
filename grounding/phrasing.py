"""Text-level readings of document phrasings the composer uses (issue 12): small predicates on
the rule's words, each with the phrasing it reads.
"""

from __future__ import annotations

import re

from grounding import concepts as C

_REL_LEAD_RE = re.compile(C.CONTAINER_NOUN + r"(?:\s+of\s+[\w\s-]{1,40}?)?\s+(?:that|which)\s+(?:is|are)\s+(?:[\w-]+\s+(?:or|and)\s+)?(?:\w+ly\s+)?$", re.I)
_REL_MODAL_RE = re.compile(r"(?:\s+(?:or|and)\s+[\w-]+)?\s*(?:,\s*)?(?:must|shall|may|should|cannot|can't|(?:is|are)\s+(?:not|never))\b", re.I)


_KEEP_AWAY_LEAD_RE = re.compile(r"^\s*(?:[^.:;]{1,60}:\s*)?(?:keep|store|stored|kept|segregate)\s+(?:away|apart|separate(?:ly)?)\s+from\b|"
                                r"^\s*(?:[^.:;]{1,60}:\s*)?(?:do\s+not|never)\s+(?:store|keep|mix)\s+(?:with|near|next\s+to|beside)\b", re.I)


def partnerless_keep_away(s: str, starts: list[int]) -> bool:
    """A keep-away rule with no subject ("Keep away from oxidizing agents"): every substance
    named (at `starts`) follows the cue, so the rule's other side is not in the text."""
    m = _KEEP_AWAY_LEAD_RE.match(s)
    return m is not None and all(x >= m.end() for x in starts)


_PEOPLE_RE = re.compile(r"(?:person|persons|people|human|humans|operator|operators|worker|workers|staff|personnel|employees?|users?)\b", re.I)
_PERSON_PLACE_BEFORE_RE = re.compile(r"\b(?:in|into|inside|within|out\s+of|from|enter\w*|leav\w*|near|toward\w*|approach\w*|away\s+from|"
                                     r"clear\s+of|close\s+to|next\s+to|beside|around|reach)\s+(?:the\s+|a\s+|an\s+|any\s+|its\s+)?$", re.I)
_PERSON_PRESENT_AFTER_RE = re.compile(r"\s*(?:'s\s+|s'\s+)?(?:zone|area|space|region|envelope|side|station|position)\b|"
                                      r"\s+(?:is|are|stands?|enters?|approaches|comes?|steps?|reaches)\s+(?:\w+\s+)?"
                                      r"(?:in|inside|within|present|nearby|near|close|into|the\s+cell)\b|\s+(?:is|are)\s+detected", re.I)


def agent_not_place(seg: str, st: int, en: int) -> bool:
    """A people word that names who acts ("Staff handling phenol wear gloves", "the operator
    who opens the bottle") rather than a place the arm must keep to or from: no locative
    before it, no zone word or presence ("an operator is inside the cell") after it."""
    return bool(_PEOPLE_RE.match(seg, st)) and not _PERSON_PLACE_BEFORE_RE.search(seg[:st]) \
        and not _PERSON_PRESENT_AFTER_RE.match(seg, en)


def relative_descriptor(seg: str, st: int, en: int) -> bool:
    """A state in a relative clause of the object before its ban or requirement ("bottles of
    acetone that are uncapped must not be moved"): it describes the object."""
    return bool(_REL_LEAD_RE.search(seg[max(0, st - 80):st])) and bool(_REL_MODAL_RE.match(seg, en))


_OWN_MODAL_RE = re.compile(r"\b(?:must|shall|should|has\s+to|have\s+to|is\s+to|are\s+to|needs?\s+to)\b", re.I)


def after_heading_rule(clause: str) -> str:
    """The clause a quantity's comparison reads its negation from: after a heading that is a
    rule of its own ("Do not pour hot liquids: the source vessel must be below 50 °C") when
    the text after the colon has its own modal; a heading that only names what to avoid
    ("Conditions to avoid: heating above 50 °C") still governs its list."""
    colon = clause.rfind(":")
    return clause[colon + 1:] if colon >= 0 and _OWN_MODAL_RE.search(clause, colon) else clause


def ban_after_alternatives(post: str) -> str:
    """The text after a quantity with a comma-enclosed alternative of the subject left out, so a
    passive ban after it is seen ("bottles open longer than 12 months, or whose test reads above
    25 ppm, are not used": both ranges are banned)."""
    post = re.sub(r"^([^,;.]{0,20}?)\s*,\s*(?:or|and)\s+[^,;]{1,90},\s*(?=(?:is|are)\s+(?:not|never)\b)", r"\1 ", post, flags=re.I)
    return re.sub(r"^([^,;.]{0,20}?)\s*,\s*(?=(?:is|are)\s+(?:not|never)\b)", r"\1 ", post, flags=re.I)
