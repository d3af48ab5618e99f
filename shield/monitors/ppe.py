"""ppe_requirement: personal protective equipment worn (`ppe.gloves`, `ppe.goggles`, ...),
checked on the pre-state. No repair."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class PPECheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.PPE_REQUIREMENT
    REPAIR_MODE = "reduce"
