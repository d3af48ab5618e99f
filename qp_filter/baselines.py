"""Baselines for `labguard bench qp`.

- `ClampFilter`: the seed paper's 'barrier-style' filter: no QP and no dynamics. Joints near
  a position limit and moving towards it, or over the velocity limit, get their torque
  replaced by a velocity damper; then torques are clipped to the limits.
- `osqp_baseline(reference)`: the honest QP baseline: the same rows, OSQP set up once and
  updated in place, warm-started, eps_abs = eps_rel = 1e-6 with polish, and nothing else (no
  pass test, no active-set warm start, no row screening).
- `NaiveQPFilter`: the same CBF rows as `CBFQPFilter`, but handed to
  `qpsolvers.solve_qp(..., solver="osqp")` with its defaults, which rebuilds the solver
  every call (setup, symbolic factorisation, no warm start) and uses OSQP's default
  tolerance; it reports the row residual it leaves (the tolerance pitfall).
- `daqp_reference(A, lb, u, lo, hi)`: the QP's optimum from DAQP (a dual active-set solver),
  for the accuracy check only; never timed against the filter.
"""

from __future__ import annotations

import time

import numpy as np

from qp_filter.filter import CBFQPFilter
from qp_filter.model import RobotModel
from qp_filter.qp import QPSettings
from qp_filter.result import BRAKE, MODIFIED, PASS, FilterResult


class ClampFilter:
    def __init__(self, model: RobotModel, margin: float = 0.1, kd: float = 20.0) -> None:
        self.lo, self.hi = model.q_min + margin, model.q_max - margin
        self.v_max, self.tau_max, self.kd = model.v_max, model.tau_max, kd

    def filter(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> FilterResult:
        t0 = time.perf_counter()
        u = np.array(u_ref, float)
        toward = ((q <= self.lo) & (dq < 0)) | ((q >= self.hi) & (dq > 0)) | (np.abs(dq) > self.v_max)
        u[toward] = -self.kd * dq[toward]
        u = np.clip(u, -self.tau_max, self.tau_max)
        status = MODIFIED if np.any(u != u_ref) else PASS
        return FilterResult(u=u, status=status, solve_time_s=time.perf_counter() - t0, solver_status="clamp")


class NaiveQPFilter:
    def __init__(self, reference: CBFQPFilter, solver: str = "osqp") -> None:
        self.ref, self.solver = reference, solver
        self.last_violation = 0.0

    def filter(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> FilterResult:
        import qpsolvers  # lazy: ~0.6 s to import, only the naive baseline needs it

        t0 = time.perf_counter()
        A, lb, h, terms = self.ref.rows(q, dq)
        n = A.shape[1]
        keep = lb > -1e20
        x = qpsolvers.solve_qp(np.eye(n), -np.asarray(u_ref, float), -A[keep], -lb[keep],
                               lb=self.ref.torque.lower, ub=self.ref.torque.upper, solver=self.solver)
        dt = time.perf_counter() - t0
        if x is None:
            return FilterResult(u=np.clip(u_ref, self.ref.torque.lower, self.ref.torque.upper), status=BRAKE,
                                solve_time_s=dt, solver_status="failed")
        self.last_violation = float(max(0.0, -(A @ x - lb).min()))
        return FilterResult(u=x, status=MODIFIED, solve_time_s=dt, solver_status="qpsolvers")


def osqp_baseline(reference: CBFQPFilter, eps: float = 1e-6) -> CBFQPFilter:
    """Plain OSQP on the reference filter's barriers: eps_abs = eps_rel = `eps`, polish on,
    set up once, warm-started; the QP solved at every step (no pass test, no active set,
    no screening)."""
    return CBFQPFilter(reference.model, reference.barriers, reference.torque,
                       settings=QPSettings(eps_abs=eps, eps_rel=eps), skip_if_safe=False, pass_test=False,
                       warm_active_set=False, screen_rows=1, screen_capacity=max(reference.m, 1))


def daqp_reference(A: np.ndarray, lb: np.ndarray, u: np.ndarray, lo: np.ndarray,
                   hi: np.ndarray) -> np.ndarray | None:
    """argmin 1/2 |tau - u|^2 s.t. A tau >= lb, lo <= tau <= hi by DAQP; None if it fails
    (or DAQP is not installed)."""
    try:
        import daqp  # lazy: optional dependency (the `bench` extra), accuracy reference only
    except ImportError:
        return None
    n = u.size
    inf = 1e30
    bupper = np.r_[hi, np.full(lb.size, inf)]
    blower = np.r_[lo, np.maximum(lb, -inf)]
    x, _, flag, _ = daqp.solve(np.eye(n), -np.asarray(u, float), np.ascontiguousarray(A, float), bupper, blower,
                               np.zeros(n + lb.size, dtype=np.int32))
    return np.asarray(x, float) if flag == 1 else None
