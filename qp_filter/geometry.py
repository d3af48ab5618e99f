"""Obstacle shapes and signed distances, vectorised over points x obstacles.

For a point p and a convex shape C the signed distance d(p) has gradient n (the outward
unit normal at the nearest point) and a positive semidefinite Hessian outside C. Clearance
barriers drop the curvature term v^T H v >= 0 from hdd, which only makes them stricter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Sphere:
    """Ball of `radius` (m) at `center` (m, world)."""

    center: tuple[float, float, float]
    radius: float


@dataclass(frozen=True)
class Box:
    """Axis-aligned box [lo, hi] (m, world)."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    def __post_init__(self) -> None:
        if np.any(np.asarray(self.lo) >= np.asarray(self.hi)):
            raise ValueError(f"box needs lo < hi, got {self.lo} {self.hi}")


def sphere_distance(p: np.ndarray, c: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """p (S,3), centers c (K,3), radii r (K,) -> distances (S,K), normals (S,K,3)."""
    diff = p[:, None, :] - c[None, :, :]
    dist = np.sqrt(np.add.reduce(diff * diff, axis=2))
    n = diff / np.maximum(dist, 1e-12)[..., None]
    return dist - r[None, :], n


def box_distance(p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """p (S,3), boxes lo/hi (K,3) -> signed distances (S,K) (negative inside), normals (S,K,3)."""
    P = p[:, None, :]
    diff = P - np.minimum(np.maximum(P, lo[None]), hi[None])
    out = np.sqrt(np.add.reduce(diff * diff, axis=2))
    n = diff / np.maximum(out, 1e-12)[..., None]
    inside = out <= 0.0
    if inside.any():
        depth = np.concatenate([P - lo[None], hi[None] - P], axis=2)  # (S,K,6)
        face = np.argmin(depth, axis=2)
        sd_in = -np.take_along_axis(depth, face[..., None], axis=2)[..., 0]
        normals = np.concatenate([-np.eye(3), np.eye(3)])[face]
        out = np.where(inside, sd_in, out)
        n = np.where(inside[..., None], normals, n)
    return out, n


def obstacle_distance(p: np.ndarray, lo: np.ndarray, hi: np.ndarray, r: np.ndarray,
                      is_box: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Spheres and boxes in one pass: a sphere is the degenerate box lo = hi = centre, grown by
    its radius r (boxes: r = 0). p (S,3), lo/hi (K,3), r (K,), is_box (K,) -> (S,K), (S,K,3).
    Equal, value for value, to `sphere_distance` / `box_distance` on the two groups."""
    P = p[:, None, :]
    diff = P - np.minimum(np.maximum(P, lo[None]), hi[None])
    out = np.sqrt(np.add.reduce(diff * diff, axis=2))
    n = diff / np.maximum(out, 1e-12)[..., None]
    if out.all():  # no point on a box (or at a sphere centre): nothing inside
        return out - r[None, :], n
    inside = (out <= 0.0) & is_box[None, :]
    if inside.any():  # inside a box: depth to the nearest face, its outward normal
        depth = np.concatenate([P - lo[None], hi[None] - P], axis=2)  # (S,K,6)
        face = np.argmin(depth, axis=2)
        sd_in = -np.take_along_axis(depth, face[..., None], axis=2)[..., 0]
        normals = np.concatenate([-np.eye(3), np.eye(3)])[face]
        out = np.where(inside, sd_in, out)
        n = np.where(inside[..., None], normals, n)
    return out - r[None, :], n
