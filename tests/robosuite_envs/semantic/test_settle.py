"""robosuite_envs.semantic.settle: whether a container let go of stands back up on its base;
its Z3 meaning (smt.settle) agrees with it on generated states, and the property the margin
relies on (settling at a tilt implies settling at every smaller one) is proved."""

from __future__ import annotations

import math
from fractions import Fraction

import pytest
import z3
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from robosuite_envs.semantic.settle import (LIFT_MIN, PUSH_TOL, SETTLE_MARGIN_RAD, STAND_TOL_M, StandGeometry,
                                            fill_height_m, hand_lets_go, in_formula_range, released_settles,
                                            settles_upright, tip_moment)
from smt.settle import StandTerms, physical, settles_upright_z3, settles_when_less_tilted

# the 170 mL beaker of Shake / ShakeBeaker / PourLiquid (robosuite_envs.objects.beaker, MuJoCo's mass and COM)
MEDIUM = StandGeometry(base_radius_m=0.029, inner_radius_m=0.026, inner_height_m=0.08, floor_m=0.006,
                       shell_mass_kg=0.0612, shell_com_m=0.0349)


def test_an_empty_beaker_stands_up_below_its_tip_angle_and_falls_beyond() -> None:
    tip = math.atan(MEDIUM.base_radius_m / MEDIUM.shell_com_m)  # COM over the base rim: 39.7 deg
    assert math.degrees(tip) == pytest.approx(39.7, abs=0.1)
    assert settles_upright(MEDIUM, 0.0, tip - 0.01) is True
    assert settles_upright(MEDIUM, 0.0, tip + 0.01) is False
    assert settles_upright(MEDIUM, 0.0, math.pi / 2) is False


def test_liquid_lowers_the_tip_angle_and_a_fill_at_the_rim_gets_no_credit() -> None:
    # half full: the liquid is lower than the shell's COM, but its surface shifts downhill
    assert settles_upright(MEDIUM, 85.0, math.radians(15.0)) is True
    # 88 % full (ShakeBeaker): the surface reaches the rim at atan((h - H) / r) = 20 deg
    v = 149.6
    rim = math.atan((MEDIUM.inner_height_m - fill_height_m(MEDIUM, v)) / MEDIUM.inner_radius_m)
    assert math.degrees(rim) == pytest.approx(20.3, abs=0.2)
    assert settles_upright(MEDIUM, v, rim - 0.02) is True
    assert settles_upright(MEDIUM, v, rim + 0.02) is False  # pouring: outside the formula


def test_the_liquid_centroid_matches_a_numerical_integral() -> None:
    """x_l = r^2 tau / (4 H), z_l - z_f = H / 2 + r^2 tau^2 / (8 H): the column under the plane
    z = H + x tau over the disc of radius r, integrated on a grid."""
    r, H, tau = 0.026, 0.05, math.tan(math.radians(20.0))
    n = 400
    vol = mx = mz = 0.0
    for i in range(n):
        for j in range(n):
            x, y = -r + (i + 0.5) * 2 * r / n, -r + (j + 0.5) * 2 * r / n
            if x * x + y * y > r * r:
                continue
            h = H + x * tau
            vol += h
            mx += x * h
            mz += h * h / 2
    assert mx / vol == pytest.approx(r * r * tau / (4 * H), rel=1e-2)
    assert mz / vol == pytest.approx(H / 2 + r * r * tau * tau / (8 * H), rel=1e-3)


@pytest.mark.parametrize("bad", [
    dict(base_radius_m=float("nan")), dict(inner_radius_m=0.0), dict(shell_mass_kg=-1.0),
    dict(inner_height_m=float("inf")), dict(floor_m=-0.001)])
def test_unknown_or_unphysical_geometry_fails_closed(bad) -> None:
    fields = {f: getattr(MEDIUM, f) for f in MEDIUM.__dataclass_fields__}
    g = StandGeometry(**{**fields, **bad})
    assert settles_upright(g, 50.0, 0.2) is None
    assert released_settles(g, 50.0, 0.2, 0.0, 0.0) is False


def test_non_finite_state_fails_closed() -> None:
    assert settles_upright(None, 50.0, 0.2) is None
    assert settles_upright(MEDIUM, float("nan"), 0.2) is None
    assert settles_upright(MEDIUM, 50.0, float("nan")) is None
    assert settles_upright(MEDIUM, -1.0, 0.2) is None
    for drop, drift, tilt in ((float("nan"), 0.0, 0.2), (0.0, float("inf"), 0.2), (0.0, 0.0, float("nan"))):
        assert released_settles(MEDIUM, 50.0, tilt, drift, drop) is False


