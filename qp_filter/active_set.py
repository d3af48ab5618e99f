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
from scipy.linalg.lapack import dposv  # Cholesky solve, far less call overhead than np.linalg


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
        tol, n = self.tol, self.n
        for _ in range((self.moves if moves is None else moves) + 1):
            k = act.size
            if k > n:
                break
            if k == 0:
                tau, lam = u, None
            else:
                G = C[act]
                g = d[act]
                _, lam, info = dposv(G @ G.T, g - G @ u)
                if info != 0:  # G G^T not positive definite: dependent active rows
                    break
                tau = u + lam @ G
            resid = C @ tau
            resid -= d
            if k:  # G tau = g: |G tau - g|_2 <= tol (1 + |g|_2) (a NaN fails it)
                ra = resid[act]
                if not float(ra @ ra) <= tol * tol * (1.0 + float(g @ g)):
                    break
            worst = int(resid.argmin())
            lam_min = float(lam.min()) if k else 0.0
            if lam_min >= -tol and resid[worst] >= -tol:
                self.active = act if k == 0 or lam_min > 0.0 else act[lam > 0.0]
                self.hits += 1
                self.resid = resid
                return tau.copy() if k == 0 else tau
            if lam_min < -tol:  # drop the most negative multiplier
                act = np.delete(act, int(lam.argmin()))
            else:  # add the most violated constraint
                act = np.append(act, worst)
        self.misses += 1
        self.resid = None
        return None
