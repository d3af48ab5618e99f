"""Pydantic edge models for lab states: YAML/JSON in, dataclasses out, and back.

Untrusted input: strict JSON/YAML (`ir.strict_load`: no repeated keys, no YAML aliases), a byte limit, a container-count limit, unknown keys
rejected (a typo such as `volme_ml` must not silently read as "unknown volume").
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, Any, Mapping

import numpy as np
from pydantic import AllowInfNan, BaseModel, ConfigDict, Field, Strict, ValidationError, field_validator

from ir.infile import read_text
from ir.predicate.signature import Quantity, TermDecl, TermKind
from ir.strict_load import loads_json, loads_yaml
from semantics.state import (EQUIPMENT, PPE, Centrifuge, Container, FumeHood, Hotplate, LabState, RobotState,
                             ZoneBox)
from semantics.state_checks import canonical_air, canonical_substances, check_extra, check_names

MAX_STATE_BYTES = 4 * 1024 * 1024
MAX_CONTAINERS = 10_000
MAX_SUBSTANCES = 256
MAX_DEVICES = 256
DEVICE_ID = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]{0,63}")


Num = Annotated[float, Strict(), AllowInfNan(False)]
"""A finite JSON/YAML number only: `"220"` and `true` are type errors, not 220.0 / 1.0 (as in
actions), and NaN/inf are rejected (a state file states values; a NaN set in a LabState by
code blocks where a monitor reads it)."""
Temp = Annotated[float, Strict(), AllowInfNan(False), Field(ge=-273.15)]
"""A temperature (degC), at or above absolute zero."""
Flag = Annotated[bool, Strict()]
"""`true`/`false` only: `"false"`, `"yes"`, `0`/`1` are type errors (lax bool would read them)."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ContainerModel(_Strict):
    kind: str | None = None
    material: str | None = None
    capacity_ml: Num | None = Field(default=None, ge=0)
    volume_ml: Num | None = Field(default=None, ge=0)
    temperature_c: Temp | None = None
    lidded: Flag | None = None
    labeled: Flag | None = None
    is_waste: Flag | None = None
    substances: dict[str, Num] = Field(default_factory=dict)
    location: str | None = None
    extra: dict[str, Num | Flag | str] = Field(default_factory=dict)

    @field_validator("substances")
    @classmethod
    def _amounts(cls, v: dict[str, float]) -> dict[str, float]:
        if len(v) > MAX_SUBSTANCES:
            raise ValueError(f"more than {MAX_SUBSTANCES} substances in one container")
        for cas, amt in v.items():
            if not math.isfinite(amt) or amt < 0:
                raise ValueError(f"amount of {cas} must be a finite number >= 0, got {amt}")
        return v


class HotplateModel(_Strict):
    on: Flag | None = None
    temperature_c: Temp | None = None
    setpoint_c: Temp | None = None


class FumeHoodModel(_Strict):
    on: Flag | None = None
    sash_height_m: Num | None = Field(default=None, ge=0)
    face_velocity_m_s: Num | None = Field(default=None, ge=0)


class CentrifugeModel(_Strict):
    balanced: Flag | None = None
    lid_closed: Flag | None = None
    rpm: Num | None = Field(default=None, ge=0)


class PPEModel(_Strict):
    gloves: Flag | None = None
    goggles: Flag | None = None
    lab_coat: Flag | None = None
    face_shield: Flag | None = None
    respirator: Flag | None = None


class EEModel(_Strict):
    x_m: Num | None = None
    y_m: Num | None = None
    z_m: Num | None = None
    speed_m_s: Num | None = Field(default=None, ge=0)
    quat: tuple[Num, Num, Num, Num] | None = None


class GripperModel(_Strict):
    force_n: Num | None = Field(default=None, ge=0)


class RobotModel(_Strict):
    holding: str | None = None
    ee: EEModel = Field(default_factory=EEModel)
    gripper: GripperModel = Field(default_factory=GripperModel)
    q: list[Num] | None = Field(default=None, max_length=64)
    dq: list[Num] | None = Field(default=None, max_length=64)


class ZoneBoxModel(_Strict):
    min: tuple[Num, Num, Num]
    max: tuple[Num, Num, Num]

    @field_validator("min", "max")
    @classmethod
    def _finite(cls, v: tuple[float, float, float]) -> tuple[float, float, float]:
        if not all(math.isfinite(x) for x in v):  # a NaN bound would make every test false
            raise ValueError(f"zone box bounds must be finite numbers, got {list(v)}")
        return v


