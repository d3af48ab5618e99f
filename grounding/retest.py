"""An age limit that a test renews.

Peroxide-former policies give a shelf life with two ways out: "opened containers should be
disposed of or tested within six months", "tested or discarded no later than twelve months
after opening". The limit binds only an untested container: the rule is
`days_since_opened <= N or done('check_peroxides')`, not the bare age limit (which forbids a
tested container the rule allows). `renewable_age_limit` rewrites every bound on a
`*.days_since_opened` term that way when the text offers the test as the alternative.
"""

from __future__ import annotations

import re

from ir.predicate import ast as A

TEST_STEP = "check_peroxides"
_TEST_OR_DISCARD_RE = re.compile(
    r"\b(?:re-?)?test(?:ed)?\b(?:\s+for\s+peroxides)?\s+or\s+(?:be\s+)?(?:discard\w*|dispos\w*|destroy\w*|disposed\s+of)\b|"
    r"\b(?:discard\w*|dispos\w*(?:\s+of)?|destroy\w*)\s+or\s+(?:be\s+)?(?:re-?)?tested\b", re.I)


def _renew(e: A.Expr) -> A.Expr:
    if isinstance(e, A.Compare) and isinstance(e.left, A.Term) and e.left.name.endswith(".days_since_opened") \
            and e.op in ("<", "<="):
        return A.Or(e, A.Done(TEST_STEP))
    if isinstance(e, A.Not):
        return e  # a negated bound is a description (an antecedent), not the limit
    if isinstance(e, (A.And, A.Or)):
        return type(e)(_renew(e.left), _renew(e.right))
    if isinstance(e, A.Implies):
        return A.Implies(e.left, _renew(e.right))
    return e


def renewable_age_limit(expr: A.Expr, text: str) -> A.Expr:
    """`expr` with each required age limit satisfied by the peroxide test too, when the text
    says "tested or discarded" (either order); else `expr` unchanged."""
    return _renew(expr) if _TEST_OR_DISCARD_RE.search(text) else expr
