"""robosuite's OSC_POSE command scaling, shared by the experts, the semantic abstraction and
the policy layer: a unit command moves the controller's goal by POS_SCALE (m) and turns it by
ROT_SCALE (rad, axis-angle) per control step (the controller's output_max)."""

from __future__ import annotations

POS_SCALE = 0.05
"""m of goal translation per unit of a[:3]."""
ROT_SCALE = 0.5
"""rad of goal rotation per unit of a[3:6]."""
OSC_TRACKING = 0.2
"""Fraction of the commanded per-step displacement the OSC (kp 150, critically damped)
achieves within one 20 Hz step (measured on the experts' saturated moves: ~0.2)."""