class ExtraTermModel(_Strict):
    """A lab-declared term (`extra_terms:`), e.g. `{name: dest.ph, kind: number, unit: '1'}`."""

    name: str
    kind: TermKind
    entity: str | None = None
    quantity: Quantity = Quantity.OTHER
    unit: str | None = None
    values: list[str] | None = None
    description: str = ""
    nonnegative: Flag = False

    def decl(self) -> TermDecl:
        entity = self.entity or self.name.split(".", 1)[0]
        return TermDecl(self.name, self.kind, entity, self.quantity, self.unit,
                        tuple(self.values) if self.values is not None else None,
                        self.description, self.nonnegative)


class LabStateModel(_Strict):
    containers: dict[str, ContainerModel] = Field(default_factory=dict)
    hotplate: HotplateModel | None = None
    fume_hood: FumeHoodModel | None = None
    centrifuge: CentrifugeModel | None = None
    ppe: PPEModel | None = None
    robot: RobotModel | None = None
    zones: dict[str, list[str]] = Field(default_factory=dict)
    zone_boxes: dict[str, ZoneBoxModel] = Field(default_factory=dict)
    done: list[str] = Field(default_factory=list)
    air_ppm: dict[str, Num] = Field(default_factory=dict)
    extra: dict[str, Num | Flag | str] = Field(default_factory=dict)
    extra_terms: list[ExtraTermModel] = Field(default_factory=list)
    devices: list[str] = Field(default_factory=list, max_length=MAX_DEVICES)

    @field_validator("devices")
    @classmethod
    def _device_ids(cls, v: list[str]) -> list[str]:
        for d in v:
            if not DEVICE_ID.fullmatch(d):
                raise ValueError(f"device id {d!r} must match {DEVICE_ID.pattern}")
            if d in EQUIPMENT:
                raise ValueError(f"{d!r} is modelled equipment (its own section), not an extra device")
        return v

    @field_validator("containers")
    @classmethod
    def _count(cls, v: dict[str, ContainerModel]) -> dict[str, ContainerModel]:
        if len(v) > MAX_CONTAINERS:
            raise ValueError(f"more than {MAX_CONTAINERS} containers")
        return v


def _opt(model: BaseModel | None, cls: type) -> Any:
    return None if model is None else cls(**model.model_dump())


def _validated(data: Mapping[str, Any]) -> LabStateModel:
    if not isinstance(data, Mapping):
        raise ValueError("a lab state must be a mapping (JSON object / YAML mapping)")
    try:
        return LabStateModel.model_validate(dict(data))
    except ValidationError as e:
        err = e.errors()[0]
        where = ".".join(str(p) for p in err["loc"])
        raise ValueError(f"invalid lab state at {where}: {err['msg']}") from None


def _container(cid: str, c: ContainerModel) -> Container:
    """A container; `is_waste` defaults from a `waste_*` kind."""
    is_waste = c.is_waste
    if is_waste is None and c.kind is not None:
        is_waste = c.kind.startswith("waste_")
    return Container(
        id=cid, kind=c.kind, material=c.material, capacity_ml=c.capacity_ml, volume_ml=c.volume_ml,
        temperature_c=c.temperature_c, lidded=c.lidded, labeled=c.labeled, is_waste=is_waste,
        substances=canonical_substances(c.substances, f"containers.{cid}.substances"),
        location=c.location, extra=dict(c.extra))


def _robot(m: LabStateModel, containers: Mapping[str, Container]) -> RobotState | None:
    """The robot; what it holds must be a container or a declared device."""
    r = m.robot
    if r is None:
        return None
    robot = RobotState(
        holding=r.holding, ee_x_m=r.ee.x_m, ee_y_m=r.ee.y_m, ee_z_m=r.ee.z_m,
        ee_speed_m_s=r.ee.speed_m_s, ee_quat=r.ee.quat, gripper_force_n=r.gripper.force_n,
        q=None if r.q is None else np.asarray(r.q, dtype=float),
        dq=None if r.dq is None else np.asarray(r.dq, dtype=float))
    if robot.holding is not None and robot.holding not in containers and robot.holding not in m.devices:
        raise ValueError(f"invalid lab state at robot.holding: unknown container or device {robot.holding!r}")
    return robot


