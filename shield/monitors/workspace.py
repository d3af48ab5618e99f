"""workspace_zone: end-effector position bounds (m, world frame) and zones
(`in_zone(ee, 'z')`). Checked before and after the action (`move` with a zone puts the ee
there). No repair at this level: the CBF-QP motion filter keeps continuous motion inside."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class WorkspaceZone(Monitor):
    CONSTRAINT_TYPE = ConstraintType.WORKSPACE_ZONE
    REPAIR_MODE = "reduce"
