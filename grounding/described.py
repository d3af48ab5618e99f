"""A declared numeric term found by what its description says, when the text does not use its name.

"Ethers must not be stored longer than 12 months after opening" speaks of the lab's
`held.days_since_opened` ("days since the held container was first opened") without the
words of its name: the number's dimension (time) fits the term, and the clause shares a
distinctive word of its description ("opened"). Among declared number terms of the number's
quantity, the one whose description shares the most distinctive words with the clause is
read; containers of the same attribute (`held.` / `dest.`) are told apart by the clause
(stored or kept: the held container; added to or poured into: the receiving one).
"""

from __future__ import annotations

import re
from typing import Iterable

from ir.predicate.signature import Quantity as SigQ
from ir.predicate.signature import TermDecl

# words a description shares with many rules: they say nothing about which term is meant
_GENERIC = frozenset({"the", "a", "an", "of", "to", "in", "on", "at", "by", "for", "from", "with", "since", "first", "last",
                      "day", "days", "held", "container", "contents", "receiving", "source", "vessel", "is", "was", "be",
                      "not", "reading", "nearest", "value", "check", "passed", "today", "time", "and", "or", "its"})
DIMENSION_QUANTITY = {"time": SigQ.TIME, "pressure": SigQ.PRESSURE, "mass": SigQ.MASS, "length": SigQ.LENGTH,
                      "concentration": SigQ.CONCENTRATION, "temperature": SigQ.TEMPERATURE, "speed": SigQ.SPEED,
                      "force": SigQ.FORCE, "volume": SigQ.VOLUME}


def _stem(w: str) -> str:
    for suf in ("ing", "ed", "es", "s", "e"):
        if w.endswith(suf) and len(w) - len(suf) >= 4:
            return w[: -len(suf)]
    return w


def _words(text: str) -> set[str]:
    return {_stem(w) for w in re.findall(r"[a-z]+", text.lower().replace("_", " ")) if w not in _GENERIC and len(w) > 2}


def described_term(clause: str, dimension: str, decls: Iterable[TermDecl]) -> TermDecl | None:
    """The declared number term of the dimension's quantity whose description (and attribute
    name) shares the most distinctive words with the clause; None when none shares one."""
    want = DIMENSION_QUANTITY.get(dimension)
    if want is None:
        return None
    words = _words(clause)
    scored: list[tuple[int, TermDecl]] = []
    for d in decls:
        if d.kind.value != "number" or d.quantity is not want:
            continue
        own = _words(getattr(d, "description", "") or "") | _words(d.name.split(".", 1)[1])
        n = len(own & words)
        if n:
            scored.append((n, d))
    if not scored:
        return None
    best = max(n for n, _ in scored)
    tied = [d for n, d in scored if n == best]
    if len(tied) == 1:
        return tied[0]
    role = "dest" if re.search(r"\b(?:add\w*|pour\w*|fill\w*|dispens\w*|transfer\w*|collect\w*|waste)\b", clause, re.I) \
        else "held"
    return next((d for d in tied if d.entity == role), None)
