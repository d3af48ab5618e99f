"""sequence_constraint: steps that must be done first (`done('step')`), checked on the
pre-state only: an action never satisfies its own precondition. No repair."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class SequenceCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.SEQUENCE_CONSTRAINT
    REPAIR_MODE = "reduce"
