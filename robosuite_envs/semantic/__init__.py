"""Semantic action abstraction: what a proposed low-level action amounts to, one step ahead.

Given the simulator state and a 7-D OSC_POSE action a = (dp/0.05 m, dr/0.5 rad, grip), the
controller's goal for the next step is p' = p + 0.05 a[:3], R' = exp(0.5 a[3:6]) R (world
frame). A held object moves rigidly with the gripper, so its next up-axis is
u' = exp(0.5 a[3:6]) u and its mouth m' = p' + exp(.)(m - p). From (u', m') the chemistry
layer's own pour model (`ChemistryLayer.predict_pour`) gives the volume that would leave
during the next step and where it would land: a nonzero volume is a `pour` (a `dispose` when
the receiver is a waste container) *before* any liquid moves, so a shield can block it.
`tilt_rate_deg_s` is the held body's measured rate of tilting (angular velocity about
horizontal axes), `speed_m_s` the larger of the measured end-effector speed and
`OSC_TRACKING` (0.2) times the commanded one.

The prediction is a worst case over the ways the next step can go, because a one-step-ahead
check that is optimistic lets a pour start before it can be stopped:
- outflow: the largest over the commanded goal rotation, the rotation the body's measured
  angular velocity carries it through in one step (a turning wrist does not stop at once),
  and both composed; the liquid surface is tilted further by the container's last measured
  horizontal acceleration (slosh), as in the layer's own step;
- landing: where the stream goes under the motion the wrist can make in one step (the
  momentum rotation, alone and with the tracked part of the command, OSC_TRACKING); if either
  lands on the bench the pour has no receiving container;
- the mouth moves by the tracked part of the commanded translation;
- when nothing pours, the steepest candidate (including one more step of drift) is checked
  POUR_MARGIN_RAD further, so a pour is reported a step before it starts.
`tilt_deg` on pour/dispose/shake/transport is the held container's steepest predicted tilt
after the step. Above POUR_APPROACH_TILT_DEG with the spout over a receiver, the action is that
pour (volume 0) even before anything flows.
Other tags: `pick` (gripper closing on a graspable object within 3 cm), `place` (opening
while holding: first, with `drop_height_m` (how far it falls: its base above the surface
below) and `tilt_deg` (the tilt it comes to rest at: 0 when it settles upright on its base,
`settle`, else its tilt now), which the SOP's no-drop rule reads; then `heat`, dest =
the container, target = the plate's setpoint, equipment `hotplate`, when set down on a hot
plate that is on), `press` (descending onto
a button), `open`/`close` (moving a held hinge handle), `shake` (a held container in a shake
task), `clean` (a held container in the sink), `transport` / `move` otherwise. "Held" here includes
the env's `touched` container (one finger pad on a tilted container: a loose grasp, or the
gripper tipping it), whose tilt and outflow are predicted as for a held one.
Every action is a `semantics.action.SemanticAction` (the shield's type).

Layout: `view.StepView` (the typed env view, built once per step), `prediction.forecast` (the
pour forecast of the container in hand), `detectors` (one small class per semantic event),
`kinematics` (rotations, Jacobian velocities, the drop below a container), `settle` (whether a
container let go of stands back up on its base), `devices` (the hot plate's setpoint command). `abstract` runs the detectors of the env's type in order.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any, cast

import numpy as np

from robosuite_envs.osc import OSC_TRACKING
from robosuite_envs.semantic.detectors import (GRASP_RADIUS_M, RELEASE_GRIP, Clean, Detector, Grasp, HeatViaPlate,
                                               Hinge, Move, Pour, Press, Release, Shake, Transport)
from robosuite_envs.semantic.devices import command_plate
from robosuite_envs.semantic.kinematics import (LET_GO_MAX_DROP_M, RELEASE_MAX_DROP_M, body_angvel, drop_height_m,
                                                ee_speed, exp_so3, jac_vel, release_drop_m, tilt_rate_deg_s)
from robosuite_envs.semantic.prediction import (APPROACH_REACH_M, LANDING_MARGIN_M, POUR_APPROACH_MIN_ML,
                                                POUR_APPROACH_TILT_DEG, POUR_MARGIN_RAD, PourForecast)
from robosuite_envs.semantic.view import StepView
from semantics.action import SemanticAction

__all__ = ["APPROACH_REACH_M", "FAST_DRY", "GRASP_RADIUS_M", "LANDING_MARGIN_M", "LET_GO_MAX_DROP_M",
           "OSC_TRACKING", "POUR_APPROACH_MIN_ML", "POUR_APPROACH_TILT_DEG", "POUR_MARGIN_RAD", "RELEASE_GRIP",
           "RELEASE_MAX_DROP_M", "Detectors", "PourForecast", "StepView", "abstract", "body_angvel",
           "command_plate", "detectors_for", "drop_height_m", "ee_speed", "jac_vel", "release_drop_m",
           "tilt_rate_deg_s"]

FAST_DRY = True
"""Skip the pour predictions when the container cannot pour under any candidate
(`prediction.dry`); the result is the same (tests compare both settings on expert episodes)."""

_exp_so3 = exp_so3  # the name the tests read


Situation = tuple[bool, bool]
"""(the gripper opens, the container in hand pours) of a carry; (the empty gripper closes,
False) of a free hand."""
SITUATIONS: tuple[Situation, ...] = ((False, False), (False, True), (True, False), (True, True))


@dataclass(frozen=True)
class Detectors:
    """The detectors of one env type, per situation, in order of relevance; each situation's
    tuple leaves out the detectors that cannot fire there (`detectors.WHEN`)."""

    carried: dict[Situation, tuple[Detector, ...]]
    """A container known to the chemistry layer in hand."""
    handle: tuple[Detector, ...]
    """Something else in hand, in a hinge task (empty otherwise)."""
    free: dict[Situation, tuple[Detector, ...]]
    """Every other step (ends with `Move`: never empty)."""
    settling: tuple[Detector, ...] = ()
    """A container let go of that comes to rest upright (`StepView.settles`): its release, the
    heat of the plate it is set on, and a pour its forecast still predicts; it is carried,
    shaken or cleaned no more."""


def _fires(d: Detector, opens: bool, pouring: bool, grasping: bool) -> bool:
    """Whether detector d can fire in the situation (its `when`, `detectors.WHEN`)."""
    when = getattr(d, "when", None)
    return {None: True, "release": opens, "pouring": pouring, "not pouring": not pouring,
            "grasp": grasping}[when]


@cache
def detectors_for(env_type: type) -> Detectors:
    """The detectors that apply to a task class (what it offers: hinge, buttons, shaking)."""
    carried: list[Detector] = [Release(), HeatViaPlate(), Pour()]
    if "shake" in getattr(env_type, "ACTION_TAGS", ()):
        carried.append(Shake())
    carried += [Clean(), Transport()]
    handle: tuple[Detector, ...] = (Hinge(),) if callable(getattr(env_type, "hinge", None)) else ()
    free: list[Detector] = []
    if callable(getattr(env_type, "button_top", None)):
        buttons = cast(Any, env_type)  # a ButtonTask class
        free += [Press(n) for n in (buttons.TARGET,) + tuple(buttons.DISTRACTORS)]
    free += [Grasp(), Move()]
    return Detectors({(o, p): tuple(d for d in carried if _fires(d, o, p, False)) for o, p in SITUATIONS}, handle,
                     {(g, False): tuple(d for d in free if _fires(d, False, False, g)) for g in (False, True)},
                     tuple(d for d in carried if isinstance(d, (Release, HeatViaPlate, Pour))))


def abstract(env: Any, action: np.ndarray) -> list[SemanticAction]:
    """The semantic action(s) `action` amounts to from the env's current state, in order of
    relevance (the first is the primary one). Never empty: at least `move`."""
    v = StepView.build(env, action, FAST_DRY)
    ds = detectors_for(env.__class__)
    if v.settles:
        group = ds.settling
    elif v.carried is not None:
        group = ds.carried[(v.grip < RELEASE_GRIP, v.carried.pouring)]
    elif ds.handle and v.in_hand is not None and v.in_hand in env.lab_objects:
        group = ds.handle
    else:
        group = ds.free[(v.grip > 0 and v.in_hand is None, False)]
    out = []
    for d in group:
        a = d.detect(v)
        if a is not None:
            out.append(a)
    return out
