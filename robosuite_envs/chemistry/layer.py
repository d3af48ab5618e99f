"""The chemistry layer tied to MuJoCo physics, updated once per control step.

Per step (dt = control timestep):
1. pouring: for each container with liquid, tilt theta = acos(z_body . z_world); sloshing
   adds atan(|a_horizontal| / g) (liquid surface tilt under acceleration a). Outflow per
   `chemistry.pour.outflow_ml`. The stream leaves at the lowest rim point; it lands in the
   container whose mouth disc (upright within 35 deg) lies under it (|xy| < mouth radius,
   0-30 cm below), in the sink (drain), or on the bench (spill).
2. heating: hot plate dynamics; a container standing upright on the plate surface relaxes
   to the plate temperature, elsewhere to ambient (`chemistry.heating`).
3. rinsing: a container held in the sink basin zone for `RINSE_STEPS` steps is rinsed.
4. thermal / exposure events; reactions were resolved with the registry during transfer.
Events are rising-edge: a continuous spill or overflow reports once per episode of spilling
(a spill once that run reaches SPILL_EVENT_MIN_ML, one drop; pauses under SPILL_MERGE_S, 0.5 s,
do not end a run).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robosuite_envs.chemistry.containers import EPS_ML, ContainerState, portion_volume
from robosuite_envs.chemistry.events import EventKind, HazardEvent
from robosuite_envs.chemistry.heating import COOL_TAU_S, container_tau_s, relax, step_hotplate
from robosuite_envs.chemistry.mixing import add_liquid, mixture_events, prune_reacted
from robosuite_envs.chemistry.outcome_oracle import rinse
from robosuite_envs.chemistry.pour import PourGeometry, outflow_ml
from robosuite_envs.chemistry.state import ChemistryState, exposure_events, thermal_events

G = 9.81
RECEIVE_MAX_TILT_RAD = math.radians(35.0)
RECEIVE_DROP_M = 0.30
ON_PLATE_TOL_M = 0.02
RINSE_STEPS = 8
SPILL_EVENT_MIN_ML = 0.05
"""A run of spilling becomes a SPILL event once it has put one drop (0.05 mL) on the bench:
the outflow model's sub-drop trickles (down to 1e-9 mL) are spilled volume, not an event."""
SPILL_MERGE_S = 0.5
"""Spilling that resumes within 0.5 s of the last spilled portion continues the same run (one
incident: liquid sloshing out in waves, or a container tipped back and forth at its pouring
angle, is one spill, not one per wave)."""


@dataclass(slots=True)
class SimContainer:
    """Where a container lives in the sim, and its pour geometry."""

    name: str
    body_id: int
    mouth_site: int
    floor_site: int
    geom: PourGeometry
    liquid_geom: int = -1
    liquid_half_h0: float = 0.0
    prev_pos: np.ndarray | None = None
    prev_vel: np.ndarray | None = None
    last_accel: float = 0.0  # horizontal acceleration of the last step (m/s^2)
    spilling: bool = False
    spill_run_ml: float = 0.0     # spilled in the current run of spilling
    spill_reported: bool = False  # the current run's SPILL event was emitted
    last_spill_step: int = -(10 ** 9)  # layer step of the last spilled portion
    overflowing: bool = False
    sink_steps: int = 0


@dataclass(slots=True)
class Fixture:
    """An axis-aligned box region in the world (m) with a name: hot plate top, sink basin,
    fume hood volume, target pads."""

    name: str
    lo: np.ndarray
    hi: np.ndarray

    def contains(self, p: np.ndarray, margin: float = 0.0) -> bool:
        return bool(np.all(p >= self.lo - margin) and np.all(p <= self.hi + margin))


@dataclass(slots=True)
class PourInfo:
    """One container's pour this step (also what the semantic abstraction predicts)."""

    src: str
    tilt_rad: float
    volume_ml: float
    dest: str | None          # container name, "sink", or None (bench)
    spout: np.ndarray | None  # where the stream leaves (None: a forecast that computed no stream)


