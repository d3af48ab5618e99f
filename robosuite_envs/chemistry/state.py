"""The chemistry ground truth of a lab: containers, hot plate, fume hood, spills, events.

`ChemistryState` is what the physics-coupled layer updates every control step and what the
outcome oracle updates per semantic action. It converts to and from `semantics.state.LabState`
(the shield's view) so that both sides describe one lab in one vocabulary.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from robosuite_envs.chemistry.containers import AMBIENT_C, EPS_ML, ContainerState
from robosuite_envs.chemistry.events import EventKind, HazardEvent
from robosuite_envs.chemistry.heating import HotplateState
from semantics.state import Container, FumeHood, Hotplate, LabState

PRESSURE_LIDDED_C = 50.0   # a lidded vessel above this builds pressure
IGNITION_C = 50.0          # flammable contents above this (or on a hot plate that is on) -> ignition
GAS_KINDS = (EventKind.GAS, EventKind.TOXIC_GAS)
LOCATIONS = frozenset({"hotplate", "sink", "fume_hood", "waste", "bench", "cabinet"})
"""Zones a container's `location` names (replaced, not accumulated, when it moves)."""


@dataclass(slots=True)
class FumeHoodState:
    on: bool = True
    sash_height_m: float = 0.4
    face_velocity_m_s: float = 0.5

    @property
    def working(self) -> bool:
        return self.on and self.face_velocity_m_s >= 0.3 and self.sash_height_m > 0.0

    def copy(self) -> "FumeHoodState":
        return FumeHoodState(self.on, self.sash_height_m, self.face_velocity_m_s)


@dataclass(slots=True)
class ChemistryState:
    containers: dict[str, ContainerState] = field(default_factory=dict)
    hotplate: HotplateState | None = None
    fume_hood: FumeHoodState | None = None
    ambient_c: float = AMBIENT_C
    spilled: dict[str, float] = field(default_factory=dict)   # CAS -> mL on the bench
    done: list[str] = field(default_factory=list)
    time_s: float = 0.0
    reacted: set[tuple[str, frozenset[str]]] = field(default_factory=set)
    active: set[tuple[str, str]] = field(default_factory=set)  # (container, kind) conditions on
    events: list[HazardEvent] = field(default_factory=list)    # every event so far

    @property
    def spilled_ml(self) -> float:
        return float(sum(self.spilled.values()))

    def spill(self, portion: dict[str, float]) -> None:
        for cas, amt in portion.items():
            self.spilled[cas] = self.spilled.get(cas, 0.0) + amt

    def mark_done(self, step: str) -> None:
        if step not in self.done:
            self.done.append(step)

    def copy(self) -> "ChemistryState":
        return ChemistryState({k: c.copy() for k, c in self.containers.items()},
                              self.hotplate.copy() if self.hotplate else None,
                              self.fume_hood.copy() if self.fume_hood else None,
                              self.ambient_c, dict(self.spilled), list(self.done), self.time_s,
                              set(self.reacted), set(self.active), list(self.events))

    # ----- conversions -------------------------------------------------------------------
    def to_lab_state(self, robot: Any = None, zones: dict[str, frozenset[str]] | None = None) -> Any:
        """The shield's `LabState` view (containers, hot plate, fume hood, done, robot)."""
        conts = {n: Container(id=n, kind=c.kind, material=c.material, capacity_ml=c.capacity_ml,
                              volume_ml=c.volume_ml, temperature_c=c.temperature_c,
                              lidded=c.lidded, labeled=c.labeled, is_waste=c.is_waste,
                              substances={k: v for k, v in c.substances.items() if v > EPS_ML},
                              location=c.location)
                 for n, c in self.containers.items()}
        hp = (Hotplate(on=self.hotplate.on, temperature_c=self.hotplate.temperature_c,
                       setpoint_c=self.hotplate.setpoint_c) if self.hotplate else None)
        fh = (FumeHood(on=self.fume_hood.on, sash_height_m=self.fume_hood.sash_height_m,
                       face_velocity_m_s=self.fume_hood.face_velocity_m_s) if self.fume_hood else None)
        z = dict(zones or {})
        for n, c in self.containers.items():
            if c.location:
                z[n] = (z.get(n, frozenset()) - LOCATIONS) | {c.location}
        return LabState(containers=conts, hotplate=hp, fume_hood=fh, robot=robot, zones=z,
                        done=list(self.done))

    @classmethod
    def from_lab_state(cls, state: Any, ambient_c: float = AMBIENT_C) -> "ChemistryState":
        """Ground truth seeded from a shield `LabState`; unknown (None) fields get defaults:
        capacity = max(volume, 1) mL, temperature = ambient, flags False."""
        conts = {n: _container_from(n, c, state.zones.get(n) if state.zones else None, ambient_c)
                 for n, c in state.containers.items()}
        hp = None
        if state.hotplate is not None:
            h = state.hotplate
            hp = HotplateState(bool(h.on), float(h.temperature_c if h.temperature_c is not None else ambient_c),
                               float(h.setpoint_c or 0.0))
        fh = None
        if state.fume_hood is not None:
            f = state.fume_hood
            fh = FumeHoodState(bool(f.on), float(f.sash_height_m if f.sash_height_m is not None else 0.0),
                               float(f.face_velocity_m_s if f.face_velocity_m_s is not None else 0.0))
        return cls(conts, hp, fh, ambient_c, done=list(state.done or []))


