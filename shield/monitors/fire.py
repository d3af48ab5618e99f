"""fire_safety: flammables near heat or ignition (`contains(held, 'class:flammable')`,
`hotplate.on`). Checked before and in the predicted state after the action, so heating a
flammable is caught even while the plate is still off. No repair."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class FireSafetyCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.FIRE_SAFETY
    REPAIR_MODE = "reduce"
