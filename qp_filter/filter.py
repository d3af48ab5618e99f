"""CBF-QP safety filter over Pinocchio dynamics, solved with OSQP at control rate.

Decision variable: joint torques tau (N m). Why torques: they are what the robot (and
MuJoCo's motors) take, torque limits are then plain variable bounds, P = I never changes,
and the objective |tau - tau_ref|^2 measures the intervention in the command's own units.
Each barrier row  a ddq >= b  becomes, with ddq = M^-1 (tau - bias),
    (a M^-1) tau >= b + a M^-1 bias,
normalised to a unit row so one tolerance (N m) fits all. If u_ref already satisfies every
row and the torque box it is returned unchanged (status "pass"): first by the certified
nominal test (`_nominal_passes`: margins a ddq_ref - b at ddq_ref = M^-1 (u_ref - bias), no
torque rows built), else by the torque-row check. Otherwise the QP is solved: the warm
active set, a cold-start active set, then OSQP (`qp.SlackQP`; screened to a row subset when
the rows are many); the true row residuals of the answer are checked on every row, and any
failure or any needed slack yields the braking fallback (status "brake"), never an
exception. For joint limits and speed caps the pass test runs first as one compiled call
(`qp_filter.compiled_pass`, path "compiled pass test"). Between full evaluations, the dwell
certificate (`qp_filter.dwell`, joint limits and speed caps only) proves the pass test's
verdict from one ABA pass (path "certified dwell").
`FilterResult.path` names what answered. One Pinocchio pass per call
(`RobotModel.dynamics`); the pass test and the QP read the same terms.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ir.timing import deadline_seconds
from qp_filter.active_set import ActiveSetGuess
from qp_filter.barriers.base import Barrier
from qp_filter.barriers.torque_limits import TorqueLimits
from qp_filter.brake import brake_torque
from qp_filter.compiled_pass import CompiledPassTest
from qp_filter.dwell import DwellCertificate
from qp_filter.model import RobotModel
from qp_filter.qp import OSQP_INF, QPSettings, SlackQP
from qp_filter.result import BRAKE, MODIFIED, PASS, FilterResult, compiled_pass_result
from qp_filter.terms import Terms

_NONE = np.zeros(0, dtype=np.intp)
_CERTIFIED = CompiledPassTest.CERTIFIED
_Solved = tuple[np.ndarray, float, str, bool, str, SlackQP | None]
"""(tau, slack, solver status, hard QP solved?, path, the OSQP problem used or None)."""


@dataclass
class _AffineRows:
    """State-affine rows (joint limits): constant A, and [h; b; A ddq - b] = W [q; dq; ddq] + c.

    `sl` is where the k rows sit in the stacked system (a slice when contiguous)."""

    sl: slice | np.ndarray
    k: int
    A: np.ndarray
    W: np.ndarray
    c: np.ndarray

    @classmethod
    def build(cls, barriers: Sequence[Barrier], slices: Sequence[slice], n: int) -> _AffineRows | None:
        parts = [(sl, a) for b, sl in zip(barriers, slices, strict=True) if (a := b.affine()) is not None]
        if not parts:
            return None
        rows = np.concatenate([np.arange(sl.start, sl.stop) for sl, _ in parts])
        k = rows.size
        A = np.vstack([a[0] for _, a in parts])
        W = np.zeros((3 * k, 3 * n))
        W[:k, :2 * n] = np.vstack([a[1] for _, a in parts])
        W[k:2 * k, :2 * n] = np.vstack([a[3] for _, a in parts])
        W[2 * k:, :2 * n] = -W[k:2 * k, :2 * n]
        W[2 * k:, 2 * n:] = A
        cb = np.concatenate([a[4] for _, a in parts])
        c = np.concatenate([a[2] for _, a in parts] + [cb, -cb])
        contiguous = np.array_equal(rows, np.arange(rows[0], rows[-1] + 1))
        return cls(slice(int(rows[0]), int(rows[-1]) + 1) if contiguous else rows, k, A, W, c)


class CBFQPFilter:
    def __init__(self, model: RobotModel, barriers: Sequence[Barrier], torque_limits: TorqueLimits | None = None,
                 settings: QPSettings = QPSettings(), feas_tol: float = 1e-5, active_tol: float = 1e-4,
                 skip_if_safe: bool = True, brake_gain: float = 8.0, saturate_reference: bool = False,
                 warm_active_set: bool = True, deadline_s: float | None = None, pass_test: bool = True,
                 screen_rows: int = 24, screen_capacity: int = 64, dwell: bool = True,
                 compiled: bool = True) -> None:
        """`deadline_s`: the control period's budget for one `filter` call (s); an answer later
        than that is void and the braking fallback is returned instead (status "brake",
        reason "deadline missed ..."). None: no deadline.

        `pass_test`: try the certified nominal test first (see `_nominal_passes`); it never
        changes an answer, only how fast a pass is found. `screen_rows` / `screen_capacity`:
        with more than `screen_capacity` rows, OSQP first gets the `screen_rows` rows of
        smallest margin at u_ref (plus the last active ones), every other row is checked on
        its answer and violated ones are added (up to `screen_capacity`), else the full QP.

        `dwell`: between full evaluations, certify passes without dynamics where the barrier
        set allows it (`qp_filter.dwell`, joint limits and speed caps only); like the pass
        test it never changes an answer.

        `compiled`: run the direct pass test as one compiled call first where the set, the model
        and numba allow it (`qp_filter.compiled_pass`: joint limits and speed caps on a model
        with armature); it never changes an answer either."""
        self.deadline_s = deadline_seconds(deadline_s)
        if not 1 <= screen_rows <= screen_capacity:
            raise ValueError(f"need 1 <= screen_rows <= screen_capacity, got {screen_rows}, {screen_capacity}")
        self.model = model
        self.barriers = list(barriers)
        self.n = model.nv
        self.torque = torque_limits or TorqueLimits(tuple(model.tau_max))
        self.frames = tuple(dict.fromkeys(f for b in self.barriers for f in b.frames))
        for f in self.frames:
            if f not in model.points:
                raise ValueError(f"barrier needs point {f!r}; register it with model.add_point")
        self._layout_rows()
        self._torque_system(settings, int(screen_rows), int(screen_capacity))
        self.feas_tol, self.active_tol = float(feas_tol), float(active_tol)
        self.skip_if_safe, self.brake_gain = bool(skip_if_safe), float(brake_gain)
        self.pass_test = bool(pass_test)
        # saturate_reference: the motors clip anyway (robosuite does), so compare against the
        # clipped reference and do not count plain saturation as an intervention
        self.saturate_reference = bool(saturate_reference)
        self._t_terms = 0.0
        # exact KKT solve on the previous step's active set; OSQP only when that fails
        self.active_guess = ActiveSetGuess(self.m, self.n) if warm_active_set else None
        self.cold_moves = 3 * self.n
        self._active_thr = np.r_[np.full(self.m, self.active_tol), np.full(2 * self.n, 1e-6)]
        self._last_terms: Terms | None = None
        self.screen_stats = {"screened": 0, "added_rows": 0, "full": 0}
        self.dwell = self._make_dwell() if dwell and self.pass_test and self.skip_if_safe else None
        if self.dwell is not None:  # [q; dq; u] of the finiteness check lands where the certificate reads it
            self._z = self.dwell.z[:3 * self.n]
        self.compiled = self._make_compiled() if compiled and self.pass_test and self.skip_if_safe else None

    def _make_dwell(self) -> DwellCertificate | None:
        aff = self._aff
        W, c = (aff.W, aff.c) if aff is not None else (None, None)
        return DwellCertificate.build(self.model, self.barriers, self._slot, W, c, self._umax)

    def _make_compiled(self) -> CompiledPassTest | None:
        aff = self._aff
        W, c = (aff.W, aff.c) if aff is not None else (None, None)
        return CompiledPassTest.build(self.model, self.barriers, W, c, self._lo, self._hi, self.saturate_reference)

    def _layout_rows(self) -> None:
        """Row slices, names, the acceleration-space buffers A ddq >= b, h, and the nominal
        margins, one preallocated view per barrier; constant affine rows written once."""
        n = self.n
        self.m = m = sum(b.size for b in self.barriers)
        if m == 0:
            raise ValueError("the filter needs at least one barrier row")
        self._slices: list[slice] = []
        i = 0
        for b in self.barriers:
            self._slices.append(slice(i, i + b.size))
            i += b.size
        self.names = [nm for b in self.barriers for nm in b.row_names()]
        self.tau_names = [f"tau{j + 1}_{s}" for s in ("min", "max") for j in range(n)]
        self._all_names = self.names + self.tau_names
        self._A, self._b, self._h, self._mn = np.zeros((m, n)), np.zeros(m), np.zeros(m), np.zeros(m)
        self._z = np.zeros(3 * n)  # [q; dq; ddq_ref] (first [q; dq; u_ref] for the finiteness check)
        self._aff = _AffineRows.build(self.barriers, self._slices, n)
        if self._aff is not None:
            self._A[self._aff.sl] = self._aff.A
        self._views = [(b, self._A[sl], self._b[sl], self._h[sl], self._mn[sl])
                       for b, sl in zip(self.barriers, self._slices, strict=True) if b.affine() is None]
        self._direct = all(b.direct_nominal for b, *_ in self._views)
        self._slot = self.model.slots(self.frames)

    def _torque_system(self, settings: QPSettings, screen_rows: int, screen_capacity: int) -> None:
        """C tau >= d with C = [A M^-1 / |.|; I; -I], d = [lb; lo; -hi], and the OSQP problems."""
        m, n = self.m, self.n
        self._lo, self._hi = self.torque.lower, self.torque.upper
        self._umax = float(np.abs(np.r_[self._lo, self._hi]).max())
        self._C = np.zeros((m + 2 * n, n))
        self._C[m:m + n] = np.eye(n)
        self._C[m + n:] = -np.eye(n)
        self._d = np.r_[np.zeros(m), self._lo, -self._hi]
        self._AM, self._lb = self._C[:m], self._d[:m]
        self.qp = SlackQP(n, m, self._lo, self._hi, settings)
        self.screen_rows, self.screen_capacity = screen_rows, screen_capacity
        self.qp_screen = SlackQP(n, screen_capacity, self._lo, self._hi, settings) if m > screen_capacity else None

    # ------------------------------------------------------------------ helpers
    def _dynamics(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M^-1, bias, K = [J | V | A0] of the filter's points): the step's one Pinocchio pass."""
        t0 = time.perf_counter()
        Minv, bias = self.model.dynamics(q, dq)
        K = self.model.frame_motion(self.frames, dq)
        self._t_terms = time.perf_counter() - t0
        return Minv, bias, K

    def _affine(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray | None:
        """[h; b; A ddq - b] of the state-affine rows (one product), None when there are none."""
        aff = self._aff
        if aff is None:
            return None
        z = self._z
        np.concatenate((q, dq, ddq), out=z)
        y = aff.W @ z
        y += aff.c
        return y

    def _store_affine(self, y: np.ndarray | None) -> None:
        """The affine rows' h and b from `_affine` into the row buffers."""
        if y is not None and self._aff is not None:
            k, sl = self._aff.k, self._aff.sl
            self._h[sl], self._b[sl] = y[:k], y[k:2 * k]

    def _full_terms(self, q: np.ndarray, dq: np.ndarray, K: np.ndarray, Minv: np.ndarray,
                    bias: np.ndarray) -> Terms:
        """The step's full terms (poses, M) from the same Pinocchio pass, and every
        non-affine barrier's rows into the buffers."""
        t = self.model.terms(q, dq, self.frames, K, Minv, bias)
        for bar, A, b, h, _ in self._views:
            bar.fill(t, A, b, h)
        return t

    def _fill(self, q: np.ndarray, dq: np.ndarray) -> Terms:
        """Pinocchio terms, then every barrier's acceleration-space rows into the buffers."""
        q, dq = _vec(q), _vec(dq)
        Minv, bias, K = self._dynamics(q, dq)
        self._store_affine(self._affine(q, dq, np.zeros(self.n)))
        return self._full_terms(q, dq, K, Minv, bias)

    def _torque_rows(self, t: Terms) -> None:
        """C[:m], d[:m] <- the unit-normalised torque rows (a M^-1) tau >= b + a M^-1 bias."""
        AM, lb = self._AM, self._lb
        np.matmul(self._A, t.Minv, out=AM)
        np.matmul(AM, t.bias, out=lb)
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

    def rows(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, Terms]:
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
        cp = self._compiled_now()
        if cp is not None:  # the compiled pass test first (`qp_filter.compiled_pass`), inlined: hot path
            try:
                code, h = cp.kernel(q, dq, u_ref, *cp.kargs)
            except Exception:  # e.g. not float64 vectors (numba's dispatch): the full path converts and decides
                code, h = CompiledPassTest.NOT_APPLICABLE, math.nan
            if code == _CERTIFIED:
                took = time.perf_counter() - t0
                r = compiled_pass_result(cp.ub.copy(), h, took)
                if self.deadline_s is None or took <= self.deadline_s:
                    return r
                self._last_terms = None  # the brake recomputes this state's terms
                return self._late(r, q, dq, t0)
        r = self._filter(q, dq, u_ref, t0)
        if self.deadline_s is not None and r.status != BRAKE and time.perf_counter() - t0 > self.deadline_s:
            return self._late(r, q, dq, t0)
        return r

    def _compiled_now(self) -> CompiledPassTest | None:
        """The compiled pass test for the model as it is now (a fresh copy after a model change)."""
        cp = self.compiled
        if cp is not None and cp.version != self.model.version:
            cp.release()
            cp = self.compiled = self._make_compiled()
        return cp

    def compiled_torque(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> tuple[np.ndarray, float] | None:
        """The compiled pass test alone, for callers that count passes themselves (the robosuite
        wrapper): (u, min h) exactly as `filter` returns them on its path "compiled pass test"
        (u a fresh copy of the compared command) when the test certifies this call, else None:
        then `filter(q, dq, u_ref)` decides the call (it runs the test again). Always None with
        a deadline (`filter` times the call), without the compiled test, or for inputs the
        kernel does not take."""
        return self.compiled_pass_function()(q, dq, u_ref)

    def compiled_pass_function(self) -> Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, float] | None]:
        """`compiled_torque` as a function with the kernel and its arguments bound (the hot loop
        of the robosuite wrapper). It answers None, as `compiled_torque` would, whenever this
        filter has a deadline, its compiled copy was replaced or dropped, or the model changed
        since (then `filter` makes the fresh copy and the caller asks for a new function)."""
        cp = self._compiled_now()
        if cp is None or self.deadline_s is not None:
            return _no_compiled_pass
        kernel, (P, I, S), ub, model, version = cp.kernel, cp.kargs, cp.ub, self.model, cp.version

        def compiled_pass(q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> tuple[np.ndarray, float] | None:
            if model.version != version or self.compiled is not cp or self.deadline_s is not None:
                return None
            try:
                code, h = kernel(q, dq, u_ref, P, I, S)
            except Exception:  # not float64 vectors: `filter` converts and decides
                return None
            return (ub.copy(), h) if code == _CERTIFIED else None

        return compiled_pass

    def _late(self, r: FilterResult, q: np.ndarray, dq: np.ndarray, t0: float) -> FilterResult:
        """An answer past the deadline is void: the braking fallback instead (status brake)."""
        took = time.perf_counter() - t0
        deadline = self.deadline_s if self.deadline_s is not None else 0.0
        dq = np.asarray(dq, float).reshape(-1)
        terms = self._last_terms or self._terms_or_none(q, dq)
        late = self._brake(terms, dq, t0, f"deadline missed: {took * 1e6:.0f} us > {deadline * 1e6:.0f} us",
                           "deadline")
        late.min_barrier, late.timings = r.min_barrier, r.timings
        return late

    def _finite(self, q: np.ndarray, dq: np.ndarray, u: np.ndarray) -> bool:
        """All entries finite: one sum (finite iff every term is, barring overflow, which the
        exact check then decides)."""
        z = self._z
        np.concatenate((q, dq, u), out=z)
        return math.isfinite(float(np.add.reduce(z))) or bool(np.isfinite(z).all())

    def _filter(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray, t0: float) -> FilterResult:
        q, dq, u_ref = _vec(q), _vec(dq), _vec(u_ref)
        if q.size != self.n or dq.size != self.n or u_ref.size != self.n:
            raise ValueError(f"q, dq, u_ref must have {self.n} entries each")
        terms: Terms | None = None
        self._last_terms = None
        try:
            if not self._finite(q, dq, u_ref):
                return self._brake(None, dq, t0, "non-finite input", "invalid_input")
            if self.saturate_reference:
                u_ref = np.minimum(np.maximum(u_ref, self._lo), self._hi)
            in_box = self.saturate_reference or bool((np.abs(u_ref) <= self._hi).all())  # symmetric box
            certified = self._certified(q, dq, u_ref, in_box, t0)
            if certified is not None:
                return certified
            Minv, bias, K = self._dynamics(q, dq)
            if self.dwell is not None:
                self.dwell.anchor(q, dq, K)
            if self.skip_if_safe and in_box and self.pass_test:
                passed, h_min, y, full = self._nominal_passes(q, dq, u_ref, Minv, bias, K)
                if passed:
                    return self._pass(u_ref, t0, h_min, "pass test")
            else:
                y, full = self._affine(q, dq, np.zeros(self.n)), None
            self._store_affine(y)
            terms = self._last_terms = full if full is not None else self._full_terms(q, dq, K, Minv, bias)
            return self._decide(terms, u_ref, in_box, t0)
        except Exception as e:  # fail safe: any error inside the filter brakes
            return self._brake(terms, dq, t0, f"{type(e).__name__}: {e}", "error")

    def _certified(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray, in_box: bool,
                   t0: float) -> FilterResult | None:
        """The dwell certificate's pass (`qp_filter.dwell`: the verdict the full pass test would
        give, without M^-1 or frame terms), or None: then the full evaluation decides."""
        if self.dwell is None or not in_box:
            return None
        h_cert = self.dwell.certify(q, dq, u_ref)  # reads the [q; dq] that _finite wrote
        if h_cert is None:
            return None
        self._t_terms = 0.0
        return self._pass(u_ref, t0, h_cert, "certified dwell")

    def _pass(self, u_ref: np.ndarray, t0: float, h_min: float, path: str, t1: float | None = None) -> FilterResult:
        t2 = time.perf_counter()
        build = (t2 if t1 is None else t1) - t0 - self._t_terms
        return FilterResult(u=u_ref.copy(), status=PASS, solve_time_s=t2 - t0, solver_status="skipped",
                            min_barrier=h_min, path=path, timings={"terms": self._t_terms, "build": build, "solve": 0.0})

    def _nominal_passes(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray, Minv: np.ndarray,
                        bias: np.ndarray, K: np.ndarray) -> tuple[bool, float, np.ndarray | None, Terms | None]:
        """Certified pass test at the nominal command, before any torque row is built.

        Every row is affine in the torque: a_i ddq >= b_i with ddq = M^-1 (u - bias). At
        ddq_ref = M^-1 (u_ref - bias) the margin a_i ddq_ref - b_i equals the torque row's
        margin times its norm |a_i M^-1| > 0, so margins >= delta on every row mean u_ref is
        feasible for the hard QP, hence its optimum (the objective |tau - u_ref|^2 is 0 there
        and positive elsewhere). delta = 1e-9 (1 + |b| + |M^-1| (|u_ref| + |bias|)) (max
        norms) dominates the rounding of both evaluations by orders of magnitude, so a pass
        here is a pass of the torque-row check as well; anything closer goes to that check.
        When every non-affine barrier has a `direct_nominal` margin (joint limits and speed caps,
        the robosuite lab set) the margins come without building any row: the affine joint
        rows in one product, the speed rows from s^T [J | s | a0]; otherwise the rows are
        built (as the QP needs them anyway if the test fails) and margins = A ddq_ref - b in
        one product. A NaN anywhere fails the test. Returns (passed, min h, the affine rows'
        [h; b; margin], the full terms with every row filled, or None when no row was built)."""
        ddq = Minv @ (u_ref - bias)
        y = self._affine(q, dq, ddq)
        if not self._direct:  # the rows themselves (kept for the QP if the test fails)
            self._store_affine(y)
            full = self._full_terms(q, dq, K, Minv, bias)
            mn, b = self._A @ ddq, self._b
            mn -= b
            delta = self._delta(max(b.max(), -b.min()), Minv, bias)
            return bool(mn.min() >= delta), float(self._h.min()), y, full
        mins: list[float] = []
        hmins: list[float] = []
        bmax = 0.0
        if y is not None:
            k = y.shape[0] // 3
            mins.append(float(y[2 * k:].min()))
            hmins.append(float(y[:k].min()))
            bmax = float(np.abs(y).max())  # >= max |b| of these rows
        if self._views:
            t = Terms(q, dq, self._slot, None, K, None, Minv, bias)
            for bar, _, _, h, mn in self._views:
                bmax = max(bmax, bar.nominal(t, ddq, h, mn))
                mins.append(float(mn.min()))
                hmins.append(float(h.min()))
        delta = self._delta(bmax, Minv, bias)
        return all(x >= delta for x in mins), min(hmins), y, None

    def _delta(self, bmax: float, Minv: np.ndarray, bias: np.ndarray) -> float:
        """The pass test's rounding margin 1e-9 (1 + |b| + |M^-1| (tau_max + |bias|)) (max norms;
        |M^-1|max is M^-1's largest entry, on its diagonal as M^-1 is SPD)."""
        return 1e-9 * (1.0 + float(bmax) + float(Minv.max()) * (self._umax + float(np.abs(bias).max())))

    def passes_nominal(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> bool:
        """The certified nominal test alone at (q, dq, u_ref) (u_ref taken as is)."""
        q, dq, u_ref = _vec(q), _vec(dq), _vec(u_ref)
        Minv, bias, K = self._dynamics(q, dq)
        return self._nominal_passes(q, dq, u_ref, Minv, bias, K)[0]

    def _decide(self, terms: Terms, u_ref: np.ndarray, in_box: bool, t0: float) -> FilterResult:
        """The torque-row check, else the QP, its answer verified on every row and bound."""
        self._torque_rows(terms)
        A, lb, h_min = self._AM, self._lb, float(self._h.min())
        t1 = time.perf_counter()
        if not math.isfinite(float(A.sum()) + float(lb.sum())):  # any NaN / inf (or overflow): brake
            return self._brake(terms, terms.dq, t0, "non-finite barrier rows", "invalid_rows")
        if self.skip_if_safe and in_box and (A @ u_ref - lb).min() >= 0.0:
            return self._pass(u_ref, t0, h_min, "pass", t1)
        tau, slack, sstat, ok, path, qp = self._solve(u_ref)
        tau, full, sstat = self._verify(tau, sstat, ok, qp)
        resid = full[:self.m]
        unmet = (resid < -self.feas_tol).nonzero()[0]
        timings = {"terms": self._t_terms, "build": t1 - t0 - self._t_terms, "solve": time.perf_counter() - t1}
        if not ok or unmet.size:
            why = (f"hard CBF-QP not solved ({sstat}), least violation {slack:.3g}" if not ok
                   else f"{unmet.size} barrier row(s) unmet by the solution (worst {resid.min():.3g} N m)")
            r = self._brake(terms, terms.dq, t0, why, sstat)
            r.unmet = tuple(self.names[i] for i in unmet)
            r.slack, r.min_barrier, r.timings = slack, h_min, timings
            return r
        names = self._all_names  # rows (binding within active_tol), then torque bounds (1e-6)
        active = tuple(names[i] for i in (full <= self._active_thr).nonzero()[0])
        return FilterResult(u=tau, status=MODIFIED, active=active, slack=slack,
                            solve_time_s=time.perf_counter() - t0, solver_status=sstat,
                            min_barrier=h_min, timings=timings, path=path)

    def _verify(self, tau: np.ndarray, sstat: str, ok: bool,
                qp: SlackQP | None) -> tuple[np.ndarray, np.ndarray, str]:
        """tau clipped to the box and every row and bound at it ([A tau - lb; tau - lo; hi - tau]);
        an OSQP answer that misses a row by more than feas_tol is refined once (eps 1e-8)."""
        tau = np.minimum(np.maximum(tau, self._lo), self._hi)
        full = self._C @ tau
        full -= self._d
        resid = full[:self.m]
        if not (ok and qp is not None and (resid < -self.feas_tol).any()):
            return tau, full, sstat
        tau2, ok2 = qp.refine()
        tau2 = np.minimum(np.maximum(tau2, self._lo), self._hi)
        full2 = self._C @ tau2 - self._d
        if not (ok2 and full2[:self.m].min() > resid.min()):
            return tau, full, sstat
        if self.active_guess is not None and qp is self.qp:
            self.active_guess.set_from_duals(qp.last_y)
        return tau2, full2, sstat + "; refined"

    def _solve(self, u_ref: np.ndarray) -> _Solved:
        """The warm active-set KKT point when it verifies, else OSQP, screened when the rows are
        many (its duals then seed the next step's guess)."""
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

    def _solve_screened(self, u_ref: np.ndarray, margin: np.ndarray) -> _Solved | None:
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
                self._seed_from_screen(sel, qp)
                return tau, slack, sstat + f" (screened {k} of {m} rows)", True, "osqp screened", None
            self.screen_stats["added_rows"] += int(new.size)
            sel = np.concatenate((sel, new[np.argsort(resid[new])]))
        return None

    def _seed_from_screen(self, sel: np.ndarray, qp: SlackQP) -> None:
        """The next step's active-set guess from a screened solve's duals (rows of S, the box)."""
        self.screen_stats["screened"] += 1
        g, m = self.active_guess, self.m
        if g is not None and qp.last_y is not None:
            y = np.zeros(m + self.n + 1)
            y[sel] = qp.last_y[:sel.size]
            y[m:] = qp.last_y[self.screen_capacity:]
            g.set_from_duals(y)

    def brake(self, q: np.ndarray, dq: np.ndarray) -> FilterResult:
        """The braking command alone (Shield calls this when a semantic monitor blocks)."""
        t0 = time.perf_counter()
        return self._brake(self._terms_or_none(q, dq), np.asarray(dq, float), t0, "brake requested", "brake")

    def _terms_or_none(self, q: np.ndarray, dq: np.ndarray) -> Terms | None:
        """Dynamics terms for the brake (None when they cannot be computed: pure damping)."""
        try:
            return self.model.compute(np.asarray(q, float), np.asarray(dq, float))
        except Exception:
            return None

    def _brake(self, terms: Terms | None, dq: np.ndarray, t0: float, reason: str, sstat: str) -> FilterResult:
        u = brake_torque(terms, dq, self.torque.upper, k=self.brake_gain)
        return FilterResult(u=u, status=BRAKE, solve_time_s=time.perf_counter() - t0, solver_status=sstat,
                            reason=reason)


def _no_compiled_pass(q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> None:
    """`compiled_pass_function` where the filter has no compiled pass test (or a deadline)."""
    return None


def _vec(x: object) -> np.ndarray:
    """x as a flat float64 array (no copy when it already is one)."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.ndim == 1:
        return x
    return np.asarray(x, float).reshape(-1)
