"""ventilation_requirement: fume hood running, face velocity (m/s) and sash height (m).
Checked before and after the action (closing the sash is judged on the state it leads to).
No repair."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class VentilationCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.VENTILATION_REQUIREMENT
    REPAIR_MODE = "reduce"
