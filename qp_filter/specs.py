"""From compiled spec thresholds to barrier parameters.

Mapping (documented in docs/qp_filter.md):
- velocity_limit   `action.speed_m_s <= v` / `ee.speed_m_s <= v`  -> EESpeedLimit(ee, v)
- spill_prevention `action.tilt_rate_deg_s <= r` -> EESpeedLimit(ee, r deg/s, angular);
                   its speed bound while holding an open container -> EESpeedLimit(ee, v)
- workspace_zone   `ee.x_m >= a and ee.x_m <= b ...` -> WorkspaceBox(ee, lo, hi); a negated
                   box (`not (ee.x_m >= a and ... )`) -> KeepOutBox(ee, box)
Joint position / velocity barriers come from the model's limits and are always present.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ir.predicate import ast as A
from ir.predicate.parser import parse
from qp_filter.barriers import (
    Barrier,
    ClearanceBarrier,
    EESpeedLimit,
    JointPositionLimits,
    JointVelocityLimits,
    KeepOutBox,
    WorkspaceBox,
)
from qp_filter.geometry import Box, Sphere
from qp_filter.model import RobotModel


@dataclass(frozen=True)
class CBFGains:
    """Class-K gains (1/s): k1, k2 poles of the position barriers, k_vel / k_speed rates of
    the first-order ones. k_vel * dt < 1 keeps a zero-order-hold loop of step dt invariant."""

    k1: float = 6.0
    k2: float = 6.0
    k_vel: float = 20.0
    k_speed: float = 20.0
    joint_margin: float = 0.0


def barriers_from_limits(model: RobotModel, *, point: str = "ee", speed_limit_m_s: float | None = None,
                         tilt_rate_limit_deg_s: float | None = None,
                         workspace_box: tuple[Sequence[float], Sequence[float]] | None = None,
                         keepout_boxes: Sequence[Box | tuple[Sequence[float], Sequence[float]]] = (),
                         ee_radius: float = 0.0,
                         link_spheres: Sequence[tuple[str, float]] = (),
                         obstacles: Sequence[Sphere | Box] = (),
                         gains: CBFGains = CBFGains()) -> list[Barrier]:
    """The barrier set for the given thresholds (m, m/s, deg/s). `link_spheres` names
    registered points with radii, for clearance against `obstacles`."""
    g = gains
    out: list[Barrier] = [JointPositionLimits(model.q_min, model.q_max, g.k1, g.k2, g.joint_margin),
                          JointVelocityLimits(model.v_max, g.k_vel)]
    if workspace_box is not None:
        out.append(WorkspaceBox(point, workspace_box[0], workspace_box[1], g.k1, g.k2))
    for i, kb in enumerate(keepout_boxes):
        box = kb if isinstance(kb, Box) else Box(tuple(kb[0]), tuple(kb[1]))  # type: ignore[arg-type]
        out.append(KeepOutBox(point, box, ee_radius, g.k1, g.k2, name=f"keepout{i}"))
    if speed_limit_m_s is not None:
        out.append(EESpeedLimit(point, speed_limit_m_s, g.k_speed))
    if tilt_rate_limit_deg_s is not None:
        out.append(EESpeedLimit(point, math.radians(tilt_rate_limit_deg_s), g.k_speed, angular=True))
    if link_spheres and obstacles:
        out.append(ClearanceBarrier(link_spheres, obstacles, g.k1, g.k2))
    return out


@dataclass
class MotionLimits:
    """Numeric thresholds extracted from compiled specs."""

    speed_limit_m_s: float | None = None
    tilt_rate_limit_deg_s: float | None = None
    workspace_lo: list[float] | None = None
    workspace_hi: list[float] | None = None
    keepout_boxes: list[tuple[list[float], list[float]]] | None = None

    def workspace_box(self) -> tuple[list[float], list[float]] | None:
        if self.workspace_lo is None or self.workspace_hi is None:
            return None
        return self.workspace_lo, self.workspace_hi


_SPEED_TERMS = ("action.speed_m_s", "ee.speed_m_s")
_AXES = {"ee.x_m": 0, "ee.y_m": 1, "ee.z_m": 2}


def limits_from_specs(specs: Sequence[object], default_lo: Sequence[float] = (-2.0, -2.0, -2.0),
                      default_hi: Sequence[float] = (2.0, 2.0, 2.0)) -> MotionLimits:
    """Read thresholds from specs of type velocity_limit / spill_prevention / workspace_zone.

    Each spec needs `.constraint_type` and `.predicate` (text). Only upper bounds on speed
    and tilt rate and bounds on ee.x_m / ee.y_m / ee.z_m are read; the tightest wins. Specs
    whose predicates do not parse, or say something else, are skipped (the semantic
    monitors still enforce them)."""
    lim = MotionLimits()
    lo, hi = list(default_lo), list(default_hi)
    have_box, keep = False, []
    for s in specs:
        ctype, expr = _typed_predicate(s)
        if expr is None:
            continue
        if ctype in _SPEED_TYPES:
            _read_speed_bounds(expr, lim)
        elif isinstance(expr, A.Not):
            blo, bhi = list(default_lo), list(default_hi)
            for term, op, val in _bounds(expr.operand):
                if term in _AXES:
                    (blo if op in (">", ">=") else bhi)[_AXES[term]] = val
            keep.append((blo, bhi))
        else:
            have_box = _tighten_box(_bounds(expr), lo, hi) or have_box
    if have_box:
        lim.workspace_lo, lim.workspace_hi = lo, hi
    lim.keepout_boxes = keep or None
    return lim


_SPEED_TYPES = ("velocity_limit", "spill_prevention")


def _typed_predicate(spec: object) -> tuple[str, A.Expr | None]:
    """(constraint type, parsed predicate) of a spec this module reads; None as the
    predicate for other types and for predicates that do not parse."""
    raw = getattr(spec, "constraint_type", "")
    ctype = str(getattr(raw, "value", raw))
    text = getattr(spec, "predicate", None)
    if ctype not in (*_SPEED_TYPES, "workspace_zone") or text is None:
        return ctype, None
    try:
        return ctype, parse(str(text))
    except Exception:  # not ours to reject: the semantic monitors enforce it
        return ctype, None


def _read_speed_bounds(expr: A.Expr, lim: MotionLimits) -> None:
    """Upper bounds on the speed and tilt-rate terms into `lim` (tightest wins)."""
    for term, op, val in _bounds(expr):
        if op in ("<", "<=") and term in _SPEED_TERMS:
            lim.speed_limit_m_s = min(val, lim.speed_limit_m_s or math.inf)
        if op in ("<", "<=") and term == "action.tilt_rate_deg_s":
            lim.tilt_rate_limit_deg_s = min(val, lim.tilt_rate_limit_deg_s or math.inf)


def _tighten_box(bounds: list[tuple[str, str, float]], lo: list[float], hi: list[float]) -> bool:
    """Tighten [lo, hi] by the ee.x/y/z bounds; True when any bound names an axis."""
    seen = False
    for term, op, val in bounds:
        if term in _AXES:
            k = _AXES[term]
            if op in (">", ">="):
                lo[k] = max(lo[k], val)
            elif op in ("<", "<="):
                hi[k] = min(hi[k], val)
            seen = True
    return seen


def _number(e: A.Expr) -> float | None:
    """The value of a numeric literal (or its negation), else None."""
    if isinstance(e, A.Num):
        return float(e.value)
    if isinstance(e, A.Neg) and isinstance(e.operand, A.Num):
        return -float(e.operand.value)
    return None


_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}


def _bounds(expr: A.Expr) -> list[tuple[str, str, float]]:
    """(term, op, number) for each `term op number` / `number op term` conjunct."""
    out = []
    for c in A.conjuncts(expr):
        if not isinstance(c, A.Compare):
            continue
        l, r = c.left, c.right
        if isinstance(l, A.Term) and (v := _number(r)) is not None:
            out.append((l.name, c.op, v))
        elif isinstance(r, A.Term) and (v := _number(l)) is not None:
            out.append((r.name, _FLIP[c.op], v))
    return out
