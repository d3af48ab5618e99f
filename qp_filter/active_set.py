"""Exact solve of the torque CBF-QP on a guessed active set (warm start from the last step).

    min 1/2 |tau - u|^2   s.t.   A tau >= lb,   lo <= tau <= hi

Stack all constraints as C tau >= d, C = [A; I; -I], d = [lb; lo; -hi], and write the
active ones as G tau = g. The stationary point on that set is tau = u + G^T lam with
(G G^T) lam = g - G u. Since P = I the QP is strictly convex, so tau is its unique optimum
iff the KKT conditions hold: lam >= 0, G tau = g, and every other row and bound holds.
These conditions are verified numerically on the returned tau; a guess that fails them
is repaired by a few primal-dual active-set moves (add the most violated row, drop the most
negative multiplier). If it still fails, None is returned and the caller solves with OSQP.
The answer is the same optimum OSQP's polish step computes, without the ADMM iterations.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import (
    dposv,  # Cholesky solve, far less call overhead than np.linalg
)

_EMPTY = np.zeros(0)
_EMPTY.setflags(write=False)


class ActiveSetGuess:
    """Active constraints of the previous step's solution, as indices into the stacked
    system C tau >= d with C = [A; I; -I] and d = [lb; lo; -hi] (m rows, n lower, n upper)."""

    def __init__(self, m: int, n: int, tol: float = 1e-9, moves: int = 4) -> None:
        self.m, self.n = m, n
        self.active = np.zeros(0, dtype=np.intp)
        self.tol, self.moves = float(tol), int(moves)
        self._E = np.vstack([np.eye(n), -np.eye(n)])
        self.hits = 0
        self.misses = 0
        self.resid: np.ndarray | None = None  # C tau - d at the last verified answer

    def set_from_duals(self, y: np.ndarray | None) -> None:
        """OSQP duals of [A rows (m), box rows (n), slack]: y < 0 lower-active, y > 0 upper."""
        m, n = self.m, self.n
        if y is None or y.shape[0] < m + n or not np.isfinite(y).all():
            self.active = np.zeros(0, dtype=np.intp)
            return
        yb = y[m:m + n]
        self.active = np.concatenate((np.flatnonzero(y[:m] < -self.tol), m + np.flatnonzero(yb < -self.tol),
                                      m + n + np.flatnonzero(yb > self.tol)))

    def solve(self, A: np.ndarray, lb: np.ndarray, u: np.ndarray, lo: np.ndarray,
              hi: np.ndarray) -> np.ndarray | None:
        """The QP's optimum if a few moves from the guess reach a verified KKT point, else None."""
        return self.solve_stacked(np.concatenate((A, self._E)), np.concatenate((lb, lo, -hi)), u)

    def solve_stacked(self, C: np.ndarray, d: np.ndarray, u: np.ndarray,
                      start: np.ndarray | None = None, moves: int | None = None) -> np.ndarray | None:
        """As `solve`, on the stacked system (C, d) (m + 2n rows); `start` replaces the guess.
        On success `self.resid` holds C tau - d (the caller's residual check reuses it)."""
        act = self.active if start is None else start
        tol = self.tol
        for _ in range((self.moves if moves is None else moves) + 1):
            point = self._stationary(C, d, u, act)
            if point is None:
                break
            tau, lam, resid = point
            worst = int(resid.argmin())
            lam_min = float(lam.min()) if lam.size else 0.0
            if lam_min >= -tol and resid[worst] >= -tol:  # KKT: dual and primal feasible
                self.active = act if lam_min > 0.0 else act[lam > 0.0]
                self.hits += 1
                self.resid = resid
                return tau.copy() if act.size == 0 else tau
            # drop the most negative multiplier, else add the most violated constraint
            act = np.delete(act, int(lam.argmin())) if lam_min < -tol else np.append(act, worst)
        self.misses += 1
        self.resid = None
        return None

    def _stationary(self, C: np.ndarray, d: np.ndarray, u: np.ndarray,
                    act: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(tau, lam, C tau - d) at the stationary point tau = u + G^T lam of the rows `act`
        (G = C[act], (G G^T) lam = g - G u), None when there are more rows than variables, G G^T
        is not positive definite (dependent rows), or G tau = g misses:
        |G tau - g|_2 > tol (1 + |g|_2) (a NaN misses it)."""
        if act.size > self.n:
            return None
        if act.size == 0:
            resid = C @ u
            resid -= d
            return u, _EMPTY, resid
        G, g = C[act], d[act]
        _, lam, info = dposv(G @ G.T, g - G @ u)
        if info != 0:
            return None
        tau = u + lam @ G
        resid = C @ tau
        resid -= d
        ra = resid[act]
        if not float(ra @ ra) <= self.tol * self.tol * (1.0 + float(g @ g)):
            return None
        return tau, lam, resid
