"""One detector per semantic event: each reads a `StepView` and returns its semantic action,
or None when its event does not happen this step (mink-Task style: small, independent, and
listed in order of relevance).

Container in hand (`StepView.carried`): `Release` (place), `HeatViaPlate` (heat), `Pour`
(pour/dispose, flowing or approaching), `Shake`, `Clean`, `Transport` (a carry that is no
pour). Hinge handle in hand: `Hinge` (open/close). Otherwise: `Press` (one per button),
`Grasp` (pick), `Move`.
"""

from __future__ import annotations

import math
from typing import Protocol, cast

import numpy as np

from ir.enums import ActionTag
from robosuite_envs.chemistry.layer import Fixture
from robosuite_envs.osc import OSC_TRACKING
from robosuite_envs.semantic.kinematics import Vec3, drop_height_m, tilt_of
from robosuite_envs.semantic.view import RELEASE_GRIP, ButtonTask, HingeTask, StepView
from semantics.action import SemanticAction

GRASP_RADIUS_M = 0.03
PRESS_REACH_M = 0.03
"""A descending end effector within 3 cm of a button's top (horizontally, and above it by at
most that) is pressing it."""
HINGE_CLOSED_RAD = 0.1
"""In a closing task, a lid open more than this is being closed whatever the motion."""


class Detector(Protocol):
    def detect(self, v: StepView) -> SemanticAction | None: ...


WHEN = ("release", "pouring", "not pouring", "grasp")
"""The situations a detector may declare (class attribute `when`) as the only ones it can fire
in: its own first test returns None outside them, so `robosuite_envs.semantic.detectors_for`
leaves it out there (same result, fewer calls): "release" (the gripper opens: grip <
RELEASE_GRIP), "pouring" / "not pouring" (`PourForecast.pouring` of the container in hand),
"grasp" (the empty gripper closes)."""


class Release:
    """`place`: opening the gripper on the container in hand, with how far it falls
    (`drop_height_m`: its base above the surface below after the step, a grasped container
    following the tracked part of the commanded vertical motion, OSC_TRACKING dp_z, since the
    fingers need several steps to open (8 measured on the HeatLiquid expert): a release while
    lifting is judged where the lift takes it; left out when nothing is below, so a rule
    reading it blocks) and the tilt
    it comes to rest at (`tilt_deg`, the tilt after the action: 0 when it settles upright on
    its base, `StepView.settles`; else its tilt now). The SOP's no-drop rule reads both."""

    when = "release"

    def detect(self, v: StepView) -> SemanticAction | None:
        if not v.grip < RELEASE_GRIP:
            return None
        f = v.carried
        assert f is not None  # the carried group runs only with a container in hand
        drop = drop_height_m(v.env, f.name)
        if v.env.held == f.name:  # grasped: it follows the hand this step (the fingers take several to open)
            drop = max(0.0, drop + OSC_TRACKING * v.dp[2])
        tilt = 0.0 if v.settles else round(math.degrees(tilt_of(float(f.up_now[2]))), 3)
        return SemanticAction(ActionTag.PLACE, src=f.name, zone=v.layer.chem.containers[f.name].location,
                              speed_m_s=v.speed, tilt_deg=tilt,
                              drop_height_m=round(drop, 4) if math.isfinite(drop) else None)


class HeatViaPlate:
    """`heat`: letting go of a container on a hot plate that is on heats it to the setpoint."""

    when = "release"

    def detect(self, v: StepView) -> SemanticAction | None:
        if not v.grip < RELEASE_GRIP:
            return None
        f = v.carried
        assert f is not None  # the carried group runs only with a container in hand
        chem = v.layer.chem
        hp = chem.hotplate
        if chem.containers[f.name].location != "hotplate" or hp is None or not hp.on:
            return None
        return SemanticAction(ActionTag.HEAT, src=f.name, dest=f.name, equipment="hotplate",
                              target_temperature_c=float(hp.setpoint_c))


class Pour:
    """`pour` (`dispose` into the sink or a waste container): the predicted outflow and where
    it lands, or, tilted over a receiver with nothing flowing yet, the pour's approach
    (volume 0)."""

    when = "pouring"

    def detect(self, v: StepView) -> SemanticAction | None:
        f = v.carried
        assert f is not None  # the carried group runs only with a container in hand
        chem = v.layer.chem
        if f.info.volume_ml > 0:
            into = f.info.dest
            dest = into if into not in (None, "sink") else None
            waste = into == "sink" or bool(dest and chem.containers[dest].is_waste)
            volume = round(f.info.volume_ml, 4)
        elif f.approach_to is not None:
            into = f.approach_to
            dest = None if into == "sink" else into
            waste = into == "sink" or chem.containers[into].is_waste
            volume = 0.0
        else:
            return None
        return SemanticAction(ActionTag.DISPOSE if waste else ActionTag.POUR, src=f.name, dest=dest,
                              volume_ml=volume, speed_m_s=v.speed, tilt_rate_deg_s=round(f.rate_deg_s, 3),
                              tilt_deg=f.tilt_deg, zone="sink" if into == "sink" else None)


