"""spill_prevention: lids, tilt rates (deg/s), transport speeds (m/s) and fill levels.
Repair (modify): reduce `action.tilt_rate_deg_s`, else `action.speed_m_s`, else
`action.volume_ml` to the largest value in [0, proposed] that satisfies the predicate."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class SpillCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.SPILL_PREVENTION
    REPAIR_MODE = "reduce"
