"""The loosest limit a rule allows through an exception.

"Heat the solution to no more than 70 °C, unless the vessel is in the fume hood, where up to
90 °C is permitted" relaxes the limit under the exception; it never lifts it. Whatever the
exception, the rule implies the main limit with the exception's number in place of its own
("Heat the solution to no more than 90 °C"), so a spec of the whole rule must hold that too:
`loosest_limit` returns that reduced sentence for the coverage check (grounding/coverage.py).
A spec that reads the exception as lifting every limit (`hood or temp <= 70`) fails it.
"""

from __future__ import annotations

import re

from grounding.quantities import find_quantities

_EXCEPT_RE = re.compile(r"\b(?:unless|except|other\s+than|save\s+(?:when|where|if))\b", re.I)


def loosest_limit(s: str) -> list[tuple[str, str]]:
    """`(the exception's number, the main clause with it as the limit)`, when an exception
    restates a limit of the main clause's dimension; else []."""
    m = _EXCEPT_RE.search(s)
    if m is None:
        return []
    quantities = find_quantities(s)
    main = [q for q in quantities if q.end <= m.start()]
    own = [q for q in quantities if q.start >= m.end()]
    for q in main:
        for e in own:
            if e.dimension == q.dimension and e.value != q.value:
                head = s[:m.start()].rstrip(" ,;:")
                reduced = head[:q.start] + s[e.start:e.end] + head[q.end:]
                return [(f"the limit of {s[e.start:e.end]} the exception allows", reduced.rstrip() + ".")]
    return []
