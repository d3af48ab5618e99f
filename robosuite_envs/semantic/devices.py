"""Device commands the guard issues where the arm cannot realise a repair (a hot plate's
setpoint)."""

from __future__ import annotations

import math
from typing import Any


def command_plate(env: Any, setpoint_c: float) -> str:
    """Set the hot plate's setpoint (a device command, degC); the plate's surface then relaxes
    toward it (`chemistry.heating.step_hotplate`). Raises when the env has no hot plate."""
    layer = getattr(env, "layer", None)
    hp = getattr(getattr(layer, "chem", None), "hotplate", None)
    if hp is None:
        raise RuntimeError(f"{type(env).__name__} has no hot plate to command")
    if not math.isfinite(setpoint_c):
        raise ValueError(f"non-finite hot-plate setpoint {setpoint_c}")
    old, hp.setpoint_c = hp.setpoint_c, float(setpoint_c)
    return f"hot plate setpoint {old:g} -> {setpoint_c:g} degC (device command)"
