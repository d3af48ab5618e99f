"""velocity_limit: commanded end-effector speed (m/s) and tilt rate (deg/s). Repair (modify):
clamp `action.speed_m_s` (else `action.tilt_rate_deg_s`) to the largest value in [0, proposed]
that satisfies the predicate."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class VelocityLimit(Monitor):
    CONSTRAINT_TYPE = ConstraintType.VELOCITY_LIMIT
    REPAIR_MODE = "reduce"
