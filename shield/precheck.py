"""Fail-safe pre-checks of `Shield.filter` (SPEC.md "Verdict", step 1): the reasons an action
cannot be checked at all against a lab state, each a small check run in order.

An action is blocked before any monitor runs when it is not a `SemanticAction` (or the state
not a `LabState`), a numeric parameter is NaN, infinite or (for the non-negative ones)
negative, src or dest is not a container of the state, a transfer's src is its dest, the
equipment is neither a core device nor declared, `robot.holding` names nothing known, or a
pour, dispose, transport, shake or transfer names a src that is not in hand (`_not_held`).
Each check returns the reason or None; the common case (all fine) costs one pass.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable

from ir.enums import ActionTag
from semantics.action import SemanticAction
from semantics.effects import TRANSFER_TAGS
from semantics.state import EQUIPMENT
from semantics.state import LabState

_INF = math.inf
NONNEG = ("volume_ml", "speed_m_s", "tilt_rate_deg_s", "force_n", "tilt_deg", "drop_height_m")
"""Parameters that must be >= 0 (a temperature may be negative)."""
_nonneg_values = operator.attrgetter(*NONNEG)
IN_HAND_TAGS = frozenset({ActionTag.POUR, ActionTag.TRANSPORT, ActionTag.TRANSFER, ActionTag.SHAKE,
                          ActionTag.DISPOSE})
"""Pour, dispose, transport and shake move the container in hand (src must be
`robot.holding`); a transfer holds its src or a declared tool (`_not_held`)."""

Check = Callable[[SemanticAction, LabState], "str | None"]


def invalid(action: object, state: object) -> str | None:
    """The reason an action cannot be checked at all, or None."""
    if not isinstance(action, SemanticAction):
        return f"not a SemanticAction: {type(action).__name__}"
    if not isinstance(state, LabState):
        return f"not a LabState: {type(state).__name__}"
    for check in CHECKS:
        why = check(action, state)
        if why is not None:
            return why
    return None


def _parameters(a: SemanticAction, state: LabState) -> str | None:
    """NaN/inf or negative parameters (all finite and in range: one pass, no lists)."""
    for v in _nonneg_values(a):
        if v is not None and not 0.0 <= v < _INF:
            return _bad_parameters(a)
    t = a.target_temperature_c
    if (t is not None and not -_INF < t < _INF) or a.u_ref is not None:
        return _bad_parameters(a)
    return None


def _bad_parameters(a: SemanticAction) -> str | None:
    bad = a.non_finite()
    if bad:
        return f"non-finite action parameter(s): {', '.join(bad)}"
    neg = [f for f in NONNEG if (v := getattr(a, f)) is not None and v < 0]
    if neg:
        return f"negative action parameter(s): {', '.join(neg)}"
    return None


def _roles(a: SemanticAction, state: LabState) -> str | None:
    """src and dest are containers of the state, and not one container for a transfer."""
    containers = state.containers
    if a.src is not None and a.src not in containers:
        return f"unknown container id {a.src!r} for src"
    if a.dest is not None and a.dest not in containers:
        return f"unknown container id {a.dest!r} for dest"
    if a.src is not None and a.src == a.dest and a.tag in TRANSFER_TAGS:
        return f"src and dest are the same container {a.src!r}"
    return None


def _devices(a: SemanticAction, state: LabState) -> str | None:
    """The equipment is a core device or a declared one; what the robot holds is known, and
    is the src of an action that moves the container in hand (`_not_held`)."""
    if a.equipment is not None and a.equipment not in EQUIPMENT and a.equipment not in state.devices:
        declared = f"; the lab declares devices {', '.join(sorted(state.devices))}" if state.devices else \
            "; declare other devices under `devices:` in the lab state"
        return f"unknown equipment {a.equipment!r} (known: {', '.join(EQUIPMENT)}{declared})"
    robot = state.robot
    if robot is not None and robot.holding is not None and robot.holding not in state.containers \
            and robot.holding not in state.devices:
        return f"robot.holding names an unknown container or device {robot.holding!r}"
    if a.tag not in IN_HAND_TAGS:
        return None
    return _not_held(a, None if robot is None else robot.holding, state.devices)


def _not_held(a: SemanticAction, held: str | None, devices: frozenset[str]) -> str | None:
    """Why the action's src is not what the robot holds, or None. A pour, dispose, transport
    or shake moves the held container; a transfer holds its src, or names as `equipment` the
    declared tool it holds (a pipette, a cannula: `devices`)."""
    if a.src == held and held is not None:
        return None
    tag = a.tag.value
    if held is None:
        return f"a {tag} of {a.src!r} needs it in hand, but robot.holding is empty or unknown"
    if a.src is None:  # no src: an unbound role, which the monitors read as missing
        return None
    if a.tag is ActionTag.TRANSFER and a.equipment is not None and a.equipment in devices:
        if a.equipment == held:
            return None
        return f"the transfer uses the tool {a.equipment!r}, but the robot holds {held!r}"
    return f"the {tag} names src {a.src!r}, but the robot holds {held!r}"


CHECKS: tuple[Check, ...] = (_parameters, _roles, _devices)
"""The pre-checks in the order they run (the first reason found is the one reported)."""
