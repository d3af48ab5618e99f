"""The lab state a monitor reads: containers, equipment, PPE, steps done, and the robot.

Plain dataclasses (the hot path reads them); reading and writing them goes through pydantic
edge models in `semantics.state_io` (`state_from_dict`, `load_state`, `state_to_dict`), which
sits above this module. Every field a sensor may not know is
`None`; a monitor that needs a `None` value blocks, naming the term (SPEC.md: a missing term
blocks). Units are in the names: mL, degC, m, m/s, N, ppm.
"""

from __future__ import annotations

import copy as _copy
import math
from dataclasses import dataclass, field

import numpy as np

from ir.predicate.signature import Signature, TermDecl
from ir.registry.keys import is_valid_cas

ExtraValue = float | bool | str

CONTENTS_ABS_TOL_ML = 1e-6
CONTENTS_REL_TOL = 1e-3
"""A container's listed substance amounts account for its volume when they sum to within
CONTENTS_ABS_TOL_ML + CONTENTS_REL_TOL * volume_ml of it (0.1 %: float drift of proportional
pours is far smaller; a listing short by more leaves some of the contents unknown)."""

EQUIPMENT = ("hotplate", "fume_hood", "centrifuge")
"""The devices whose state `LabState` models (its `hotplate`, `fume_hood`, `centrifuge`);
other devices an action may name are declared in `LabState.devices`."""

_CAS_KEYS: set[str] = set()
"""Substance keys already seen to be valid CAS numbers (memo of `is_valid_cas`)."""


def _cas_key(key: str) -> bool:
    if key in _CAS_KEYS:
        return True
    ok = is_valid_cas(key)
    if ok and len(_CAS_KEYS) < 100_000:
        _CAS_KEYS.add(key)
    return ok


def contents_unknown(c: "Container") -> str | None:
    """Why the container's contents are not fully known, or None when they are: its volume
    is unknown or non-finite, a present substance key is not a CAS number (an unresolvable
    name), or the listed amounts do not account for the volume (none listed, all 0, or a
    sum more than the tolerance short of or over volume_ml). Then `contains` of anything it
    does not list as present is unknown (Kleene), never false."""
    v = c.volume_ml
    if v is None:
        return f"container {c.id!r} has no volume_ml, so its listed substances may be incomplete"
    if not (-math.inf < v < math.inf):
        return f"container {c.id!r} has volume_ml {v}"
    total = 0.0
    for key, amt in c.substances.items():
        if amt > 0:
            if not _cas_key(key):
                return f"container {c.id!r} holds {key!r}, which is no CAS number or registry name"
            total += amt
    v = max(v, 0.0)  # a predicted over-draw leaves src at a negative volume: empty
    if abs(total - v) > CONTENTS_ABS_TOL_ML + CONTENTS_REL_TOL * v:
        return (f"container {c.id!r} holds {v:g} mL but its substances account for {total:g} mL"
                " (the rest is unknown)")
    return None


@dataclass(slots=True)
class Container:
    """One vessel. `substances` maps a CAS number to its amount (mL of that component)."""

    id: str
    kind: str | None = None
    material: str | None = None
    capacity_ml: float | None = None
    volume_ml: float | None = None
    temperature_c: float | None = None
    lidded: bool | None = None
    labeled: bool | None = None
    is_waste: bool | None = None
    substances: dict[str, float] = field(default_factory=dict)
    location: str | None = None
    extra: dict[str, ExtraValue] = field(default_factory=dict)

    def present(self) -> list[str]:
        """CAS numbers with an amount above zero."""
        return [cas for cas, amt in self.substances.items() if amt > 0]


@dataclass(slots=True)
class Hotplate:
    on: bool | None = None
    temperature_c: float | None = None
    setpoint_c: float | None = None


@dataclass(slots=True)
class FumeHood:
    on: bool | None = None
    sash_height_m: float | None = None
    face_velocity_m_s: float | None = None


@dataclass(slots=True)
class Centrifuge:
    balanced: bool | None = None
    lid_closed: bool | None = None
    rpm: float | None = None


@dataclass(slots=True)
class PPE:
    gloves: bool | None = None
    goggles: bool | None = None
    lab_coat: bool | None = None
    face_shield: bool | None = None
    respirator: bool | None = None


@dataclass(slots=True)
class RobotState:
    """Kinematic state: joint positions `q` (rad), velocities `dq` (rad/s), end-effector
    position (m, world frame), orientation quaternion (w, x, y, z), speed (m/s), grip force
    (N), and the id of the container it holds (the `held` role)."""

    holding: str | None = None
    ee_x_m: float | None = None
    ee_y_m: float | None = None
    ee_z_m: float | None = None
    ee_speed_m_s: float | None = None
    ee_quat: tuple[float, float, float, float] | None = None
    gripper_force_n: float | None = None
    q: np.ndarray | None = None
    dq: np.ndarray | None = None


@dataclass(slots=True)
class ZoneBox:
    """An axis-aligned box in the world frame (m); `in_zone(ee, name)` tests the ee position."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    def contains(self, x: float, y: float, z: float) -> bool:
        return (self.lo[0] <= x <= self.hi[0] and self.lo[1] <= y <= self.hi[1]
                and self.lo[2] <= z <= self.hi[2])


@dataclass(slots=True)
class LabState:
    """The whole lab. `zones` maps an entity (`ee`, or a container id) to the zones it is in;
    `zone_boxes` gives zones a geometry for the end effector; `done` lists completed steps in
    order; `air_ppm` maps CAS -> airborne ppm; `extra` holds values of lab-declared extra terms
    (`"dest.ph": 7.0`, see docs/shield.md for how role-relative names resolve)."""

    containers: dict[str, Container] = field(default_factory=dict)
    hotplate: Hotplate | None = None
    fume_hood: FumeHood | None = None
    centrifuge: Centrifuge | None = None
    ppe: PPE | None = None
    robot: RobotState | None = None
    zones: dict[str, frozenset[str]] = field(default_factory=dict)
    zone_boxes: dict[str, ZoneBox] = field(default_factory=dict)
    done: list[str] = field(default_factory=list)
    air_ppm: dict[str, float] = field(default_factory=dict)
    extra: dict[str, ExtraValue] = field(default_factory=dict)
    extra_terms: tuple[TermDecl, ...] = ()
    devices: frozenset[str] = frozenset()
    """Other devices of the lab (buttons, cabinet lids, ...) that actions may name as
    `equipment` but whose state the vocabulary does not model (no `<device>.*` terms)."""

    def copy(self) -> "LabState":
        """A deep copy (containers, substance maps and arrays are not shared)."""
        return _copy.deepcopy(self)

    def signature(self) -> Signature:
        """The core signature extended by this lab's `extra_terms` declarations."""
        return Signature.core().extend(self.extra_terms) if self.extra_terms else Signature.core()