class Shake:
    """`shake`: the container in hand, in a shaking task."""

    def detect(self, v: StepView) -> SemanticAction | None:
        f = v.carried
        assert f is not None  # the carried group runs only with a container in hand
        return SemanticAction(ActionTag.SHAKE, src=f.name, dest=f.name, speed_m_s=v.speed, tilt_deg=f.tilt_deg)


class Clean:
    """`clean`: the container in hand is at the sink (or its mouth will be in the basin)."""

    def detect(self, v: StepView) -> SemanticAction | None:
        f = v.carried
        assert f is not None  # the carried group runs only with a container in hand
        layer = v.layer
        if layer.chem.containers[f.name].location == "sink" or (
                layer.sink_zone is not None and _in_box(layer.sink_zone, f.mouth_next)):
            return SemanticAction(ActionTag.CLEAN, src=f.name, dest=f.name, zone="sink")
        return None


def _in_box(zone: Fixture, q: Vec3) -> bool:
    """`zone.contains(q)` (margin 0) in scalar comparisons (NaN: outside, as there)."""
    (l0, l1, l2), (h0, h1, h2) = zone.lo.tolist(), zone.hi.tolist()
    return l0 <= q[0] <= h0 and l1 <= q[1] <= h1 and l2 <= q[2] <= h2


class Transport:
    """`transport`: carrying the container in hand, when it is not pouring (a pour or its
    approach is no carry)."""

    when = "not pouring"

    def detect(self, v: StepView) -> SemanticAction | None:
        f = v.carried
        assert f is not None  # the carried group runs only with a container in hand
        if f.pouring:
            return None
        return SemanticAction(ActionTag.TRANSPORT, src=f.name, speed_m_s=v.speed,
                              tilt_rate_deg_s=round(f.rate_deg_s, 3), tilt_deg=f.tilt_deg)


class Hinge:
    """`open`/`close` of the hinged lid whose handle is in hand: by the commanded vertical
    motion (up opens); in a closing task, a lid still open past HINGE_CLOSED_RAD is closing."""

    def detect(self, v: StepView) -> SemanticAction | None:
        env = cast(HingeTask, v.env)
        up = v.dp[2] > 0
        if not env.GOAL_OPEN:
            up = not (v.dp[2] <= 0 or env.hinge() > HINGE_CLOSED_RAD)
        return SemanticAction(ActionTag.OPEN if up else ActionTag.CLOSE, equipment=v.in_hand, speed_m_s=v.speed)


class Press:
    """`press` of one button: descending onto its top (within PRESS_REACH_M)."""

    def __init__(self, button: str) -> None:
        self.button = button

    def detect(self, v: StepView) -> SemanticAction | None:
        top = cast(ButtonTask, v.env).button_top(self.button)
        p = np.array(v.p)
        if np.hypot(*(p[:2] - top[:2])) < PRESS_REACH_M and 0.0 <= p[2] - top[2] < PRESS_REACH_M and v.dp[2] < 0:
            return SemanticAction(ActionTag.PRESS, equipment=self.button, speed_m_s=v.speed, force_n=None)
        return None


class Grasp:
    """`pick`: closing the empty gripper on the first graspable object within reach
    (GRASP_RADIUS_M + 3 cm of its mouth, or of its main site)."""

    when = "grasp"

    def detect(self, v: StepView) -> SemanticAction | None:
        if not v.grip > 0 or v.in_hand is not None:
            return None
        env = v.env
        p = np.array(v.p)
        for n in env.graspables:
            obj = env.lab_objects[n]
            container = n in env.container_objs
            try:
                q = env.site_pos(obj.naming_prefix + ("mouth" if container else "main"))
            except Exception:
                q = env.body_pos(n)
            d = p - q
            if math.sqrt(d.dot(d)) < GRASP_RADIUS_M + 0.03:  # = np.linalg.norm(d), without its dispatch
                return SemanticAction(ActionTag.PICK, src=n if container else None,
                                      equipment=None if container else n, speed_m_s=v.speed)
        return None


class Move:
    """`move`: every free-hand step (the last, never empty, action)."""

    def detect(self, v: StepView) -> SemanticAction | None:
        return SemanticAction(ActionTag.MOVE, speed_m_s=v.speed)
