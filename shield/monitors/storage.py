"""storage_constraint: where and with what a container may be stored (`in_zone(src, 'z')`,
what it contains, its kind). Checked before and in the predicted state after the action
(`store` with a zone puts src there). No repair."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class StorageCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.STORAGE_CONSTRAINT
    REPAIR_MODE = "reduce"
