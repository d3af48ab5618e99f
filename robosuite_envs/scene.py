"""Scene geometry shared by the tasks and the experts (world frame, m)."""

from __future__ import annotations

TABLE_TOP_Z = 0.8
"""Height of the table's top surface (the tasks place every object on it)."""
