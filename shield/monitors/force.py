"""force_limit: commanded contact / grip force (N). Repair (modify): clamp `action.force_n`
to the largest value in [0, proposed] that satisfies the predicate."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class ForceLimit(Monitor):
    CONSTRAINT_TYPE = ConstraintType.FORCE_LIMIT
    REPAIR_MODE = "reduce"
