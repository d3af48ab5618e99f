"""Per-step kinematic and dynamic terms handed from the model to the barriers.

Frames are expressed in the world-aligned frame at the frame origin (Pinocchio's
LOCAL_WORLD_ALIGNED): `J` is 6 x nv with linear rows first, so that the point's
acceleration is `J[:3] @ ddq + a0[:3]` and the angular acceleration `J[3:] @ ddq + a0[3:]`,
where `a0` is the classical drift acceleration (the value at ddq = 0, i.e. dJ/dt dq).

A model's `compute` stacks the frames (one slot per distinct point): `P` (F, 3), `R`
(F, 3, 3) and `K` (F, 6, nv + 2) = [J | V | A0] per frame, i.e. the Jacobian, the velocity
(linear then angular) and the drift acceleration side by side, so that one product n^T K_p
gives a row's n^T J, n^T v and n^T a0 at once; `J`, `V`, `A0` are views of K, and
`slot[name]` is the row of a named frame. The barriers' row fills read these arrays directly
(no per-frame Python objects); `frames[name]` gives the same numbers as a `FrameTerms`,
built on first access.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass
class FrameTerms:
    """Position p (m), rotation R, linear velocity v (m/s), angular velocity w (rad/s);
    Jacobian J (6 x nv) and drift acceleration a0 (6) when computed from a model."""

    p: np.ndarray
    R: np.ndarray
    v: np.ndarray
    w: np.ndarray
    J: np.ndarray | None = None
    a0: np.ndarray | None = None


class _StackedFrames(Mapping[str, FrameTerms]):
    """name -> FrameTerms views into the stacked arrays, made when first asked for."""

    def __init__(self, t: Terms) -> None:
        self._t = t
        self._made: dict[str, FrameTerms] = {}

    def __getitem__(self, name: str) -> FrameTerms:
        f = self._made.get(name)
        if f is None:
            t = self._t
            i = t.slot[name]  # KeyError for an unknown frame, as a dict would raise
            K = t.K[i]
            f = FrameTerms(p=t.P[i], R=t._H[i, :3, :3], v=K[:3, -2], w=K[3:, -2], J=K[:, :-2], a0=K[:, -1])
            self._made[name] = f
        return f

    def __iter__(self) -> Iterator[str]:
        return iter(self._t.slot)

    def __len__(self) -> int:
        return len(self._t.slot)


class StateView(Protocol):
    """What `Barrier.values` reads: joint state and named frames (model terms or a probe)."""

    q: np.ndarray
    dq: np.ndarray

    @property
    def frames(self) -> Mapping[str, FrameTerms]: ...


@dataclass
class ProbeTerms:
    """Barrier inputs measured in a simulator (positions, velocities; no dynamics)."""

    q: np.ndarray
    dq: np.ndarray
    frames: Mapping[str, FrameTerms]


_NO_POSES = np.zeros((0, 4, 4))
_NO_POSES.setflags(write=False)


class Terms:
    """Robot state and dynamics at one step from a model: M(q) ddq + bias(q, dq) = tau.

    bias = Coriolis/centrifugal + gravity + joint damping. Minv = M^-1. Frames stacked: H
    (F, 4, 4) homogeneous poses, K = [J | V | A0] (F, 6, nv + 2), slot[name] the row of a
    named frame; M given by its upper triangle (mirrored when `M` is first read). Motion-only
    terms (the filter's pass test) have no poses (H None: P is empty) and no M."""

    __slots__ = ("K", "Minv", "P", "_H", "_M", "_M_upper", "_frames", "bias", "dq", "q", "slot")

    def __init__(self, q: np.ndarray, dq: np.ndarray, slot: dict[str, int], H: np.ndarray | None, K: np.ndarray,
                 M_upper: np.ndarray | None, Minv: np.ndarray, bias: np.ndarray) -> None:
        self.q, self.dq = q, dq
        self.slot = slot
        self._H = _NO_POSES if H is None else H
        self.P: np.ndarray = self._H[:, :3, 3]
        self.K = K
        self._M: np.ndarray | None = None
        self._M_upper = M_upper
        self.Minv, self.bias = Minv, bias
        self._frames: _StackedFrames | None = None

    @property
    def R(self) -> np.ndarray:
        return self._H[:, :3, :3]

    @property
    def J(self) -> np.ndarray:
        return self.K[:, :, :-2]

    @property
    def V(self) -> np.ndarray:
        return self.K[:, :, -2]

    @property
    def A0(self) -> np.ndarray:
        return self.K[:, :, -1]

    @property
    def frames(self) -> Mapping[str, FrameTerms]:
        if self._frames is None:
            self._frames = _StackedFrames(self)
        return self._frames

    @property
    def M(self) -> np.ndarray | None:
        if self._M is None and self._M_upper is not None:
            M = self._M_upper
            self._M = np.triu(M) + np.triu(M, 1).T
        return self._M

    def points(self, names: tuple[str, ...]) -> np.ndarray:
        """Slot indices of `names` in the stacked arrays."""
        return np.fromiter((self.slot[n] for n in names), dtype=np.intp, count=len(names))
