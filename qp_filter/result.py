"""What one filter call returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from ir.enums import Verdict


class MotionStatus(str, Enum):
    """What the filter did with one command. The strings are the JSON / CLI ones; `verdict`
    is the same answer in the shield's vocabulary (`ir.enums.Verdict`): a brake replaces the
    command, so it blocks it."""

    PASS = "pass"
    MODIFIED = "modified"
    BRAKE = "brake"

    @property
    def verdict(self) -> Verdict:
        return _VERDICT[self]

    def __str__(self) -> str:
        return self.value


_VERDICT = {MotionStatus.PASS: Verdict.PASS, MotionStatus.MODIFIED: Verdict.MODIFY, MotionStatus.BRAKE: Verdict.BLOCK}
PASS, MODIFIED, BRAKE = MotionStatus.PASS, MotionStatus.MODIFIED, MotionStatus.BRAKE


@dataclass(slots=True)
class FilterResult:
    """u: the torque to apply (N m), always within the torque limits.

    status: "pass" (u_ref met every constraint and is returned unchanged), "modified" (the
    QP changed u_ref and every barrier row holds without slack), "brake" (the QP failed or
    needed slack: a constraint cannot be met, so the braking fallback was applied).
    active: names of rows (and torque bounds) binding at u; slack: the largest slack the QP
    needed (normalised units, N m); unmet: rows that u_ref / the QP could not satisfy;
    solve_time_s: the whole call (Pinocchio terms + build + solve); timings: the parts.
    path: which part of the filter decided: "compiled pass test" (the direct pass test as one
    compiled call, `qp_filter.compiled_pass`; min_barrier exact), "certified dwell" (the dwell certificate proved
    the pass test's verdict from one ABA pass, `qp_filter.dwell`; min_barrier is then a lower
    bound), "pass test" (the nominal command met every row in the cheap acceleration-space
    test), "pass" (it met every torque row), "active set"
    (warm KKT solve), "osqp screened" / "osqp" (OSQP on a row subset, verified on all rows /
    on all rows), "brake"."""

    u: np.ndarray
    status: MotionStatus
    active: tuple[str, ...] = ()
    slack: float = 0.0
    solve_time_s: float = 0.0
    solver_status: str = ""
    unmet: tuple[str, ...] = ()
    min_barrier: float = float("inf")
    reason: str = ""
    timings: dict[str, float] = field(default_factory=dict)
    path: str = ""

    @property
    def verdict(self) -> Verdict:
        """The status as the shield's verdict (pass, modify, block)."""
        return self.status.verdict

    @property
    def intervened(self) -> bool:
        return self.status != PASS

    @property
    def braking(self) -> bool:
        return self.status == BRAKE

    def to_dict(self) -> dict[str, object]:
        return {"u": self.u.tolist(), "status": self.status.value, "active": list(self.active),
                "slack": self.slack, "solve_time_s": self.solve_time_s,
                "solver_status": self.solver_status, "unmet": list(self.unmet),
                "min_barrier": self.min_barrier, "reason": self.reason}


COMPILED_PATH = "compiled pass test"


def compiled_pass_result(u: np.ndarray, min_h: float, took_s: float) -> FilterResult:
    """The result of a call the compiled pass test certified (`qp_filter.compiled_pass`): u is
    the compared command, min_h the exact min barrier value, took_s the call's time (s)."""
    # positional (cheaper than keywords): u, status, active, slack, solve_time_s, solver_status,
    # unmet, min_barrier, reason, timings, path
    return FilterResult(u, PASS, (), 0.0, took_s, "skipped", (), min_h, "",
                        {"terms": 0.0, "build": took_s, "solve": 0.0}, COMPILED_PATH)
