"""Barrier protocol: each barrier contributes a fixed number of affine rows in ddq.

Every row i encodes one control-barrier condition  A_i ddq >= b_i  at the current state,
and reports h_i, the barrier value whose superlevel set {h >= 0} is kept invariant.
Exponential (high-order) CBFs for relative degree 2 (positions, in torque):
    hdd + (k1 + k2) hd + k1 k2 h >= 0,   with hdd = a ddq + c
    <=>  a ddq >= -c - (k1 + k2) hd - k1 k2 h
which keeps psi1 = hd + k1 h >= 0 and h >= 0 invariant (poles -k1, -k2). Relative degree 1
(velocities):  hd = a ddq + c >= -k h  <=>  a ddq >= -c - k h.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from qp_filter.terms import StateView, Terms


class Barrier(ABC):
    """A group of `size` barrier rows (fixed, so the QP's sparsity never changes)."""

    name: str = "barrier"
    size: int = 0
    frames: tuple[str, ...] = ()
    direct_nominal: bool = False  # `nominal` gives the pass test's margins from motion-only terms

    @abstractmethod
    def fill(self, t: Terms, A: np.ndarray, b: np.ndarray, h: np.ndarray) -> None:
        """Write rows A (size x nv), bounds b (size) and values h (size) for state t."""

    @abstractmethod
    def values(self, t: StateView) -> np.ndarray:
        """Barrier values h (size) from positions/velocities only (no dynamics needed)."""

    def row_names(self) -> list[str]:
        return [f"{self.name}[{i}]" for i in range(self.size)]

    def nominal(self, t: Terms, ddq: np.ndarray, h: np.ndarray, m: np.ndarray) -> float:
        """For barriers with `direct_nominal`: the row margins m = A ddq - b at the
        acceleration ddq and the values h, computed from the motion-only terms t (frame
        [J | V | A0], no poses) without building the rows; returns max |b| (the rounding
        scale of the filter's pass test). Other barriers' margins come from their rows."""
        raise NotImplementedError(f"{type(self).__name__} has no direct nominal margin")

    def affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """For barriers whose rows A are constant and whose h and b are affine in x = [q; dq]:
        (A, Lh, ch, Lb, cb) with h = Lh x + ch and b = Lb x + cb. The filter then writes A
        once and computes h and b of all such barriers with one product per step (`fill`
        must give the same numbers). None (the default): rows come from `fill`."""
        return None


def second_order_bound(c: np.ndarray, h: np.ndarray, hd: np.ndarray, k1: float, k2: float) -> np.ndarray:
    """b = -c - (k1 + k2) hd - k1 k2 h for relative-degree-2 rows."""
    return -c - (k1 + k2) * hd - (k1 * k2) * h
