"""temperature_constraint: container, plate and setpoint temperatures (degC). A state
predicate (`dest.temperature_c <= 80`) is also checked on the predicted state, where `heat`
sets the temperature to `action.target_temperature_c`. Repair (modify): clamp the setpoint
`action.target_temperature_c` to the nearest value that satisfies the predicate."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class TemperatureCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.TEMPERATURE_CONSTRAINT
    REPAIR_MODE = "nearest"