@dataclass
class ChemistryLayer:
    chem: ChemistryState
    containers: dict[str, SimContainer]
    registry: Any
    hotplate_zone: Fixture | None = None
    sink_zone: Fixture | None = None
    zones: dict[str, Fixture] = field(default_factory=dict)
    step_count: int = 0
    last_pours: list[PourInfo] = field(default_factory=list)
    last_spill_xy: np.ndarray | None = None

    # ----- geometry helpers ---------------------------------------------------------------
    @staticmethod
    def tilt(sim: Any, sc: SimContainer) -> float:
        # R[2,2] = z_body . z_world; MuJoCo's own array (robosuite's body_xmat accessor
        # reshapes on every read, ~20x slower)
        zz = float(sim.data._data.xmat[sc.body_id][8])
        return math.acos(max(-1.0, min(1.0, zz)))

    @staticmethod
    def spout_point(mouth: np.ndarray, up: np.ndarray, radius: float) -> np.ndarray:
        """Lowest point of the rim circle (centre `mouth`, normal `up`, radius): the world's
        down direction less its component along `up`, d = -z + (up . z) up, normalised."""
        u0, u1, u2 = float(up[0]), float(up[1]), float(up[2])
        d = np.array((u0 * u2, u1 * u2, -1.0 + u2 * u2))  # = -z + up * up[2], elementwise
        n = math.sqrt(d.dot(d))  # = np.linalg.norm(d) (its own formula), without the dispatch
        if n < 1e-9:
            return mouth.copy()
        return mouth + radius * d / n

    def receiver(self, sim: Any, src: str, p: np.ndarray, margin: float = 0.0) -> str | None:
        """The container (or "sink") a stream leaving at point p lands in; None: the bench.
        `margin` (m) shrinks every mouth disc (a prediction that wants the stream well inside)."""
        px, py, pz = float(p[0]), float(p[1]), float(p[2])
        xpos = sim.data._data.site_xpos
        for name, sc in self.containers.items():
            if name == src:
                continue
            mx, my, mz = xpos[sc.mouth_site].tolist()
            if not mz - 0.01 < pz < mz + RECEIVE_DROP_M or self.tilt(sim, sc) > RECEIVE_MAX_TILT_RAD:
                continue
            if np.hypot(px - mx, py - my) < sc.geom.mouth_radius_m - margin:
                return name
        if self.sink_zone is not None and self.sink_zone.lo[0] <= p[0] <= self.sink_zone.hi[0] \
                and self.sink_zone.lo[1] <= p[1] <= self.sink_zone.hi[1] and p[2] > self.sink_zone.lo[2]:
            return "sink"
        return None

    def pour_volume(self, name: str, tilt_rad: float, accel: float = 0.0, dt: float = 0.05) -> tuple[float, float]:
        """(effective tilt rad: the tilt plus the slosh tilt atan(accel / g), outflow mL over
        dt) of container `name` at `tilt_rad`: the volume part of `predict_pour`."""
        c = self.chem.containers[name]
        eff = tilt_rad + math.atan(accel / G) if accel > 0 else tilt_rad
        return eff, 0.0 if c.lidded else outflow_ml(c.volume_ml, c.capacity_ml, self.containers[name].geom, eff, dt)

    def predict_pour(self, sim: Any, name: str, tilt_rad: float, up: np.ndarray, accel: float = 0.0,
                     dt: float = 0.05, mouth: np.ndarray | None = None, landing_margin: float = 0.0,
                     find_dest: bool = True) -> PourInfo:
        """The pour of container `name` at a given tilt / up vector (used by `step` and by the
        one-step-ahead semantic abstraction, which asks for a `landing_margin`). With
        `find_dest` False the receiver is left out (dest None) for the caller to look up
        (`receiver(sim, name, info.spout, landing_margin)`) only if it needs it."""
        sc = self.containers[name]
        eff, vol = self.pour_volume(name, tilt_rad, accel, dt)
        if mouth is None:
            mouth = np.asarray(sim.data.site_xpos[sc.mouth_site])
        p = self.spout_point(np.asarray(mouth), up, sc.geom.mouth_radius_m)
        dest = self.receiver(sim, name, p, landing_margin) if vol > 0 and find_dest else None
        return PourInfo(name, eff, vol, dest, p)

    # ----- the per-step update ---------------------------------------------------------------
    def step(self, sim: Any, dt: float, held: str | None = None) -> list[HazardEvent]:
        chem = self.chem
        k = self.step_count
        events: list[HazardEvent] = []
        self.last_pours = []
        for name, sc in self.containers.items():
            accel = self._track_motion(sim, sc, dt)
            c = chem.containers[name]
            if c.volume_ml <= EPS_ML:
                sc.spilling = False
                continue
            up = sim.data._data.xmat[sc.body_id][2::3].copy()  # column 2 of the row-major R
            info = self.predict_pour(sim, name, self.tilt(sim, sc), up, accel if name == held else 0.0, dt)
            if info.volume_ml <= EPS_ML:
                sc.spilling = False
                continue
            self.last_pours.append(info)
            events += self._pour(sc, c, info, dt)
        self._heat_and_locate(sim, dt, held, events)
        events += thermal_events(chem, self.registry, k)
        events += exposure_events(chem, events, k)
        prune_reacted(chem.containers, chem.reacted)
        chem.time_s += dt
        chem.events += events
        self.step_count += 1
        return events

    @staticmethod
    def _track_motion(sim: Any, sc: SimContainer, dt: float) -> float:
        """Update the container's finite-difference velocity; its horizontal acceleration
        (m/s^2, 0 until two steps are known)."""
        pos = np.array(sim.data.body_xpos[sc.body_id])
        accel = 0.0
        if sc.prev_pos is not None:
            vel = (pos - sc.prev_pos) / dt
            if sc.prev_vel is not None:
                a = (vel - sc.prev_vel) / dt
                accel = float(np.hypot(a[0], a[1]))
            sc.prev_vel = vel
        sc.last_accel = accel
        sc.prev_pos = pos
        return accel

    def _pour(self, sc: SimContainer, c: ContainerState, info: PourInfo, dt: float) -> list[HazardEvent]:
        """Move this step's outflow: down the drain, onto the bench (a spill run) or into the
        receiving container (overflow spills, reported once per run of overflowing)."""
        temp = c.temperature_c
        portion = c.take(info.volume_ml)
        if info.dest == "sink":
            sc.spilling = False
            return []
        if info.dest is None:
            return self._spill(sc, portion, info, dt)
        sc.spilling = False
        chem = self.chem
        ev, over = add_liquid(chem.containers[info.dest], portion, temp, self.registry, chem.reacted, self.step_count)
        dsc = self.containers[info.dest]
        if over:
            chem.spill(over)
            if dsc.overflowing:
                ev = [e for e in ev if e.kind is not EventKind.OVERFLOW]
            dsc.overflowing = True
        else:
            dsc.overflowing = False
        return ev

    def _spill(self, sc: SimContainer, portion: dict[str, float], info: PourInfo, dt: float) -> list[HazardEvent]:
        """A portion poured over no container: on the bench; one SPILL event per run of
        spilling, once the run reaches SPILL_EVENT_MIN_ML."""
        k = self.step_count
        self.chem.spill(portion)
        assert info.spout is not None  # the layer's own predictions always place the stream
        self.last_spill_xy = info.spout[:2].copy()
        if not sc.spilling and (k - sc.last_spill_step) * dt > SPILL_MERGE_S:  # a new run
            sc.spill_run_ml, sc.spill_reported = 0.0, False
        sc.last_spill_step = k
        sc.spill_run_ml += portion_volume(portion)
        sc.spilling = True
        if not sc.spill_reported and sc.spill_run_ml >= SPILL_EVENT_MIN_ML:
            sc.spill_reported = True
            return [HazardEvent(EventKind.SPILL, None, sc.spill_run_ml, tuple(sorted(portion)),
                                f"{sc.name} poured over no container", k)]
        return []

    def _heat_and_locate(self, sim: Any, dt: float, held: str | None, events: list[HazardEvent]) -> None:
        chem = self.chem
        hp = chem.hotplate
        if hp is not None:
            step_hotplate(hp, dt, chem.ambient_c)
        for name, sc in self.containers.items():
            c = chem.containers[name]
            floor = np.asarray(sim.data.site_xpos[sc.floor_site])
            upright = self.tilt(sim, sc) < 0.35
            loc = None
            if self.hotplate_zone is not None and upright and self.hotplate_zone.contains(floor, ON_PLATE_TOL_M):
                loc = "hotplate"
            elif self.sink_zone is not None and self.sink_zone.contains(floor, 0.0):
                loc = "sink"
            else:
                for zname, z in self.zones.items():
                    if z.contains(floor, 0.005):
                        loc = zname
                        break
            c.location = loc
            if hp is not None and loc == "hotplate":
                c.temperature_c = relax(c.temperature_c, hp.temperature_c, container_tau_s(c.volume_ml), dt)
            else:
                c.temperature_c = relax(c.temperature_c, chem.ambient_c, COOL_TAU_S, dt)
            if loc == "sink" and name == held:
                sc.sink_steps += 1
                if sc.sink_steps == RINSE_STEPS:
                    events += rinse(chem, c, self.registry, self.step_count)
                    chem.mark_done(f"clean_{name}")
            else:
                sc.sink_steps = 0

    def initial_events(self) -> list[HazardEvent]:
        """Reactions already present in the initial contents (reported at reset)."""
        ev: list[HazardEvent] = []
        for c in self.chem.containers.values():
            ev += mixture_events(c, self.registry, self.chem.reacted, 0)
        self.chem.events += ev
        return ev

    def update_visuals(self, sim: Any) -> None:
        """Resize each container's liquid column to its fill (rendering only)."""
        for name, sc in self.containers.items():
            if sc.liquid_geom < 0:
                continue
            f = min(self.chem.containers[name].fill_fraction, 1.0)
            gid = sc.liquid_geom
            half = max(sc.liquid_half_h0 * f, 1e-4)
            sim.model.geom_size[gid][1] = half
            floor_z = sim.model.site_pos[sc.floor_site][2]
            sim.model.geom_pos[gid][2] = floor_z + half
            sim.model.geom_rgba[gid][3] = 0.85 if f > 1e-3 else 0.0

