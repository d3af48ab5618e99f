"""The pour expert's tilt waits for the aim (`skills._aim_holds`): near and past the source's
pour angle it only tilts further while the spout is over the receiver's mouth."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from robosuite_envs.catalog import make, make_expert
from robosuite_envs.chemistry.pour import PourGeometry, pour_angle_rad
from robosuite_envs.experts.base import R_DOWN, rot_x
from robosuite_envs.experts.skills import AIM_FRACTION, PREPOUR_RAD, aim_tolerance, pour_into

R = 0.026
GEOM = PourGeometry(R, 0.08, R)
CAP = float(np.pi * R * R * 0.08 * 1e6)


def _fake_env(fill: float, spout_off_m: float) -> SimpleNamespace:
    """Upright source (spout at its mouth - r y), its spout `spout_off_m` off the receiver's
    mouth in x; the source holds `fill` of its capacity."""
    dest_mouth = np.array([0.0, -0.1, 0.95])
    src_mouth = dest_mouth + np.array([spout_off_m, R, 0.12])
    sites = {"src_mouth": src_mouth, "dest_mouth": dest_mouth}
    obj = SimpleNamespace(naming_prefix="src_", pour_geometry=GEOM, half_height=0.05)
    dest = SimpleNamespace(naming_prefix="dest_", pour_geometry=GEOM, half_height=0.05)
    return SimpleNamespace(
        lab_objects={"src": obj, "dest": dest}, site_pos=lambda n: sites[n].copy(),
        body_mat=lambda n: np.eye(3), tilt=lambda n: 0.0, eef_pos=src_mouth - np.array([0.0, 0.0, 0.03]),
        chem=SimpleNamespace(containers={"src": SimpleNamespace(volume_ml=fill * CAP, capacity_ml=CAP)}),
        sites=sites)


def _thetas(env: SimpleNamespace, steps: int) -> list[float]:
    """The tilt phase's commanded roll (rad) over `steps` calls of its target."""
    tilt = next(p for p in pour_into(env, "src", "dest") if p.name == "tilt")
    out = []
    for _ in range(steps):
        rot = tilt.target().rot @ R_DOWN.T  # = rot_x(theta)
        out.append(float(np.arctan2(rot[2, 1], rot[1, 1])))
    return out


def test_near_the_pour_angle_the_tilt_waits_while_the_spout_is_off_the_receiver() -> None:
    env = _fake_env(0.98, spout_off_m=0.6 * R)  # nearly full: pours at a few degrees
    assert pour_angle_rad(0.98 * CAP, CAP, GEOM) < PREPOUR_RAD
    assert _thetas(env, 5) == [0.0] * 5


def test_the_tilt_advances_once_the_spout_is_over_the_receiver() -> None:
    env = _fake_env(0.98, spout_off_m=0.6 * R)
    tilt = next(p for p in pour_into(env, "src", "dest", ramp=0.08) if p.name == "tilt")
    tilt.target()
    env.sites["src_mouth"][0] = 0.2 * R  # within AIM_FRACTION of the mouth radius
    rot = tilt.target().rot
    assert np.allclose(rot, rot_x(0.08) @ R_DOWN)


def test_far_below_the_pour_angle_the_tilt_does_not_wait() -> None:
    env = _fake_env(0.3, spout_off_m=0.9 * R)  # a third full: pours past 60 degrees
    th = _thetas(env, 4)
    assert np.allclose(th, [0.08, 0.16, 0.24, 0.32])


def test_the_aim_tolerance_is_a_share_of_the_receivers_mouth() -> None:
    env = _fake_env(0.5, 0.0)
    assert aim_tolerance(env, "dest") == AIM_FRACTION * R
    assert 0.0 < aim_tolerance(env, None) < R


def test_the_pour_expert_lands_every_portion_well_inside_the_receiver() -> None:
    """PourLiquid, episode seed 1008 (receiver 19 cm from the source, 70 % full): before the
    wait the wrist's roll dragged the spout 1.4 mouth radii off and 7.7 mL were spilt."""
    env = make("PourLiquid")
    try:
        env.set_seed(1008)
        env.reset()
        ex = make_expert("PourLiquid", env)
        ex.reset()
        layer, worst, ok = env.layer, 0.0, False
        r_dest = layer.containers[env.DEST].geom.mouth_radius_m
        for _ in range(env.horizon):
            env.step(ex.act())
            for p in layer.last_pours:
                d = env.site_pos(env.lab_objects[env.DEST].naming_prefix + "mouth")
                worst = max(worst, float(np.hypot(*(p.spout[:2] - d[:2]))) / r_dest)
            ok = bool(env._check_success())
            if ok:
                break
        assert ok
        assert env.chem.spilled_ml < 0.05
        assert worst < 0.6, f"the spout was {worst:.2f} mouth radii off the receiver's centre"
    finally:
        env.close()
