"""Quantities that name which object a rule is about, not a limit on it.

"Crimper for 20 mm caps", "the block holds 1.5 mL tubes", "heating mantle, 500 mL size",
"centrifuge bottles (500 mL)": the number is part of the object's name (its size or
format). Read as a limit it would add a bound the rule never states (`action.volume_ml <=
500`) or a concept the lab lacks ("needs a term for the length"). A quantity is attributive
when it directly precedes a noun of an object or a size word, or stands alone in a
parenthesis after such a noun, and no comparison or limit word governs it.
"""

from __future__ import annotations

import re

from grounding.concepts import CONTAINER_NOUN
from grounding.quantities import Quantity

_OBJECT = (CONTAINER_NOUN + r"|caps?|lids?|septa|septum|adapters?|inserts?|plates?|wells?|racks?|"
           r"rotors?|buckets?|tips?|syringes?|needles?|cuvettes?|ampoules?|size|format|model|version")
_NOUN_AFTER_RE = re.compile(r"\s*(?:[\w-]+\s+)?(?:" + _OBJECT + r")\b", re.I)
_NOUN_BEFORE_PAREN_RE = re.compile(r"(?:" + _OBJECT + r")\s*\(\s*$", re.I)
_GOVERNED_RE = re.compile(r"\b(?:than|over|above|under|below|beyond|exceed\w*|up\s+to|at\s+most|at\s+least|max\w*|min\w*|"
                          r"limit\w*|larger|bigger|smaller|greater|less|more|no|not|never|only|to|above|within|"
                          r"between|or)\s*$", re.I)
_LIMIT_AFTER_RE = re.compile(r"\s*(?:or\s+(?:less|more|lower|higher|below|above|under|over|smaller|larger)|max\w*|min\w*|"
                             r"at\s+(?:most|least)|per\b|/)", re.I)
# the number's own unit is the object's measure when a measure word follows it ("500 mL size")
_SIZE_RE = re.compile(r"\s*(?:size|format|model|nominal)\b", re.I)


# a time that measures how long an action lasts or how often a check recurs ("flushed for five
# minutes", "tested every six months", "the 8-hour limit"), not an age or a deadline of a state
_DURATION_BEFORE_RE = re.compile(r"\b(?:for|every|each|once\s+(?:every|per|a)|per|over|during|after\s+each|in\s+cycles\s+of)"
                                 r"\s+(?:about\s+|approximately\s+|roughly\s+|some\s+|a\s+further\s+|another\s+)?$", re.I)
_DURATION_AFTER_RE = re.compile(r"\s*(?:-\s*)?(?:time[\s-]weighted|twa\b|average|limit|exposure|shift|period|cycles?|"
                                r"intervals?|ceiling|stel\b|purge|flush|wait|soak|hold\b|run\b|program\b)", re.I)


def duration(seg: str, q: Quantity) -> bool:
    """The time quantity q is a duration or a recurrence interval, not a limit on elapsed time."""
    if q.dimension != "time":
        return False
    before = seg[max(0, q.start - 30):q.start]
    if _GOVERNED_RE.search(before) and not _DURATION_BEFORE_RE.search(before):
        return False
    if re.search(r"\b(?:than|most|least|within|longer|later|beyond|past|exceed\w*)\s+$", before, re.I):
        return False  # "for more than six months", "no later than a year": a limit
    return bool(_DURATION_BEFORE_RE.search(before) or _DURATION_AFTER_RE.match(seg, q.end))


def attributive(seg: str, q: Quantity) -> bool:
    """The quantity q (span in seg) names its object's size, not a limit; or it is a fraction
    of another quantity ("half that", "twice this"), no fill level."""
    if q.dimension == "fraction" and re.match(r"\s*(?:of\s+)?(?:that|this)\b(?!\s+(?:[\w-]+\s+)?" + CONTAINER_NOUN + r")",
                                              seg[q.end:], re.I):
        return True
    if q.dimension not in ("volume", "length", "mass"):
        return False
    before = seg[max(0, q.start - 25):q.start]
    after = seg[q.end:q.end + 30]
    if _GOVERNED_RE.search(before) or _LIMIT_AFTER_RE.match(after):
        return False
    if _SIZE_RE.match(after):
        return True
    if _NOUN_BEFORE_PAREN_RE.search(before) and re.match(r"\s*\)", after):
        return True  # "centrifuge bottles (500 mL)"
    m = _NOUN_AFTER_RE.match(after)
    return bool(m) and not re.match(r"\s*(?:of|in|into|to|from)\b", after, re.I)
