"""A fixed-sparsity OSQP problem for the CBF-QP, set up once and updated in place.

Decision variable x = [tau (n), s] (torques and one relaxation slack):
    min  1/2 |tau - tau_ref|^2 + 1/2 w s^2 + rho s
    s.t. A tau + s 1 >= lb           (m barrier rows, each normalised to a unit row)
         tau_min <= tau <= tau_max   (hard)
         s >= 0
The slack is the uniform relaxation of every barrier row, used in two phases: first the
slack is pinned to 0 (its bounds l = u = 0: the hard CBF-QP); only when OSQP reports that
problem infeasible (or fails) are its bounds opened to [0, inf) and the problem solved again,
which is always feasible and returns the least uniform violation s. (A single phase with a
large penalty rho needs rho above the *sum* of the active rows' multipliers, and a rho that
large stalls ADMM.) One slack instead of one per row keeps the KKT system small; the filter
brakes whenever s > 0, so per-row slacks would buy nothing. P is constant; only q, l and the dense block A change per step, through
`OSQP.update(q=, l=, Ax=)` (no new setup, no symbolic refactorisation), and the previous
primal/dual solution warm-starts the next solve.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, TypeGuard

import numpy as np
import scipy.sparse as sp

OSQP_INF = 1e30


@dataclass(frozen=True)
class QPSettings:
    """OSQP settings. OSQP's default eps 1e-3 leaves rows violated by up to ~1e-3; we polish
    (exact solve on the detected active set) and the filter re-checks every residual itself,
    so a loose ADMM stop is safe: an unpolished or inaccurate answer is caught there."""

    eps_abs: float = 1e-4
    eps_rel: float = 1e-4
    max_iter: int = 2000
    polish: bool = True
    slack_weight: float = 1.0
    slack_penalty: float = 1e3
    time_limit_s: float = 0.0  # 0: none
    rho: float = 0.1
    check_termination: int = 5
    adaptive_rho_interval: int = 0
    adaptive_rho: bool = True
    scaling: int = 10


class SlackQP:
    def __init__(self, n: int, m: int, tau_min: np.ndarray, tau_max: np.ndarray,
                 settings: QPSettings = QPSettings()) -> None:
        import osqp  # lazy: importing osqp costs ~0.5 s (its code generator pulls in jinja2)

        self.n, self.m, self.s = n, m, settings
        P = sp.diags(np.r_[np.ones(n), settings.slack_weight], format="csc")
        # explicit structure: column j < n holds A[:, j] (dense, zeros kept) and a 1 in
        # torque-box row m + j; the slack column holds ones in all m rows and in row m + n.
        indptr, indices = [0], []
        for j in range(n):
            indices += list(range(m)) + [m + j]
            indptr.append(len(indices))
        indices += list(range(m)) + [m + n]
        indptr.append(len(indices))
        self._ax = np.ones(len(indices))
        self._dense = self._ax[: n * (m + 1)].reshape(n, m + 1)  # view: column j's A part
        A = sp.csc_matrix((self._ax.copy(), np.array(indices), np.array(indptr)), shape=(m + n + 1, n + 1))
        self._l = np.r_[-OSQP_INF * np.ones(m), tau_min, 0.0]
        self._u = np.r_[OSQP_INF * np.ones(m), tau_max, OSQP_INF]
        self._q = np.r_[np.zeros(n), settings.slack_penalty]
        self.solver = osqp.OSQP()
        kw = dict(eps_abs=settings.eps_abs, eps_rel=settings.eps_rel, max_iter=settings.max_iter,
                  polishing=settings.polish, verbose=False, warm_starting=True, rho=settings.rho,
                  check_termination=settings.check_termination, scaling=settings.scaling,
                  adaptive_rho_interval=settings.adaptive_rho_interval, adaptive_rho=settings.adaptive_rho)
        if settings.time_limit_s > 0:
            kw["time_limit"] = settings.time_limit_s
        self.solver.setup(P, self._q, A, self._l, self._u, **kw)
        self.last_info: Any = None  # osqp's info namespace (status, status_val, iter, ...)
        self.last_y: np.ndarray | None = None  # duals of the last solve (None if unavailable)

    def solve(self, A: np.ndarray, lb: np.ndarray, tau_ref: np.ndarray) -> tuple[np.ndarray, float, str, bool]:
        """Returns (tau, slack, status text, hard problem solved?). Never raises."""
        m, n = self.m, self.n
        self._dense[:, :m] = A.T
        self._l[:m] = lb
        self._q[:n] = -tau_ref
        self._u[-1] = 0.0  # phase 1: hard constraints
        self._update(q=self._q, l=self._l, u=self._u, Ax=self._ax)
        st, x = self._solve()
        if int(st.status_val) == 1 and self._finite(x):  # OSQP_SOLVED
            return x[:n].copy(), 0.0, str(st.status), True
        first = str(st.status)
        self._u[-1] = OSQP_INF  # phase 2: least uniform violation
        self._update(u=self._u)
        st, x = self._solve()
        status = f"{first}; relaxed: {st.status}"
        if not self._finite(x):
            return np.zeros(n), float("inf"), status, False
        return x[:n].copy(), float(max(x[n], 0.0)), status, False

    # The public osqp API only (`OSQP.update`, `OSQP.solve`): it clips l and u to OSQP's
    # infinity and wraps the result in a namespace on every call, a few microseconds on the
    # OSQP paths only (measured in docs/qp_filter.md); the warm active set answers most steps.
    def _update(self, **data: np.ndarray) -> None:
        self.solver.update(**data)

    def _solve(self) -> tuple[Any, np.ndarray | None]:
        res = self.solver.solve(raise_error=False)
        self.last_info = res.info
        self.last_y = None if res.y is None else np.array(res.y, float)
        return res.info, res.x

    def refine(self, eps: float = 1e-8) -> tuple[np.ndarray, bool]:
        """Re-solve the last hard problem to tolerance `eps` (warm-started), then restore the
        fast settings. Used when a polished answer still misses a row by more than feas_tol."""
        self._u[-1] = 0.0
        self._update(u=self._u)
        self.solver.update_settings(eps_abs=eps, eps_rel=eps, max_iter=20 * self.s.max_iter)
        try:
            st, x = self._solve()
        finally:
            self.solver.update_settings(eps_abs=self.s.eps_abs, eps_rel=self.s.eps_rel, max_iter=self.s.max_iter)
        if int(st.status_val) == 1 and self._finite(x):
            return x[:self.n].copy(), True
        return np.zeros(self.n), False

    def _finite(self, x: np.ndarray | None) -> TypeGuard[np.ndarray]:
        return x is not None and x.shape == (self.n + 1,) and bool(np.all(np.isfinite(x)))
