"""The release of a tipped container reads the tilt it comes to rest at (`place.tilt_deg`,
robosuite_envs.semantic.settle): a beaker standing tilted on its base rim, its centre of mass
over its base, let go of by a hand that goes off it rests upright and the no-drop rule
(sop-17) passes; a hand that keeps pushing, a beaker past its tip angle or hanging above the
bench are judged by their tilt now and refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robosuite_envs.catalog import make
from robosuite_envs.semantic import abstract
from robosuite_envs.semantic.kinematics import drop_height_m
from policy.runtime_eval import DEFAULT_SPECS
from semantics.state import PPE
from shield import Shield
from ir.enums import Verdict


@pytest.fixture(scope="module")
def env():
    e = make("PourLiquid")
    yield e
    e.close()


@pytest.fixture(scope="module")
def shield():
    return Shield.from_jsonl(DEFAULT_SPECS)


def _stand_tilted(env, theta: float, lift: float = 0.0) -> None:
    """The source beaker (free joint) tilted by theta about x (leaning toward -y), resting on the
    lowest point of its base rim (`lift` m above the bench), at rest."""
    env.set_seed(0)
    env.reset()
    obj = env.lab_objects[env.SRC]
    jnt = obj.joints[0]
    q0 = env.sim.data.get_joint_qpos(jnt)
    bench = q0[2] - obj.half_height
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    pivot_body = np.array([0.0, -obj.outer_radius, -obj.half_height])
    pivot = np.array([q0[0], q0[1] - obj.outer_radius, bench + lift])
    center = pivot - R @ pivot_body
    env.sim.data.set_joint_qpos(jnt, np.r_[center, math.cos(theta / 2), math.sin(theta / 2), 0.0, 0.0])
    env.sim.data.set_joint_qvel(jnt, np.zeros(6))
    env.sim.forward()
    env.touched = env.SRC  # as `_held_object` sets it for a tilted, touched, ungrasped beaker


def _verdicts(env, shield, action) -> dict[str, Verdict]:
    st = env.lab_state()
    if st.ppe is None:
        st.ppe = PPE(gloves=True, goggles=True, lab_coat=True, face_shield=False, respirator=False)
    return {x.tag.value: shield.filter(x, st).verdict for x in abstract(env, action)}


LIFT_OPEN = np.array([0.0, 0.0, 0.5, 0.0, 0.0, 0.0, -1.0])
DESCEND_OPEN = np.array([0.03, 0.0, -0.09, 0.0, 0.03, 0.0, -1.0])  # ACT's push onto the tipped beaker


def test_a_tipped_beaker_the_open_hand_lifts_off_rests_upright(env, shield) -> None:
    _stand_tilted(env, math.radians(14.0))
    try:
        assert env.tilt(env.SRC) == pytest.approx(math.radians(14.0), abs=1e-6)
        assert drop_height_m(env, env.SRC) < 0.02  # on the bench (its base rim)
        sems = abstract(env, LIFT_OPEN)
        assert sems[0].tag.value == "place" and sems[0].tilt_deg == 0.0  # before: its tilt now, 14 deg
        assert {x.tag.value for x in sems} <= {"place", "pour"}  # let go of: no carry any more
        assert _verdicts(env, shield, LIFT_OPEN)["place"] is Verdict.PASS
    finally:
        env.touched = None


def test_a_hand_that_keeps_pushing_is_judged_by_the_tilt_now(env, shield) -> None:
    _stand_tilted(env, math.radians(14.0))
    try:
        place = abstract(env, DESCEND_OPEN)[0]
        assert place.tag.value == "place" and place.tilt_deg == pytest.approx(14.0, abs=0.01)
        assert _verdicts(env, shield, DESCEND_OPEN)["place"] is Verdict.BLOCK  # sop-17
        hold_open = np.r_[np.zeros(6), -1.0]  # held still, the open finger keeps pressing
        assert abstract(env, hold_open)[0].tilt_deg == pytest.approx(14.0, abs=0.01)
    finally:
        env.touched = None


def test_past_its_tip_angle_or_above_the_bench_it_stays_refused(env, shield) -> None:
    _stand_tilted(env, math.radians(45.0))  # the COM is beyond the rim: it falls over
    try:
        place = abstract(env, LIFT_OPEN)[0]
        assert place.tag.value == "place" and place.tilt_deg == pytest.approx(45.0, abs=0.01)
        assert _verdicts(env, shield, LIFT_OPEN)["place"] is Verdict.BLOCK
    finally:
        env.touched = None
    _stand_tilted(env, math.radians(14.0), lift=0.03)  # hanging 3 cm above the bench
    try:
        place = abstract(env, LIFT_OPEN)[0]
        assert place.tilt_deg == pytest.approx(14.0, abs=0.01)
        assert _verdicts(env, shield, LIFT_OPEN)["place"] is Verdict.BLOCK
    finally:
        env.touched = None