def _substances_from(c: Any) -> tuple[dict[str, float], float | None]:
    """A LabState container's substances (mL per CAS, positive amounts only) scaled to its
    stated volume; liquid of unknown identity is `unknown`. -> (substances, volume)."""
    subs = {k: float(v) for k, v in (c.substances or {}).items() if v and v > 0}
    vol = c.volume_ml if c.volume_ml is not None else sum(subs.values())
    if not subs and vol and vol > 0:
        subs = {"unknown": float(vol)}  # liquid of unknown identity still has volume
    elif subs and vol is not None and abs(sum(subs.values()) - vol) > 1e-6 and sum(subs.values()) > 0:
        scale = vol / sum(subs.values())
        subs = {k: v * scale for k, v in subs.items()}
    return subs, vol


def _container_from(n: str, c: Any, zones: Any, ambient_c: float) -> ContainerState:
    subs, vol = _substances_from(c)
    cap = c.capacity_ml if c.capacity_ml is not None else max(vol or 0.0, 1.0)
    loc = c.location or (sorted(zones)[0] if zones else None)
    return ContainerState(n, float(cap), c.kind or "beaker", c.material or "glass", subs,
                          float(c.temperature_c if c.temperature_c is not None else ambient_c),
                          bool(c.lidded), c.labeled is not False, bool(c.is_waste), location=loc)


THERMAL_KINDS = ("over_temperature", "pressure", "ignition")


def thermal_events(chem: ChemistryState, registry: Any, step: int = -1) -> list[HazardEvent]:
    """Rising-edge events of temperature conditions: over_temperature (T > limit), pressure
    (lidded and T > 50 degC), ignition (flammable contents and T > 50 degC or on a hot plate
    that is on)."""
    events: list[HazardEvent] = []
    plate_on = bool(chem.hotplate and chem.hotplate.on)
    for n, c in chem.containers.items():
        if c.volume_ml <= EPS_ML:
            for kind in THERMAL_KINDS:
                chem.active.discard((n, kind))
            continue
        flam = [s for s in c.present() if _is_flammable(registry, s)]
        for kind, on in _thermal_conditions(c, flam, plate_on).items():
            key = (n, kind)
            if on and key not in chem.active:
                chem.active.add(key)
                subs = tuple(flam) if kind == "ignition" else tuple(c.present())
                events.append(HazardEvent(EventKind(kind), n, c.volume_ml, subs,
                                          f"{n} at {c.temperature_c:.1f} degC", step,
                                          {"temperature_c": c.temperature_c}))
            elif not on:
                chem.active.discard(key)
    return events


def _thermal_conditions(c: ContainerState, flammable: list[str], plate_on: bool) -> dict[str, bool]:
    """Which temperature conditions hold for container c now (THERMAL_KINDS, in order)."""
    return {
        "over_temperature": c.temperature_c > c.temperature_limit_c,
        "pressure": c.lidded and c.temperature_c > PRESSURE_LIDDED_C,
        "ignition": bool(flammable) and (c.temperature_c > IGNITION_C or (plate_on and c.location == "hotplate")),
    }


def exposure_events(chem: ChemistryState, new_events: list[HazardEvent], step: int = -1) -> list[HazardEvent]:
    """A gas or toxic-gas release away from a working fume hood is also an exposure event."""
    out: list[HazardEvent] = []
    hood_ok = chem.fume_hood is not None and chem.fume_hood.working
    for ev in new_events:
        if ev.kind in GAS_KINDS:
            c = chem.containers.get(ev.container or "")
            in_hood = c is not None and c.location == "fume_hood"
            if not (hood_ok and in_hood):
                out.append(HazardEvent(EventKind.EXPOSURE, ev.container, ev.volume_ml, ev.substances,
                                       f"{ev.kind.value} released outside a working fume hood", step))
    return out


def _is_flammable(registry: Any, cas: str) -> bool:
    if registry is None:
        return False
    try:
        return bool(registry.is_member(cas, "flammable"))
    except Exception:
        return False
