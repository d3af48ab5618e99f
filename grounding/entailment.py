"""Does a composed predicate hold a requirement read on its own?

The soundness checks of the composer (grounding/coverage.py) compare the spec of a whole rule
with the spec of a simpler rule the text also states: a requirement conjunct alone, or a
prohibition with one of its alternatives left out. Every such simpler rule is implied by the
whole rule, so a correct spec W of the whole entails the spec P of the part:

    W |= P   iff   T and W and not P is unsatisfiable   (T: the registry's background axioms)

`entails` asks Z3 (smt.relations.implies) with a short timeout; None when the solver cannot
answer (a timeout, a predicate it cannot lower), which the checks read as "no evidence".
"""

from __future__ import annotations

from typing import Any

ENTAIL_TIMEOUT_MS = 2000


def entails(whole: str, part: str, signature: Any = None) -> bool | None:
    """True when every state `whole` allows is allowed by `part`; None when Z3 cannot tell."""
    from smt.relations import implies  # lazy: smt pulls in z3 (~0.3 s); only rules with several requirements need it
    try:
        return implies(whole, part, signature=signature, timeout_ms=ENTAIL_TIMEOUT_MS).holds
    except (ValueError, TypeError, KeyError, RecursionError):  # a predicate the solver cannot lower: no evidence
        return None
