"""exposure_limit: airborne concentrations (`air_ppm('CAS')`, ppm) and the protection that
goes with them, checked on the pre-state (actions do not change air readings in the effect
model). No repair."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class ExposureCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.EXPOSURE_LIMIT
    REPAIR_MODE = "reduce"