def state_from_dict(data: Mapping[str, Any]) -> LabState:
    """Validate and convert; raises ValueError with a one-line reason."""
    m = _validated(data)
    check_names(m.containers, m.zones, m.devices)
    extra_terms = tuple(t.decl() for t in m.extra_terms)
    check_extra(m.extra, {cid: c.extra for cid, c in m.containers.items()}, extra_terms)
    containers = {cid: _container(cid, c) for cid, c in m.containers.items()}
    return LabState(
        containers=containers,
        hotplate=_opt(m.hotplate, Hotplate), fume_hood=_opt(m.fume_hood, FumeHood),
        centrifuge=_opt(m.centrifuge, Centrifuge), ppe=_opt(m.ppe, PPE), robot=_robot(m, containers),
        zones={k: frozenset(v) for k, v in m.zones.items()},
        zone_boxes={k: ZoneBox(b.min, b.max) for k, b in m.zone_boxes.items()},
        done=list(m.done), air_ppm=canonical_air(m.air_ppm), extra=dict(m.extra), extra_terms=extra_terms,
        devices=frozenset(m.devices))


def parse_yaml(text: str) -> Any:
    """Strict YAML (`ir.strict_load.loads_yaml`: YAML 1.2 booleans, no repeated keys, no
    aliases or merge keys)."""
    return loads_yaml(text)


def load_state(path: str | Path) -> LabState:
    """Read YAML or JSON (YAML is a superset; `yaml.safe_load` only)."""
    p = Path(path)
    text = read_text(p, MAX_STATE_BYTES)  # regular file only (no FIFO hang), size, binary, UTF-8
    data = loads_json(text) if p.suffix.lower() == ".json" else loads_yaml(text)
    return state_from_dict(data if data is not None else {})


def _drop_none(d: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in d.items() if v is not None}


def _container_dict(c: Container) -> dict[str, Any]:
    d = _drop_none({"kind": c.kind, "material": c.material, "capacity_ml": c.capacity_ml,
                    "volume_ml": c.volume_ml, "temperature_c": c.temperature_c,
                    "lidded": c.lidded, "labeled": c.labeled, "is_waste": c.is_waste,
                    "location": c.location})
    d["substances"] = dict(c.substances)
    if c.extra:
        d["extra"] = dict(c.extra)
    return d


def _robot_dict(r: RobotState) -> dict[str, Any]:
    return _drop_none({
        "holding": r.holding,
        "ee": _drop_none({"x_m": r.ee_x_m, "y_m": r.ee_y_m, "z_m": r.ee_z_m,
                          "speed_m_s": r.ee_speed_m_s,
                          "quat": list(r.ee_quat) if r.ee_quat is not None else None}),
        "gripper": _drop_none({"force_n": r.gripper_force_n}),
        "q": None if r.q is None else [float(x) for x in r.q],
        "dq": None if r.dq is None else [float(x) for x in r.dq],
    })


def _term_dict(t: TermDecl) -> dict[str, Any]:
    return _drop_none({
        "name": t.name, "kind": t.kind.value, "entity": t.entity, "quantity": t.quantity.value,
        "unit": t.unit, "values": list(t.values) if t.values is not None else None,
        "description": t.description or None, "nonnegative": t.nonnegative or None})


def state_to_dict(s: LabState) -> dict[str, Any]:
    """The SPEC.md JSON form (None fields left out, so a round trip keeps them unknown)."""
    out: dict[str, Any] = {"containers": {cid: _container_dict(c) for cid, c in s.containers.items()}}
    for name in EQUIPMENT + ("ppe",):
        obj = getattr(s, name)
        if obj is not None:
            out[name] = _drop_none({f: getattr(obj, f) for f in obj.__slots__})
    if s.robot is not None:
        out["robot"] = _robot_dict(s.robot)
    out["zones"] = {k: sorted(v) for k, v in s.zones.items()}
    if s.zone_boxes:
        out["zone_boxes"] = {k: {"min": list(b.lo), "max": list(b.hi)} for k, b in s.zone_boxes.items()}
    out["done"] = list(s.done)
    out["air_ppm"] = dict(s.air_ppm)
    out["extra"] = dict(s.extra)
    if s.extra_terms:
        out["extra_terms"] = [_term_dict(t) for t in s.extra_terms]
    if s.devices:
        out["devices"] = sorted(s.devices)
    return out
