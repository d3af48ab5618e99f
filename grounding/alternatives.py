"""Alternatives under a prohibition or in a condition, each left out in turn.

"Do not pour waste into a container that is more than 90 % full or that is not labelled"
forbids both cases; "if the reading exceeds 50 ppm or the alarm sounds, stop" stops on either.
An alternative joined by "or" inside a negation's scope or inside a condition only widens the
cases the rule covers, so the rule with one alternative left out is implied by the whole
(`without_alternatives` returns those sentences). Alternatives that a requirement offers
("wear goggles or a face shield"), that an exception or an only-clause offers ("unless capped
or vented") or a comparative idiom ("0.5 m/s or less") are not taken: leaving one of those
out would make the rule stricter, not weaker.
"""

from __future__ import annotations

import re

_OR_RE = re.compile(r"(?:,\s*|\s+)or\s+(?!(?:less|more|lower|higher|below|above|under|over|fewer|greater|smaller|larger|"
                    r"colder|warmer|hotter|cooler|slower|faster|so|not|equal|otherwise|else|thereabouts)\b)", re.I)
_NEGATOR_RE = re.compile(r"\b(?:never|not|no|nor|don't|doesn't|cannot|prohibit\w*|forbid\w*|avoid\w*|nothing|none)\b", re.I)
_CONDITION_RE = re.compile(r"(?:^|[,;:]\s*)(?:if|when|whenever|should|in\s+(?:the\s+)?(?:case|event)\s+(?:of|that)|as\s+soon\s+as)\b[^,;:]*$",
                           re.I)
# words after which an alternative belongs to an exception, a requirement or a purpose, not to the ban
_BLOCK_RE = re.compile(r"\b(?:unless|except|only|without|until|instead|rather|other\s+than|but|either|whether|so\s+that|"
                       r"provided|use|wear|keep|store|collect|choose|select|prefer)\b|[;:()]|\.(?!\d)", re.I)
_END_RE = re.compile(r"\s*(?:,|;|\.(?!\d)|\(|\)|\b(?:or|and|unless|except|if|when|while|because|since|as|which|is|are|must|shall|may|should|be|"
                     r"on|in|at|above|below|with|into|from|to|near|over|under|during|for|outside|inside)\b)",
                     re.I)
# ", or bumping carries solution into the condenser": "or else", a consequence, no alternative
_OTHERWISE_RE = re.compile(r"^,\s*or\s+(?!(?:whose|that|which|who|with|without|if|when|where|in|on|at)\b)(?:[\w-]+\s+){0,3}?(?:will|would|can|could|may|might|risks?|\w+(?:es|ts|ks|ls|rs|ds|ps|ns))\b", re.I)
_DESCRIBED_RE = re.compile(r"\b(?:that|which|whose|who|with|containing|holding|above|over|below|under|exceeding|"
                           r"more\s+than|less\s+than|older\s+than|longer\s+than)\b", re.I)
_LATER_BAN_RE = re.compile(r"\b(?:(?:is|are|be)\s+(?:never|not)|must\s+not|may\s+not|shall\s+not|cannot|must\s+never|"
                           r"(?:is|are)\s+(?:strictly\s+)?(?:prohibited|forbidden))\b", re.I)
_END_PUNCT_RE = re.compile(r"\s*(?:,|;|\.(?!\d)|\(|\)|\b(?:or|unless|except|because|since)\b)", re.I)
_MAX = 3


def _in_scope(s: str, pos: int) -> bool:
    """The "or" at `pos` is inside a negation's scope, inside a condition clause, or inside the
    description of what a later ban forbids ("bottles that are open longer than 12 months, or
    whose test reads above 25 ppm, are not used")."""
    lead = s[:pos]
    if _CONDITION_RE.search(lead):
        return True
    neg = list(_NEGATOR_RE.finditer(lead))
    if neg:
        return not _BLOCK_RE.search(lead, neg[-1].end())
    return bool(_DESCRIBED_RE.search(lead)) and not _BLOCK_RE.search(lead) and bool(_LATER_BAN_RE.search(s, pos))


def _taken(s: str, m: re.Match[str]) -> bool:
    """The "or" at `m` joins an alternative the rule only widens by."""
    if re.search(r"\d\s*$", s[:m.start()]) and re.match(r"\d", s[m.end():]):
        return False  # "2 or 3 bottles": a number range
    if not _in_scope(s, m.start()) or _OTHERWISE_RE.match(s[m.start():]):
        return False
    # "pouring or transferring ether", "stored or mixed with": another action, not another case
    return not re.match(r"[a-z]+(?:ing|ed)\b", s[m.end():], re.I)


def _end(s: str, m: re.Match[str]) -> int:
    """Where the alternative after the "or" at `m` ends: a relative or subordinate alternative
    ("or that is not labelled", "or while the hood is off") at the end of its clause; a noun or
    a verb ("or alcohols on a hot plate", "stored or mixed with acids") before the phrase it
    shares with the others."""
    clause = re.match(r"(?:that|which|whose|who|while|when|whenever|if|during|after|before|once)\b", s[m.end():], re.I)
    end = (_END_PUNCT_RE if clause else _END_RE).search(s, m.end() + 1)
    if end and re.search(r"\b(?:that|which|who|whose)\s*$", s[m.end():end.start()], re.I):
        end = _END_PUNCT_RE.search(s, end.start())  # "or glass vessels that are not rated": the relative goes with it
    return end.start() if end else len(s)


def without_alternatives(s: str) -> list[tuple[str, str]]:
    """`(alternative, the sentence without it)` for each alternative the rule only widens by."""
    out: list[tuple[str, str]] = []
    for m in _OR_RE.finditer(s):
        if len(out) >= _MAX:
            break
        if not _taken(s, m):
            continue
        stop = _end(s, m)
        alt = s[m.start():stop]
        if not alt.strip() or stop <= m.end():
            continue
        rest = s[stop:]
        if m.group(0).lstrip().startswith(",") and rest.startswith(","):
            rest = rest[1:]  # ", or whose test reads above 25 ppm, are not used": one comma goes with it
        out.append((alt.strip(" ,"), (s[:m.start()] + rest).strip()))
    return out
