"""CBF-QP safety filter over Pinocchio dynamics, solved with OSQP at control rate.

Decision variable: joint torques tau (N m). Why torques: they are what the robot (and
MuJoCo's motors) take, torque limits are then plain variable bounds, P = I never changes,
and the objective |tau - tau_ref|^2 measures the intervention in the command's own units.
Each barrier row  a ddq >= b  becomes, with ddq = M^-1 (tau - bias),
    (a M^-1) tau >= b + a M^-1 bias,
normalised to a unit row so one tolerance (N m) fits all. If u_ref already satisfies every
row and the torque box it is returned unchanged (status "pass"); otherwise the slack QP of
`qp.SlackQP` is solved; its status and the true row residuals are checked, and any failure
or any needed slack yields the braking fallback (status "brake"), never an exception.
"""

from __future__ import annotations

import time
from typing import Sequence

import numpy as np

from qp_filter.active_set import ActiveSetGuess
from qp_filter.barriers.base import Barrier
from qp_filter.barriers.torque_limits import TorqueLimits
from qp_filter.brake import brake_torque
from qp_filter.model import RobotModel
from qp_filter.qp import QPSettings, SlackQP
from qp_filter.result import BRAKE, MODIFIED, PASS, FilterResult


class CBFQPFilter:
    def __init__(self, model: RobotModel, barriers: Sequence[Barrier], torque_limits: TorqueLimits | None = None,
                 settings: QPSettings = QPSettings(), feas_tol: float = 1e-5, active_tol: float = 1e-4,
                 skip_if_safe: bool = True, brake_gain: float = 8.0, saturate_reference: bool = False,
                 warm_active_set: bool = True, deadline_s: float | None = None) -> None:
        """`deadline_s`: the control period's budget for one `filter` call (s); an answer later
        than that is void and the braking fallback is returned instead (status "brake",
        reason "deadline missed ..."). None: no deadline."""
        if deadline_s is not None:
            import numbers

            if isinstance(deadline_s, (bool, np.bool_)) or not isinstance(deadline_s, numbers.Real):
                raise TypeError(f"deadline_s must be a number of seconds or None, got "
                                f"{type(deadline_s).__name__} {deadline_s!r}")
            if not (deadline_s > 0 and np.isfinite(deadline_s)):
                raise ValueError(f"deadline_s must be a positive number of seconds, got {deadline_s!r}")
            deadline_s = float(deadline_s)
        self.deadline_s = deadline_s
        self.model = model
        self.barriers = list(barriers)
        self.n = model.nv
        self.torque = torque_limits or TorqueLimits(tuple(model.tau_max))
        self.frames = tuple(dict.fromkeys(f for b in self.barriers for f in b.frames))
        for f in self.frames:
            if f not in model.points:
                raise ValueError(f"barrier needs point {f!r}; register it with model.add_point")
        self.m = sum(b.size for b in self.barriers)
        if self.m == 0:
            raise ValueError("the filter needs at least one barrier row")
        self._slices, i = [], 0
        for b in self.barriers:
            self._slices.append(slice(i, i + b.size))
            i += b.size
        self.names = [nm for b in self.barriers for nm in b.row_names()]
        self._A = np.zeros((self.m, self.n))
        self._b = np.zeros(self.m)
        self._h = np.zeros(self.m)
        self._views = [(b, self._A[sl], self._b[sl], self._h[sl]) for b, sl in zip(self.barriers, self._slices)]
        self.qp = SlackQP(self.n, self.m, self.torque.lower, self.torque.upper, settings)
        self.feas_tol, self.active_tol = float(feas_tol), float(active_tol)
        self.skip_if_safe, self.brake_gain = bool(skip_if_safe), float(brake_gain)
        # saturate_reference: the motors clip anyway (robosuite does), so compare against the
        # clipped reference and do not count plain saturation as an intervention
        self.saturate_reference = bool(saturate_reference)
        self._t_terms = 0.0
        self._lo, self._hi = self.torque.lower, self.torque.upper
        # exact KKT solve on the previous step's active set; OSQP only when that fails
        self.active_guess = ActiveSetGuess(self.m, self.n) if warm_active_set else None
        self.tau_names = [f"tau{j + 1}_{s}" for s in ("min", "max") for j in range(self.n)]

    # ------------------------------------------------------------------ helpers
    def rows(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, object]:
        """Torque-space rows (A tau >= lb, unit rows), barrier values h, and the terms."""
        t0 = time.perf_counter()
        t = self.model.compute(q, dq, self.frames)
        self._t_terms = time.perf_counter() - t0
        for bar, A, b, h in self._views:  # preallocated row blocks, one view per barrier
            bar.fill(t, A, b, h)
        AM = self._A @ t.Minv
        lb = self._b + AM @ t.bias
        nrm = np.sqrt(np.einsum("ij,ij->i", AM, AM))
        flat = nrm < 1e-9
        if flat.any():
            nrm[flat] = 1.0
        AM /= nrm[:, None]
        lb /= nrm
        if flat.any():
            AM[flat] = 0.0
            lb[flat & (lb <= self.feas_tol)] = -1e30  # 0 >= lb holds for any tau
        return AM, lb, self._h.copy(), t

    def barrier_values(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        t = self.model.compute(q, dq, self.frames)
        return np.concatenate([b.values(t) for b in self.barriers])

    # --------------------------------------------------------------------- main
    def filter(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> FilterResult:
        t0 = time.perf_counter()
        r = self._filter(q, dq, u_ref, t0)
        if self.deadline_s is not None and r.status != BRAKE and time.perf_counter() - t0 > self.deadline_s:
            took = time.perf_counter() - t0
            late = self._brake(self._last_terms, np.asarray(dq, float).reshape(-1), t0,
                               f"deadline missed: {took * 1e6:.0f} us > {self.deadline_s * 1e6:.0f} us", "deadline")
            late.min_barrier, late.timings = r.min_barrier, r.timings
            return late
        return r

    def _filter(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray, t0: float) -> FilterResult:
        q, dq, u_ref = (np.asarray(x, float).reshape(-1) for x in (q, dq, u_ref))
        if q.size != self.n or dq.size != self.n or u_ref.size != self.n:
            raise ValueError(f"q, dq, u_ref must have {self.n} entries each")
        terms = None
        self._last_terms = None
        try:
            if not (np.isfinite(q).all() and np.isfinite(dq).all() and np.isfinite(u_ref).all()):
                return self._brake(None, dq, t0, "non-finite input", "invalid_input")
            if self.saturate_reference:
                u_ref = self.torque.clip(u_ref)
            A, lb, h, terms = self.rows(q, dq)
            self._last_terms = terms
            t1 = time.perf_counter()
            if not (np.isfinite(A).all() and not np.isnan(lb).any()):
                return self._brake(terms, dq, t0, "non-finite barrier rows", "invalid_rows")
            margin = A @ u_ref - lb
            in_box = bool((np.abs(u_ref) <= self._hi).all())
            if self.skip_if_safe and in_box and margin.min() >= 0.0:
                return FilterResult(u=u_ref.copy(), status=PASS, solve_time_s=time.perf_counter() - t0,
                                    solver_status="skipped", min_barrier=float(h.min()),
                                    timings={"terms": self._t_terms, "build": t1 - t0 - self._t_terms,
                                             "solve": 0.0})
            tau, slack, sstat, ok = self._solve(A, lb, u_ref)
            tau = np.clip(tau, self._lo, self._hi)
            resid = A @ tau - lb
            unmet = np.flatnonzero(resid < -self.feas_tol)
            if ok and unmet.size:  # ADMM + polish not accurate enough: tighten once
                tau2, ok2 = self.qp.refine()
                tau2 = np.clip(tau2, self._lo, self._hi)
                resid2 = A @ tau2 - lb
                if ok2 and resid2.min() > resid.min():
                    tau, resid = tau2, resid2
                    unmet = np.flatnonzero(resid < -self.feas_tol)
                    sstat += "; refined"
                    if self.active_guess is not None:
                        self.active_guess.set_from_duals(self.qp.last_y)
            t2 = time.perf_counter()
            timings = {"terms": self._t_terms, "build": t1 - t0 - self._t_terms, "solve": t2 - t1}
            if not ok or unmet.size:
                why = (f"hard CBF-QP not solved ({sstat}), least violation {slack:.3g}" if not ok
                       else f"{unmet.size} barrier row(s) unmet by the solution")
                r = self._brake(terms, dq, t0, why, sstat)
                r.unmet = tuple(self.names[i] for i in unmet)
                r.slack = slack
                r.min_barrier = float(h.min())
                r.timings = timings
                return r
            active = [self.names[i] for i in np.flatnonzero(resid <= self.active_tol)]
            box = np.concatenate((tau - self._lo, self._hi - tau))
            active += [self.tau_names[i] for i in np.flatnonzero(box <= 1e-6)]
            return FilterResult(u=tau, status=MODIFIED, active=tuple(active), slack=slack,
                                solve_time_s=time.perf_counter() - t0, solver_status=sstat,
                                min_barrier=float(h.min()), timings=timings)
        except Exception as e:  # fail safe: any error inside the filter brakes
            return self._brake(terms, dq, t0, f"{type(e).__name__}: {e}", "error")

    def _solve(self, A: np.ndarray, lb: np.ndarray, u_ref: np.ndarray) -> tuple[np.ndarray, float, str, bool]:
        """(tau, slack, status, hard QP solved?): the warm active-set KKT point when it verifies,
        else OSQP (whose duals then seed the next step's guess)."""
        g = self.active_guess
        if g is not None:
            tau = g.solve(A, lb, u_ref, self._lo, self._hi)
            if tau is not None:
                return tau, 0.0, "solved (active set)", True
        tau, slack, sstat, ok = self.qp.solve(A, lb, u_ref)
        if g is not None:
            g.set_from_duals(self.qp.last_y if ok else None)
        return tau, slack, sstat, ok

    def brake(self, q: np.ndarray, dq: np.ndarray) -> FilterResult:
        """The braking command alone (Shield calls this when a semantic monitor blocks)."""
        t0 = time.perf_counter()
        try:
            terms = self.model.compute(np.asarray(q, float), np.asarray(dq, float))
        except Exception:
            terms = None
        return self._brake(terms, np.asarray(dq, float), t0, "brake requested", "brake")

    def _brake(self, terms: object, dq: np.ndarray, t0: float, reason: str, sstat: str) -> FilterResult:
        u = brake_torque(terms, dq, self.torque.upper, k=self.brake_gain)  # type: ignore[arg-type]
        return FilterResult(u=u, status=BRAKE, solve_time_s=time.perf_counter() - t0, solver_status=sstat,
                            reason=reason)
