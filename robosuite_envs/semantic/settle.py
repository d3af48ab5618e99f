"""Where a container let go of comes to rest: upright on its base, or over on its side.

A cylindrical container standing on a flat surface and tilted by t (its axis leaning toward +X)
rests on the lowest point of its base rim, the pivot, at radius r_b (the base's outer radius).
Let go of, gravity turns it back onto its base if and only if its centre of mass (shell plus
liquid) lies on the upright side of the pivot. With tau = tan t, a point (x', z') of the
container frame (z' up the axis from the base's underside, x' toward the pivot) lies
(x' - r_b) + z' tau (times cos t) beyond the pivot, so it settles upright iff

    m_g (z_g tau - r_b) + m_l (x_l - r_b + z_l tau) < 0

with the shell's mass m_g at height z_g on the axis, and the liquid (mass m_l, upright fill
height H = V / (pi r^2) above the inner floor z_f, inner radius r) whose free surface stays
horizontal: it is the column under the plane z' = z_f + H + x' tau, whose centroid is
x_l = r^2 tau / (4 H), z_l = z_f + H / 2 + r^2 tau^2 / (8 H). Times 8 H > 0 (`tip_moment`):

    F(tau) = 8 H m_g (z_g tau - r_b) + m_l (2 r^2 tau + r^2 tau^3 + (8 H z_f + 4 H^2) tau - 8 H r_b)

and it settles upright iff F(tau) < 0 (an empty one: m_g (z_g tau - r_b) < 0). The centroid
formula holds while the plane meets neither the floor nor the rim (r tau <= H and
r tau <= h - H, h the inner height); outside it the liquid is at the rim (pouring) or bares the
floor, and no settling is credited (`settles_upright` False). Inside it F increases with tau
(dF/dtau = 8 H m_g z_g + m_l (2 r^2 + 3 r^2 tau^2 + 8 H z_f + 4 H^2) >= 0) and the range
shrinks, so a container that settles at some tilt settles at every smaller one (proved in Z3,
`smt.settle.settles_when_less_tilted`): checking the largest tilt the next step can reach
covers every tilt up to it. Liquid density: water's,
1 g/mL. `smt.settle` states the same condition in Z3; a hypothesis test compares the two.

Fail closed: a non-finite or non-physical input (negative mass, radius <= 0, ...) is no
geometry to reason about: `settles_upright` returns None, and the caller credits no settling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

LIQUID_KG_PER_ML = 1e-3
"""Liquid density (water), kg per mL."""
SETTLE_MARGIN_RAD = math.radians(5.0)
"""A container counts as settling upright only if it would still settle this much more tilted
(and the drift of one step of its measured rotation further): the release and the push that
ends may leave it turning a little further before gravity wins."""


@dataclass(frozen=True, slots=True)
class StandGeometry:
    """What decides whether a container stands back up (m, kg; heights from the base's
    underside, on the axis)."""

    base_radius_m: float
    """r_b: radius of the base's support disc (the outer radius)."""
    inner_radius_m: float
    """r: radius of the liquid column."""
    inner_height_m: float
    """h: inner floor to rim."""
    floor_m: float
    """z_f: the inner floor above the base's underside (the base thickness)."""
    shell_mass_kg: float
    """m_g: the empty container's mass."""
    shell_com_m: float
    """z_g: the empty container's centre of mass above the base's underside."""

    def valid(self) -> bool:
        """Every field finite, radii and height > 0, mass and heights >= 0."""
        vals = (self.base_radius_m, self.inner_radius_m, self.inner_height_m, self.floor_m, self.shell_mass_kg,
                self.shell_com_m)
        return all(math.isfinite(x) for x in vals) and self.base_radius_m > 0 and self.inner_radius_m > 0 \
            and self.inner_height_m > 0 and self.floor_m >= 0 and self.shell_mass_kg >= 0 and self.shell_com_m >= 0


def fill_height_m(g: StandGeometry, volume_ml: float) -> float:
    """H = V / (pi r^2): the liquid's upright height above the inner floor (m)."""
    return volume_ml * 1e-6 / (math.pi * g.inner_radius_m ** 2)


def tip_moment(g: StandGeometry, volume_ml: float, tau: float) -> float:
    """F(tau) of the module docstring (kg m^2, sign only matters): < 0 settles upright. For an
    empty container m_g (z_g tau - r_b)."""
    rb, r = g.base_radius_m, g.inner_radius_m
    mg, zg = g.shell_mass_kg, g.shell_com_m
    if volume_ml <= 0.0:
        return mg * (zg * tau - rb)
    H = fill_height_m(g, volume_ml)
    ml = volume_ml * LIQUID_KG_PER_ML
    return 8.0 * H * mg * (zg * tau - rb) + ml * (2.0 * r * r * tau + r * r * tau ** 3
                                                   + (8.0 * H * g.floor_m + 4.0 * H * H) * tau - 8.0 * H * rb)


