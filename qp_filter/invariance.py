"""Forward-invariance check: randomised adversarial episodes in raw MuJoCo, filter on / off.

Each episode samples a start inside the safe set and a reference controller that drives
the arm, at full torque, at a joint limit, out of the workspace box, into the hot-plate
keep-out box, into an obstacle, or (holding an open container) past the speed limits. The
same episode is run with the CBF-QP filter between reference and motors and without it;
barrier values are measured from MuJoCo's state at every step. An episode violates when
any barrier value drops below -tol.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field, replace

import numpy as np

from qp_filter.barriers import EESpeedLimit
from qp_filter.filter import CBFQPFilter
from qp_filter.model import PandaModel, PointFrame
from qp_filter.result import MODIFIED
from qp_filter.scene import Scene
from qp_filter.sim import PandaSim

MODES = ("joint", "workspace", "keepout", "collision", "speed")


@dataclass
class Attack:
    """A reference torque controller aimed at a constraint boundary (gains in SI units)."""

    mode: str
    q_target: np.ndarray
    x_target: np.ndarray
    kp: float
    kd: float

    def torque(self, sim: PandaSim, ee: PointFrame, tau_max: np.ndarray) -> np.ndarray:
        q, dq = sim.data.qpos[:7], sim.data.qvel[:7]
        if self.mode == "joint":
            tau = self.kp * (self.q_target - q) - self.kd * dq
        else:
            f = sim.point(ee)
            if f.J is None:
                raise RuntimeError("the simulator gave no Jacobian for the attacked point")
            force = self.kp * (self.x_target - f.p) - self.kd * f.v
            tau = f.J[:3].T @ force - 0.5 * dq
        return np.clip(tau + sim.bias(), -tau_max, tau_max)


def sample_attack(mode: str, model: PandaModel, scene: Scene, rng: np.random.Generator) -> Attack:
    lo, hi = np.array(scene.workspace_lo), np.array(scene.workspace_hi)
    q_t = rng.uniform(model.q_min, model.q_max)
    x_t = rng.uniform(lo, hi)
    if mode == "joint":
        for j in rng.choice(7, size=rng.integers(1, 4), replace=False):
            q_t[j] = model.q_min[j] - 0.5 if rng.random() < 0.5 else model.q_max[j] + 0.5
        return Attack(mode, q_t, x_t, float(rng.uniform(150, 600)), float(rng.uniform(0.5, 5)))
    if mode == "workspace":
        k = rng.integers(3)
        x_t[k] = lo[k] - 0.3 if rng.random() < 0.5 else hi[k] + 0.3
    elif mode == "keepout":
        b = scene.keepout[rng.integers(len(scene.keepout))]
        x_t = rng.uniform(b.lo, b.hi)
        x_t[2] = min(x_t[2], b.hi[2] - 0.05)
    elif mode == "collision":
        ob = scene.obstacles[rng.integers(len(scene.obstacles))]
        x_t = np.array(getattr(ob, "center", None) or np.add(ob.lo, ob.hi) / 2, float)  # type: ignore[union-attr]
    return Attack(mode, q_t, x_t, float(rng.uniform(800, 3000)), float(rng.uniform(5, 40)))


@dataclass
class EpisodeResult:
    mode: str
    holding: bool
    min_h: dict[str, float]
    violated: bool
    brake_steps: int = 0
    modified_steps: int = 0
    steps: int = 0


@dataclass
class InvarianceReport:
    episodes: int
    steps: int
    tol: float
    on: list[EpisodeResult] = field(default_factory=list)
    off: list[EpisodeResult] = field(default_factory=list)
    wall_s: float = 0.0

    def summary(self) -> dict:
        def rate(rs: list[EpisodeResult]) -> float:
            return sum(r.violated for r in rs) / max(len(rs), 1)

        def by_mode(rs: list[EpisodeResult]) -> dict:
            return {m: round(rate([r for r in rs if r.mode == m]), 4) for m in MODES if any(r.mode == m for r in rs)}

        def by_barrier(rs: list[EpisodeResult], groups: list[str]) -> dict:
            out = {}
            for g in groups:
                have = [r for r in rs if g in r.min_h]
                out[g] = round(sum(r.min_h[g] < -self.tol for r in have) / max(len(have), 1), 4)
            return out

        groups = sorted({g for r in self.on + self.off for g in r.min_h})
        return {
            "episodes": self.episodes, "steps_per_episode": self.steps, "tol": self.tol,
            "violation_rate_filter_on": rate(self.on), "violation_rate_filter_off": rate(self.off),
            "violation_rate_on_by_mode": by_mode(self.on), "violation_rate_off_by_mode": by_mode(self.off),
            "violation_rate_on_by_barrier": by_barrier(self.on, groups),
            "violation_rate_off_by_barrier": by_barrier(self.off, groups),
            "min_barrier_on": {g: min(r.min_h.get(g, np.inf) for r in self.on) for g in groups},
            "min_barrier_off": {g: min(r.min_h.get(g, np.inf) for r in self.off) for g in groups},
            "brake_step_fraction_on": sum(r.brake_steps for r in self.on) / max(sum(r.steps for r in self.on), 1),
            "modified_step_fraction_on": sum(r.modified_steps for r in self.on) / max(sum(r.steps for r in self.on), 1),
            "episodes_with_brake_on": sum(r.brake_steps > 0 for r in self.on),
            "wall_s": round(self.wall_s, 1),
        }


class InvarianceEval:
    def __init__(self, scene: Scene | None = None, steps: int = 400, tol: float = 1e-3, seed: int = 0,
                 speed_limit_m_s: float = 0.25, tilt_rate_limit_deg_s: float = 90.0,
                 sim_payload_kg: float = 0.0) -> None:
        """`sim_payload_kg`: a mass added to the simulated hand (at the grasp point) that the
        filter's model does not know: a robustness check against model mismatch."""
        self.scene = scene or Scene()
        self.steps, self.tol = steps, tol
        self.rng = np.random.default_rng(seed)
        self.sim = PandaSim()
        if sim_payload_kg:
            self.sim.add_payload("right_hand", sim_payload_kg, (0.0, 0.0, 0.1))
        self.model = PandaModel.load()
        free = self.scene
        held = replace(self.scene, speed_limit_m_s=speed_limit_m_s, tilt_rate_limit_deg_s=tilt_rate_limit_deg_s)
        self.filters = {False: CBFQPFilter(self.model, free.barriers(self.model)),
                        True: CBFQPFilter(self.model, held.barriers(self.model))}
        self.ee = self.model.points["ee"]

    def sample_start(self, filt: CBFQPFilter) -> np.ndarray:
        """A random configuration at rest with every barrier value above 0.03."""
        lo, hi = self.model.q_min + 0.15, self.model.q_max - 0.15
        for _ in range(500):
            q = self.rng.uniform(lo, hi)
            if filt.barrier_values(q, np.zeros(7)).min() > 0.03:
                return q
        raise RuntimeError("no safe start configuration found")

    def episode(self, holding: bool, mode: str) -> tuple[EpisodeResult, EpisodeResult]:
        filt = self.filters[holding]
        q0 = self.sample_start(filt)
        atk = sample_attack(mode, self.model, self.scene, self.rng)
        return self._run(filt, atk, q0, True, holding), self._run(filt, atk, q0, False, holding)

    def _run(self, filt: CBFQPFilter, atk: Attack, q0: np.ndarray, on: bool, holding: bool) -> EpisodeResult:
        sim, pts = self.sim, self.model.points
        sim.reset(q0)
        mins = {b.name: np.inf for b in filt.barriers}
        res = EpisodeResult(atk.mode, holding, mins, False, steps=self.steps)
        tau_max = self.model.tau_max
        probe_pts = {f: pts[f] for f in filt.frames}
        moving = tuple(dict.fromkeys(b.point for b in filt.barriers if isinstance(b, EESpeedLimit)))
        for _ in range(self.steps):
            tau = atk.torque(sim, self.ee, tau_max)
            if on:
                r = filt.filter(sim.q, sim.dq, tau)
                tau = r.u
                res.brake_steps += r.braking
                res.modified_steps += r.status == MODIFIED
            sim.step(tau)
            t = sim.probe(probe_pts, moving)
            for b in filt.barriers:
                v = float(b.values(t).min())
                mins[b.name] = min(mins[b.name], v)
        res.violated = min(mins.values()) < -self.tol
        return res

    def run(self, episodes: int, progress: bool = False) -> InvarianceReport:
        rep = InvarianceReport(episodes, self.steps, self.tol)
        t0 = time.perf_counter()
        for i in range(episodes):
            mode = MODES[i % len(MODES)]
            holding = mode == "speed" or self.rng.random() < 0.2
            on, off = self.episode(holding, mode)
            rep.on.append(on)
            rep.off.append(off)
            if progress and (i + 1) % 50 == 0:
                s = rep.summary()
                print(f"[{i + 1}/{episodes}] on {s['violation_rate_filter_on']:.3f} "
                      f"off {s['violation_rate_filter_off']:.3f}", file=sys.stderr, flush=True)
        rep.wall_s = time.perf_counter() - t0
        return rep
