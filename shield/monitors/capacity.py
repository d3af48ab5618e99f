"""container_capacity: volumes (mL) and fill fractions, checked before and in the predicted
state after the action (a pour adds `action.volume_ml` to dest). Repair (modify): reduce
`action.volume_ml` to the largest volume in [0, proposed] that fits."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class ContainerCapacityCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.CONTAINER_CAPACITY
    REPAIR_MODE = "reduce"