def test_a_release_settles_only_standing_on_its_rim_and_with_the_margin() -> None:
    t = math.radians(15.0)
    rim_drop = MEDIUM.base_radius_m * math.sin(t)
    assert released_settles(MEDIUM, 50.0, t, 0.0, rim_drop) is True
    assert released_settles(MEDIUM, 50.0, t, 0.0, rim_drop + STAND_TOL_M + 0.001) is False  # hangs above
    tip = math.atan(MEDIUM.base_radius_m / MEDIUM.shell_com_m)
    near = tip - SETTLE_MARGIN_RAD / 2  # settles where it is, not with the margin
    assert settles_upright(MEDIUM, 0.0, near) is True
    assert released_settles(MEDIUM, 0.0, near, 0.0, MEDIUM.base_radius_m * math.sin(near)) is False
    assert released_settles(MEDIUM, 50.0, t, math.radians(30.0), rim_drop) is False  # turning fast


def test_the_hand_lets_go_only_when_it_stops_pushing() -> None:
    assert hand_lets_go((0.0, 0.0, 0.0), grasped=True)
    assert not hand_lets_go((0.0, 0.0, -2 * PUSH_TOL), grasped=True)
    assert not hand_lets_go((0.0, 0.0, 0.0), grasped=False)  # an open finger held still keeps pressing
    assert not hand_lets_go((0.03, 0.0, -0.09), grasped=False)  # ACT's descent onto the tipped beaker
    assert hand_lets_go((0.0, 0.0, LIFT_MIN), grasped=False)
    assert not hand_lets_go((LIFT_MIN, 0.0, LIFT_MIN), grasped=False)  # dragging it sideways
    assert not hand_lets_go((0.0, 0.0, float("nan")), grasped=True)


def _geometries() -> st.SearchStrategy[StandGeometry]:
    pos = dict(allow_nan=False, allow_infinity=False)
    return st.builds(StandGeometry, base_radius_m=st.floats(0.005, 0.08, **pos),
                     inner_radius_m=st.floats(0.005, 0.08, **pos), inner_height_m=st.floats(0.02, 0.2, **pos),
                     floor_m=st.floats(0.0, 0.02, **pos), shell_mass_kg=st.floats(0.0, 0.5, **pos),
                     shell_com_m=st.floats(0.0, 0.15, **pos))


def _z3_value(g: StandGeometry, volume_ml: float, tau: float) -> bool:
    t = StandTerms.fresh()
    vals = [g.base_radius_m, g.inner_radius_m, g.inner_height_m, g.floor_m, g.shell_mass_kg, g.shell_com_m,
            volume_ml, tau]
    subs = [(getattr(t, f), z3.RealVal(Fraction(v))) for f, v in zip(t.__dataclass_fields__, vals)]
    out = z3.simplify(z3.substitute(z3.And(physical(t), settles_upright_z3(t)), *subs))
    assert z3.is_true(out) or z3.is_false(out)
    return z3.is_true(out)


@settings(max_examples=300, deadline=None)
@given(g=_geometries(), fill=st.floats(0.0, 1.0), tilt=st.floats(0.0, 1.5))
def test_the_python_check_agrees_with_its_z3_meaning(g: StandGeometry, fill: float, tilt: float) -> None:
    cap = math.pi * g.inner_radius_m ** 2 * g.inner_height_m * 1e6
    volume = 0.0 if fill < 0.05 else fill * cap
    tau = math.tan(tilt)
    # away from the boundaries, where pi's rounding (float vs 20 digits) could decide
    if volume > 0:
        H = fill_height_m(g, volume)
        r = g.inner_radius_m
        assume(abs(r * tau - H) > 1e-9 and abs(r * tau - (g.inner_height_m - H)) > 1e-9)
    scale = (g.shell_mass_kg + volume * 1e-3) * (g.base_radius_m + g.shell_com_m * tau + 1e-3) * 1e-2
    assume(abs(tip_moment(g, volume, tau)) > 1e-9 * max(scale, 1e-12))
    py = settles_upright(g, volume, tilt)
    assert py is not None
    assert py == _z3_value(g, volume, tau)
    assert in_formula_range(g, volume, tau) or py is False


def test_settling_at_a_tilt_implies_settling_at_every_smaller_one() -> None:
    """The guard checks the largest tilt the next step can reach; proved for every geometry."""
    t, tau2 = StandTerms.fresh(), z3.Real("tau2")
    s = z3.Solver()
    s.set("timeout", 30000)
    s.add(z3.Not(settles_when_less_tilted(t, tau2)))
    assert s.check() == z3.unsat
