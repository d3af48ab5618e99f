"""equipment_check: device status before use (centrifuge balanced and lid closed, hot plate
state, container material). Checked before and in the predicted state after the action (so
`press` of a device is judged on the state it leads to). No repair: a violation blocks."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class EquipmentCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.EQUIPMENT_CHECK
    REPAIR_MODE = "reduce"
