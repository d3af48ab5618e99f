"""waste_handling: waste goes to the right stream (`dest.kind == 'waste_halogenated'`,
`dest.is_waste`, what `src` contains). No repair: a wrong stream is blocked."""

from __future__ import annotations

from ir.enums import ConstraintType
from shield.monitors.base import Monitor


class WasteCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.WASTE_HANDLING
    REPAIR_MODE = "reduce"
