"""Structured DART noise for demonstration recording (Laskey et al. 2017, extended).

Plain DART perturbs each executed step independently, a_exec = clip(a* + eps_t, -1, 1) with
eps_t ~ N(0, sigma^2 I_6). The scripted experts are P-controllers with unit gain on the OSC
command (0.05 m and 0.5 rad per unit), so they cancel white noise within a step: a 0.05 command
of noise moves the hand 2.5 mm and turns it 0.025 rad, and the recorded states stay on the
nominal path. The learned policy's own errors are not white: it drifts for many steps (a
carried beaker tilted past 15 deg, a pour left before the source is empty, a tilt begun off the
receiver). `DriftNoise` adds *bursts*: at each step outside a burst, with probability `burst_p`,
an offset b is drawn, b ~ N(0, diag(pos_sigma^2 I_3, rot_sigma^2 I_3)) on the motion dims, and
held for L ~ U{burst_min..burst_max} steps. Against a held offset b the expert's loop settles
b * (0.05 m, 0.5 rad) off its path (rot_sigma 0.3: about 9 deg of tilt), and the recorded labels,
always the expert's clean a*, are its corrections back. Between bursts the expert reaches its
phase tolerances again (a continuous offset would keep a tight rotation tolerance from ever
being met). a_exec = clip(a* + eps_t + b_t, -1, 1); the gripper (dim 6) is never perturbed.
Fraction of steps in a burst: about p Lbar / (1 + p Lbar), Lbar the mean burst length.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

MOTION_DIMS = 6
MAX_SIGMA = 1.0
MAX_BURST_STEPS = 200


@dataclass(frozen=True)
class DriftNoise:
    """White std `sigma` on the motion dims, plus bursts of a held offset (stds `pos_sigma`,
    `rot_sigma`; start probability `burst_p` per step; length burst_min..burst_max steps)."""

    sigma: float = 0.0
    pos_sigma: float = 0.0
    rot_sigma: float = 0.0
    burst_p: float = 0.0
    burst_min: int = 4
    burst_max: int = 10

    def __post_init__(self) -> None:
        for name in ("sigma", "pos_sigma", "rot_sigma"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and np.isfinite(v) and 0.0 <= v <= MAX_SIGMA):
                raise ValueError(f"DART noise {name} must lie in [0, {MAX_SIGMA}], got {v!r}")
        p = self.burst_p
        if isinstance(p, bool) or not (isinstance(p, (int, float)) and 0.0 <= p <= 1.0):
            raise ValueError(f"DART noise burst_p must lie in [0, 1], got {p!r}")
        lo, hi = self.burst_min, self.burst_max
        if not (isinstance(lo, int) and isinstance(hi, int) and 1 <= lo <= hi <= MAX_BURST_STEPS):
            raise ValueError(f"DART burst length must satisfy 1 <= min <= max <= {MAX_BURST_STEPS}, got {lo}..{hi}")

    @property
    def bursts(self) -> bool:
        return self.burst_p > 0.0 and (self.pos_sigma > 0.0 or self.rot_sigma > 0.0)

    def to_attrs(self) -> dict[str, float | int]:
        return {"dart_sigma": float(self.sigma), "dart_pos_sigma": float(self.pos_sigma),
                "dart_rot_sigma": float(self.rot_sigma), "dart_burst_p": float(self.burst_p),
                "dart_burst_min": int(self.burst_min), "dart_burst_max": int(self.burst_max)}


class NoiseProcess:
    """One episode's noise: `step(clean)` -> the executed action. With no bursts it draws
    exactly what `policy.demonstrations.dart_action` draws (old recordings reproduce)."""

    def __init__(self, noise: DriftNoise, rng: np.random.Generator) -> None:
        self.noise, self.rng = noise, rng
        self.offset = np.zeros(MOTION_DIMS)
        self.left = 0          # steps left in the current burst
        self.burst_steps = 0   # steps executed under a burst so far

    def _next_offset(self) -> None:
        n = self.noise
        if self.left > 0:
            self.left -= 1
        elif self.rng.random() < n.burst_p:
            scale = np.array([n.pos_sigma] * 3 + [n.rot_sigma] * 3)
            self.offset = self.rng.normal(0.0, 1.0, MOTION_DIMS) * scale
            self.left = int(self.rng.integers(n.burst_min, n.burst_max + 1)) - 1
        else:
            self.offset = np.zeros(MOTION_DIMS)

    def step(self, clean: np.ndarray) -> np.ndarray:
        a = np.array(clean, dtype=np.float64)
        k = min(MOTION_DIMS, len(a))
        n = self.noise
        if n.bursts:
            self._next_offset()
            self.burst_steps += int(np.any(self.offset != 0.0))
        if n.sigma > 0.0:
            a[:k] = a[:k] + self.rng.normal(0.0, n.sigma, k)
        if n.bursts:
            a[:k] = a[:k] + self.offset[:k]
        if n.sigma > 0.0 or n.bursts:
            a[:k] = np.clip(a[:k], -1.0, 1.0)
        return a


def noise_from_attrs(attrs: dict[str, Any]) -> DriftNoise:
    """The noise a demo file was recorded with (files from before the bursts: white only)."""
    return DriftNoise(float(attrs.get("dart_sigma", 0.0)), float(attrs.get("dart_pos_sigma", 0.0)),
                      float(attrs.get("dart_rot_sigma", 0.0)), float(attrs.get("dart_burst_p", 0.0)),
                      int(attrs.get("dart_burst_min", 4)), int(attrs.get("dart_burst_max", 10)))
