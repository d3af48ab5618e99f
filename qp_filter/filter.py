"""CBF-QP safety filter over Pinocchio dynamics, solved with OSQP at control rate.

Decision variable: joint torques tau (N m). Why torques: they are what the robot (and
MuJoCo's motors) take, torque limits are then plain variable bounds, P = I never changes,
and the objective |tau - tau_ref|^2 measures the intervention in the command's own units.
Each barrier row  a ddq >= b  becomes, with ddq = M^-1 (tau - bias),
    (a M^-1) tau >= b + a M^-1 bias,
normalised to a unit row so one tolerance (N m) fits all. If u_ref already satisfies every
row and the torque box it is returned unchanged (status "pass"): first by the certified
acceleration-space test (`_passes`, no torque rows built), else by the torque-row check.
Otherwise the QP is solved: the warm active set, a cold-start active set, then OSQP
(`qp.SlackQP`; screened to a row subset when the rows are many); the true row residuals of
the answer are checked on every row, and any failure or any needed slack yields the braking
fallback (status "brake"), never an exception. `FilterResult.path` names what answered.
"""

from __future__ import annotations

import math
import numbers
import time
from typing import Sequence

import numpy as np

from qp_filter.active_set import ActiveSetGuess
from qp_filter.barriers.base import Barrier
from qp_filter.barriers.torque_limits import TorqueLimits
from qp_filter.brake import brake_torque
from qp_filter.model import RobotModel
from qp_filter.qp import OSQP_INF, QPSettings, SlackQP
from qp_filter.result import BRAKE, MODIFIED, PASS, FilterResult


_NONE = np.zeros(0, dtype=np.intp)


