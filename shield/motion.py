"""The low-level step of `Shield.filter` (SPEC.md "Verdict", step 4): a semantic pass or
modify hands the command to the motion filter; a semantic block means no motion (the
filter's brake, when it has one). Anything that goes wrong here blocks and brakes."""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ir.enums import Verdict
from shield.decision import MOTION, Decision
from semantics.state import LabState
from shield.violations import fault

log = logging.getLogger("labguard.shield")
_perf = time.perf_counter
Command = Sequence[float] | np.ndarray
BRAKE_STATUS = "brake"
"""The status of a motion filter's answer that is its braking fallback (qp_filter.result.BRAKE)."""


class MotionResult(Protocol):
    """A motion filter's answer: the command `u` (and, optionally, a `status` string)."""

    @property
    def u(self) -> Any: ...


class MotionFilter(Protocol):
    """What the shield needs of a motion filter (qp_filter.CBFQPFilter satisfies it)."""

    def filter(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> MotionResult: ...


@runtime_checkable
class Braking(Protocol):
    """A motion filter that can also brake (the command of a semantic block)."""

    def brake(self, q: np.ndarray, dq: np.ndarray) -> MotionResult: ...


def apply_motion(mf: MotionFilter | None, d: Decision, state: LabState, command: Command | None,
                 t0: float) -> Decision:
    """The decision with its low-level command: `command`, else the proposal's `u_ref`."""
    u_ref = command if command is not None else (None if d.proposed is None else d.proposed.u_ref)
    u = np.asarray(u_ref, dtype=float)  # before the verdict: a command that is no array raises
    robot = state.robot
    q = None if robot is None else robot.q
    dq = None if robot is None else robot.dq
    if d.verdict is Verdict.BLOCK:
        return d.replace(command=_brake(mf, q, dq), brake=True, elapsed_s=_perf() - t0)
    if mf is None:
        if not np.all(np.isfinite(u)):
            return motion_block(d, "non-finite low-level command", t0)
        return d.replace(command=tuple(float(x) for x in u), elapsed_s=_perf() - t0)
    if q is None or dq is None:
        return motion_block(d, "the motion filter needs robot.q and robot.dq in the state", t0)
    try:
        res = mf.filter(np.asarray(q, float), np.asarray(dq, float), u)
        out = np.asarray(res.u, dtype=float)
        if not np.all(np.isfinite(out)):
            raise ValueError("the motion filter returned a non-finite command")
    except Exception as e:
        return motion_block(d, f"motion filter failed ({type(e).__name__}): {e}", t0)
    status = str(getattr(res, "status", "")) or None  # the motion filter's own vocabulary
    return d.replace(command=tuple(float(x) for x in out), motion_status=status,
                     brake=status == BRAKE_STATUS, elapsed_s=_perf() - t0)


def _brake(mf: MotionFilter | None, q: Any, dq: Any) -> tuple[float, ...] | None:
    """The filter's brake command, or None (no brake, no joint state, or it raised)."""
    if not isinstance(mf, Braking) or q is None or dq is None:
        return None
    try:
        return tuple(float(x) for x in np.asarray(mf.brake(q, dq).u, dtype=float))
    except Exception as e:
        log.error("motion filter brake raised %s: %s", type(e).__name__, e)
        return None


def motion_block(d: Decision, reason: str, t0: float) -> Decision:
    v = fault("motion", MOTION, reason)
    return d.replace(verdict=Verdict.BLOCK, action=None, violations=d.violations + (v,),
                     reason=reason, brake=True, command=None, elapsed_s=_perf() - t0)
