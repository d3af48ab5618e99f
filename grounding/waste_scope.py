"""A rule about waste containers holds for waste containers.

"Leave 10 % headspace in every liquid waste container", "waste bottles carry a completed
tag", "a waste container may accumulate for no more than 90 days": the state the rule reads
(fill level, label, lid, age, material) is required of a container because it holds waste;
a reagent bottle is not bound by it. Where the text names a generic waste container (no
waste stream, no substance: those name their own restriction) and the predicate reads only
such attributes of one container role R, the predicate becomes `R.is_waste implies P`
(SPEC "Labelling conventions": the predicate is the condition under which the action is
allowed, for the objects the rule speaks of). Action parameters (a tilt rate, a volume
poured) are not the container's state: a rule that reads them is left as it is.
"""

from __future__ import annotations

import re

from ir.predicate import ast as A

_NOUNS = r"(?:containers?|bottles?|carboys?|cans?|drums?|jugs?|pails?|vessels?|receptacles?)"
_WASTE_CONTAINER_RE = re.compile(r"\bwaste\s+(?:[\w-]+\s+)?" + _NOUNS + r"\b|\b" + _NOUNS +
                                 r"\s+(?:of|for)\s+(?:[\w-]+\s+)?waste\b", re.I)
# container state a waste rule is about
_STATE_ATTRS = frozenset({"fill_fraction", "labeled", "lidded", "days_accumulating", "material", "vented"})
_ROLES = ("src", "dest", "held")


def _terms(e: A.Expr) -> set[str]:
    return {n.name for n in A.walk(e) if isinstance(n, A.Term)}


def restrict_to_waste(expr: A.Expr, text: str) -> A.Expr:
    """`R.is_waste implies expr` when the text names a generic waste container and expr reads
    only container-state attributes of the one role R (see the module docstring)."""
    if not _WASTE_CONTAINER_RE.search(text):
        return expr
    if any(isinstance(n, (A.Contains, A.Done, A.InZone, A.AirPpm)) for n in A.walk(expr)):
        return expr  # a substance, step, place or exposure names what the rule is about
    terms = _terms(expr)
    if terms == {"dest.volume_ml", "action.volume_ml", "dest.capacity_ml"}:
        terms = {"dest.fill_fraction"}  # the fill level after the action: the receiving container's state
    roles = {t.split(".")[0] for t in terms}
    attrs = {t.split(".", 1)[1] for t in terms}
    if len(roles) != 1 or not roles <= set(_ROLES) or not attrs or not attrs <= _STATE_ATTRS:
        return expr  # a stream (`kind`), `is_waste` itself, an action parameter or two containers
    return A.Implies(A.Term(f"{roles.pop()}.is_waste"), expr)