class CBFQPFilter:
    def __init__(self, model: RobotModel, barriers: Sequence[Barrier], torque_limits: TorqueLimits | None = None,
                 settings: QPSettings = QPSettings(), feas_tol: float = 1e-5, active_tol: float = 1e-4,
                 skip_if_safe: bool = True, brake_gain: float = 8.0, saturate_reference: bool = False,
                 warm_active_set: bool = True, deadline_s: float | None = None, pass_test: bool = True,
                 screen_rows: int = 24, screen_capacity: int = 64) -> None:
        """`deadline_s`: the control period's budget for one `filter` call (s); an answer later
        than that is void and the braking fallback is returned instead (status "brake",
        reason "deadline missed ..."). None: no deadline.

        `pass_test`: try the cheap acceleration-space test first (see `_filter`); it never
        changes an answer, only how fast a pass is found. `screen_rows` / `screen_capacity`:
        with more than `screen_capacity` rows, OSQP first gets the `screen_rows` rows of
        smallest margin at u_ref (plus the last active ones), every other row is checked on
        its answer and violated ones are added (up to `screen_capacity`), else the full QP."""
        if deadline_s is not None:
            if isinstance(deadline_s, (bool, np.bool_)) or not isinstance(deadline_s, numbers.Real):
                raise TypeError(f"deadline_s must be a number of seconds or None, got "
                                f"{type(deadline_s).__name__} {deadline_s!r}")
            if not (deadline_s > 0 and np.isfinite(deadline_s)):
                raise ValueError(f"deadline_s must be a positive number of seconds, got {deadline_s!r}")
            deadline_s = float(deadline_s)
        if not 1 <= screen_rows <= screen_capacity:
            raise ValueError(f"need 1 <= screen_rows <= screen_capacity, got {screen_rows}, {screen_capacity}")
        self.deadline_s = deadline_s
        self.model = model
        self.barriers = list(barriers)
        self.n = n = model.nv
        self.torque = torque_limits or TorqueLimits(tuple(model.tau_max))
        self.frames = tuple(dict.fromkeys(f for b in self.barriers for f in b.frames))
        for f in self.frames:
            if f not in model.points:
                raise ValueError(f"barrier needs point {f!r}; register it with model.add_point")
        self.m = m = sum(b.size for b in self.barriers)
        if self.m == 0:
            raise ValueError("the filter needs at least one barrier row")
        self._slices, i = [], 0
        for b in self.barriers:
            self._slices.append(slice(i, i + b.size))
            i += b.size
        self.names = [nm for b in self.barriers for nm in b.row_names()]
        # acceleration-space rows A ddq >= b and barrier values h, one preallocated view per barrier
        self._A = np.zeros((m, n))
        self._b = np.zeros(m)
        self._h = np.zeros(m)
        # state-affine barriers (joint limits): A written once here, [h; b] = L [q; dq] + c per step
        aff = [(sl, b.affine()) for b, sl in zip(self.barriers, self._slices)]
        aff_rows = [np.arange(sl.start, sl.stop) for sl, a in aff if a is not None]
        self._aff_rows = np.concatenate(aff_rows) if aff_rows else None
        if aff_rows:
            parts = [a for _, a in aff if a is not None]
            self._A[self._aff_rows] = np.vstack([p[0] for p in parts])
            self._aff_L = np.vstack([p[1] for p in parts] + [p[3] for p in parts])
            self._aff_c = np.concatenate([p[2] for p in parts] + [p[4] for p in parts])
            r = self._aff_rows
            self._aff_sl = slice(int(r[0]), int(r[-1]) + 1) if np.array_equal(r, np.arange(r[0], r[-1] + 1)) else r
        self._views = [(b, self._A[sl], self._b[sl], self._h[sl]) for (b, sl), (_, a)
                       in zip(zip(self.barriers, self._slices), aff) if a is None]
        self._lo, self._hi = self.torque.lower, self.torque.upper
        self._umax = float(np.abs(np.r_[self._lo, self._hi]).max())
        # torque-space stacked system C tau >= d: C = [A M^-1 / |.|; I; -I], d = [lb; lo; -hi]
        self._C = np.zeros((m + 2 * n, n))
        self._C[m:m + n] = np.eye(n)
        self._C[m + n:] = -np.eye(n)
        self._d = np.r_[np.zeros(m), self._lo, -self._hi]
        self._AM, self._lb = self._C[:m], self._d[:m]
        self.qp = SlackQP(n, m, self._lo, self._hi, settings)
        self.screen_rows, self.screen_capacity = int(screen_rows), int(screen_capacity)
        self.qp_screen = (SlackQP(n, self.screen_capacity, self._lo, self._hi, settings)
                          if m > self.screen_capacity else None)
        self.feas_tol, self.active_tol = float(feas_tol), float(active_tol)
        self.skip_if_safe, self.brake_gain = bool(skip_if_safe), float(brake_gain)
        self.pass_test = bool(pass_test)
        # saturate_reference: the motors clip anyway (robosuite does), so compare against the
        # clipped reference and do not count plain saturation as an intervention
        self.saturate_reference = bool(saturate_reference)
        self._t_terms = 0.0
        # exact KKT solve on the previous step's active set; OSQP only when that fails
        self.active_guess = ActiveSetGuess(m, n) if warm_active_set else None
        self.cold_moves = 3 * n
        self.tau_names = [f"tau{j + 1}_{s}" for s in ("min", "max") for j in range(n)]
        self._all_names = self.names + self.tau_names
        self._active_thr = np.r_[np.full(m, self.active_tol), np.full(2 * n, 1e-6)]
        self._last_terms: object = None
        self.screen_stats = {"screened": 0, "added_rows": 0, "full": 0}

    # ------------------------------------------------------------------ helpers
    def _fill(self, q: np.ndarray, dq: np.ndarray) -> object:
        """Pinocchio terms, then every barrier's acceleration-space rows into the buffers."""
        t0 = time.perf_counter()
        t = self.model.compute(q, dq, self.frames)
        self._t_terms = time.perf_counter() - t0
        if self._aff_rows is not None:
            hb = self._aff_L @ np.concatenate((q, dq))
            hb += self._aff_c
            k, sl = self._aff_rows.size, self._aff_sl
            self._h[sl] = hb[:k]
            self._b[sl] = hb[k:]
        for bar, A, b, h in self._views:
            bar.fill(t, A, b, h)
        return t

    def _torque_rows(self, t: object) -> None:
        """C[:m], d[:m] <- the unit-normalised torque rows (a M^-1) tau >= b + a M^-1 bias."""
        AM, lb = self._AM, self._lb
        np.matmul(self._A, t.Minv, out=AM)  # type: ignore[attr-defined]
        np.matmul(AM, t.bias, out=lb)  # type: ignore[attr-defined]
        lb += self._b
        nrm = np.sqrt(np.add.reduce(AM * AM, axis=1))
        flat = nrm < 1e-9
        if flat.any():
            nrm[flat] = 1.0
            AM /= nrm[:, None]
            lb /= nrm
            AM[flat] = 0.0
            lb[flat & (lb <= self.feas_tol)] = -1e30  # 0 >= lb holds for any tau
        else:
            AM /= nrm[:, None]
            lb /= nrm

    def rows(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, object]:
        """Torque-space rows (A tau >= lb, unit rows), barrier values h, and the terms (copies)."""
        t = self._fill(q, dq)
        self._torque_rows(t)
        return self._AM.copy(), self._lb.copy(), self._h.copy(), t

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
        q, dq, u_ref = _vec(q), _vec(dq), _vec(u_ref)
        if q.size != self.n or dq.size != self.n or u_ref.size != self.n:
            raise ValueError(f"q, dq, u_ref must have {self.n} entries each")
        terms = None
        self._last_terms = None
        try:
            if not np.isfinite(np.concatenate((q, dq, u_ref))).all():
                return self._brake(None, dq, t0, "non-finite input", "invalid_input")
            if self.saturate_reference:
                u_ref = np.minimum(np.maximum(u_ref, self._lo), self._hi)
            terms = self._fill(q, dq)
            self._last_terms = terms
            in_box = self.saturate_reference or bool((np.abs(u_ref) <= self._hi).all())  # symmetric box
            h_min = float(self._h.min())
            if self.skip_if_safe and in_box and self.pass_test and self._passes(terms, u_ref):
                t1 = time.perf_counter()
                return FilterResult(u=u_ref.copy(), status=PASS, solve_time_s=t1 - t0, solver_status="skipped",
                                    min_barrier=h_min, path="pass test",
                                    timings={"terms": self._t_terms, "build": t1 - t0 - self._t_terms, "solve": 0.0})
            self._torque_rows(terms)
            A, lb = self._AM, self._lb
            t1 = time.perf_counter()
            if not math.isfinite(float(A.sum()) + float(lb.sum())):  # any NaN / inf (or overflow): brake
                return self._brake(terms, dq, t0, "non-finite barrier rows", "invalid_rows")
            if self.skip_if_safe and in_box and (A @ u_ref - lb).min() >= 0.0:
                return FilterResult(u=u_ref.copy(), status=PASS, solve_time_s=time.perf_counter() - t0,
                                    solver_status="skipped", min_barrier=h_min, path="pass",
                                    timings={"terms": self._t_terms, "build": t1 - t0 - self._t_terms,
                                             "solve": 0.0})
            tau, slack, sstat, ok, path, qp = self._solve(u_ref)
            tau = np.minimum(np.maximum(tau, self._lo), self._hi)
            full = self._C @ tau  # [A tau - lb; tau - lo; hi - tau]: every row and bound at once
            full -= self._d
            resid = full[:self.m]
            unmet = (resid < -self.feas_tol).nonzero()[0]
            if ok and unmet.size and qp is not None:  # ADMM + polish not accurate enough: tighten once
                tau2, ok2 = qp.refine()
                tau2 = np.minimum(np.maximum(tau2, self._lo), self._hi)
                full2 = self._C @ tau2 - self._d
                if ok2 and full2[:self.m].min() > resid.min():
                    tau, full = tau2, full2
                    resid = full[:self.m]
                    unmet = (resid < -self.feas_tol).nonzero()[0]
                    sstat += "; refined"
                    if self.active_guess is not None and qp is self.qp:
                        self.active_guess.set_from_duals(qp.last_y)
            t2 = time.perf_counter()
            timings = {"terms": self._t_terms, "build": t1 - t0 - self._t_terms, "solve": t2 - t1}
            if not ok or unmet.size:
                why = (f"hard CBF-QP not solved ({sstat}), least violation {slack:.3g}" if not ok
                       else f"{unmet.size} barrier row(s) unmet by the solution (worst {resid.min():.3g} N m)")
                r = self._brake(terms, dq, t0, why, sstat)
                r.unmet = tuple(self.names[i] for i in unmet)
                r.slack = slack
                r.min_barrier = h_min
                r.timings = timings
                return r
            names = self._all_names  # rows (binding within active_tol), then torque bounds (1e-6)
            active = [names[i] for i in (full <= self._active_thr).nonzero()[0]]
            return FilterResult(u=tau, status=MODIFIED, active=tuple(active), slack=slack,
                                solve_time_s=time.perf_counter() - t0, solver_status=sstat,
                                min_barrier=h_min, timings=timings, path=path)
        except Exception as e:  # fail safe: any error inside the filter brakes
            return self._brake(terms, dq, t0, f"{type(e).__name__}: {e}", "error")

    def _passes(self, t: object, u_ref: np.ndarray) -> bool:
        """Cheap certified pass test, in acceleration space (no torque rows, no normalisation).

        Every row is affine in the torque: a_i ddq >= b_i with ddq = M^-1 (u - bias). At
        ddq_ref = M^-1 (u_ref - bias) the row margin a_i ddq_ref - b_i equals the torque row's
        margin times its norm |a_i M^-1| > 0, so margins >= delta on every row mean u_ref is
        feasible for the hard QP, hence its optimum (the objective |tau - u_ref|^2 is 0 there
        and positive elsewhere). delta = 1e-9 (1 + |b| + |M^-1| (|u_ref| + |bias|)) (max
        norms) dominates the rounding of both evaluations by orders of magnitude, so a pass
        here is a pass of the torque-row check as well; anything closer goes to that check."""
        Minv, bias, b = t.Minv, t.bias, self._b  # type: ignore[attr-defined]
        marg = self._A @ (Minv @ (u_ref - bias))
        marg -= b
        # |M^-1|max = max diag (SPD), |u_ref| <= tau_max (u_ref is in the box here)
        scale = 1.0 + max(b.max(), -b.min()) + Minv.diagonal().max() * (self._umax + max(bias.max(), -bias.min()))
        return bool(marg.min() >= 1e-9 * scale)  # NaN anywhere: False

    def _solve(self, u_ref: np.ndarray) -> tuple[np.ndarray, float, str, bool, str, SlackQP | None]:
        """(tau, slack, status, hard QP solved?, path, the OSQP problem used or None): the warm
        active-set KKT point when it verifies, else OSQP, screened when the rows are many
        (its duals then seed the next step's guess)."""
        g = self.active_guess
        if g is not None:
            tau = g.solve_stacked(self._C, self._d, u_ref)
            if tau is not None:
                return tau, 0.0, "solved (active set)", True, "active set", None
            # a new set of binding rows (a jump, a new vertex): moves from the unconstrained optimum
            tau = g.solve_stacked(self._C, self._d, u_ref, start=_NONE, moves=self.cold_moves)
            if tau is not None:
                return tau, 0.0, "solved (active set, cold start)", True, "active set cold", None
        if self.qp_screen is not None:
            out = self._solve_screened(u_ref, self._AM @ u_ref - self._lb)
            if out is not None:
                return out
        self.screen_stats["full"] += 1
        tau, slack, sstat, ok = self.qp.solve(self._AM, self._lb, u_ref)
        if g is not None:
            g.set_from_duals(self.qp.last_y if ok else None)
        return tau, slack, sstat, ok, "osqp", self.qp

    def _solve_screened(self, u_ref: np.ndarray,
                        margin: np.ndarray) -> tuple[np.ndarray, float, str, bool, str, SlackQP | None] | None:
        """OSQP on a subset S of the rows: the screen_rows smallest margins at u_ref and the last
        active rows. The subset QP is a relaxation (fewer constraints), so if its optimum meets
        every other row it is the full QP's optimum. Rows it violates are added and it is
        re-solved (warm); None when the subset outgrows screen_capacity or OSQP does not solve
        it: the caller then solves the full QP."""
        m, cap, qp, g = self.m, self.screen_capacity, self.qp_screen, self.active_guess
        assert qp is not None
        sel = np.argpartition(margin, self.screen_rows)[:self.screen_rows]
        if g is not None and g.active.size:
            sel = np.union1d(sel, g.active[g.active < m])
        As = np.zeros((cap, self.n))
        ls = np.full(cap, -OSQP_INF)
        for _ in range(4):
            k = sel.size
            if k > cap:
                return None
            As[:k], ls[:k] = self._AM[sel], self._lb[sel]
            As[k:], ls[k:] = 0.0, -OSQP_INF
            tau, slack, sstat, ok = qp.solve(As, ls, u_ref)
            if not ok:
                return None
            resid = self._AM @ np.clip(tau, self._lo, self._hi) - self._lb
            bad = np.flatnonzero(resid < -self.feas_tol)
            new = np.setdiff1d(bad, sel, assume_unique=True)
            if bad.size and not new.size:
                return None  # the subset's own rows missed: the full QP (with refinement) decides
            if not new.size:
                self.screen_stats["screened"] += 1
                if g is not None and qp.last_y is not None:
                    y = np.zeros(m + self.n + 1)
                    y[sel] = qp.last_y[:k]
                    y[m:] = qp.last_y[cap:]
                    g.set_from_duals(y)
                return tau, slack, sstat + f" (screened {k} of {m} rows)", True, "osqp screened", None
            self.screen_stats["added_rows"] += int(new.size)
            sel = np.concatenate((sel, new[np.argsort(resid[new])]))
        return None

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


def _vec(x: object) -> np.ndarray:
    """x as a flat float64 array (no copy when it already is one)."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.ndim == 1:
        return x
    return np.asarray(x, float).reshape(-1)