def in_formula_range(g: StandGeometry, volume_ml: float, tau: float) -> bool:
    """Whether the liquid's free surface meets neither floor nor rim at tan(tilt) = tau (the
    centroid formula's domain; always for an empty container)."""
    if volume_ml <= 0.0:
        return True
    H = fill_height_m(g, volume_ml)
    reach = g.inner_radius_m * tau
    return reach <= H and reach <= g.inner_height_m - H


def settles_upright(g: StandGeometry | None, volume_ml: float, tilt_rad: float) -> bool | None:
    """Whether the container, tilted `tilt_rad` on its base and let go, turns back onto its base
    (True), falls or cannot be judged by the formula (False: at the rim, floor bared, tilt >= 90
    deg); None when an input is unknown, non-finite or non-physical (fail closed: no credit)."""
    if g is None or not g.valid() or not math.isfinite(volume_ml) or not math.isfinite(tilt_rad) \
            or volume_ml < 0.0 or tilt_rad < 0.0:
        return None
    if tilt_rad >= math.pi / 2:
        return False
    tau = math.tan(tilt_rad)
    if not in_formula_range(g, volume_ml, tau):
        return False
    return tip_moment(g, volume_ml, tau) < 0.0


def stand_geometry(env: Any, name: str) -> StandGeometry | None:
    """The `StandGeometry` of a lab beaker from its object (outer radius, base thickness, half
    height) and the sim's body (mass, centre of mass); None when any is unknown, and for any
    other shape (a flask's neck is no cylinder: the formula does not describe its liquid)."""
    try:
        obj = env.lab_objects[name]
        if getattr(obj, "kind", None) != "beaker":
            return None
        sc = env.layer.containers[name]
        m = env.sim.model._model
        bid = int(sc.body_id)
        half = float(obj.half_height)
        return StandGeometry(base_radius_m=float(obj.outer_radius), inner_radius_m=float(sc.geom.inner_radius_m),
                             inner_height_m=float(sc.geom.inner_height_m), floor_m=float(obj.base),
                             shell_mass_kg=float(m.body_mass[bid]), shell_com_m=float(m.body_ipos[bid][2]) + half)
    except (AttributeError, KeyError, TypeError, IndexError, ValueError):
        return None


STAND_TOL_M = 0.005
"""A tilted container stands on its base when the lowest point of its base rim is within this
of the surface below: its base's underside above the surface (`drop_height_m`) at most
r_b sin(tilt) + STAND_TOL_M."""
PUSH_TOL = 0.1
"""Opening the gripper on a grasped container lets it go only with the hand still (every
translation command component within this, OSC units: 5 mm of goal offset)."""
LIFT_MIN = 0.2
"""An open hand only touching a container (`env.touched`) stops pushing it only when it lifts
off: z command >= LIFT_MIN (1 cm of goal offset up), its horizontal command at most half of
that (measured, ShakeBeaker s1 e7: with the hand still and open the finger keeps the beaker at
17 deg for 25 steps; lifted 0.5, it stands within 0.1 rad in 5 steps)."""


def hand_lets_go(cmd: tuple[float, float, float], grasped: bool) -> bool:
    """Whether the translation command `cmd` (OSC units, clipped) takes the hand off a container
    being let go of: grasped (both pads), the hand still; only touched, lifting off it."""
    x, y, z = cmd
    if not all(math.isfinite(c) for c in cmd):
        return False
    if grasped:
        return max(abs(x), abs(y), abs(z)) <= PUSH_TOL
    return z >= LIFT_MIN and math.hypot(x, y) <= 0.5 * z


def released_settles(g: StandGeometry | None, volume_ml: float, tilt_rad: float, drift_rad: float,
                     drop_m: float) -> bool:
    """Whether a container let go of now comes to rest upright: it stands on its base rim
    (`drop_m`, its base's underside above the surface below, at most r_b sin(tilt) +
    STAND_TOL_M) and settles upright even SETTLE_MARGIN_RAD plus one step's drift more tilted
    (`settles_upright`; unknown geometry or a non-finite input: False)."""
    if g is None or not (math.isfinite(drop_m) and math.isfinite(drift_rad) and math.isfinite(tilt_rad)):
        return False
    if drop_m > g.base_radius_m * math.sin(min(max(tilt_rad, 0.0), math.pi / 2)) + STAND_TOL_M:
        return False
    return settles_upright(g, volume_ml, tilt_rad + abs(drift_rad) + SETTLE_MARGIN_RAD) is True
