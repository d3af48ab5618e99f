"""A monitor's result read as a verdict: only a real bool counts (SPEC.md "Verdict").

A closure's result holds only when it is `True` (or numpy's `True`, from comparing numpy
numbers); `False` (or numpy's) violates; anything else (NaN, a string, a number, None) is an
evaluation error, never read by truthiness, and blocks.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ir.predicate.errors import EvaluationError

_NP_BOOL = np.bool_


def holds(r: Any) -> bool:
    """True only for a real true verdict (True or numpy's True)."""
    return r is True or (r.__class__ is _NP_BOOL and bool(r))


def as_verdict(r: Any) -> Any:
    """A monitor's result as True/False (a numpy bool counts), or unchanged when it is not a
    boolean verdict."""
    return bool(r) if r.__class__ is _NP_BOOL else r


def not_a_verdict(r: Any) -> EvaluationError:
    """The error of a monitor whose result is not a real bool: it blocks."""
    return EvaluationError(f"the monitor returned {r!r} ({type(r).__name__}), not a boolean verdict")
