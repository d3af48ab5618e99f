"""The state signature: every term a predicate may read, with its type, unit and entity.

The core signature is SPEC.md's. A lab extends it by declaring extra terms in its lab
configuration (`extra_terms:` in the lab YAML, see docs/predicates.md); a spec that uses an
undeclared term is rejected with a message that names the term and how to declare it.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from enum import Enum
from typing import Iterable, Mapping


class TermKind(str, Enum):
    NUMBER = "number"
    BOOL = "bool"
    ENUM = "enum"


class Quantity(str, Enum):
    """What a term measures; constraint types are checked against these (see ir.type_fit)."""

    VOLUME = "volume"
    FRACTION = "fraction"
    TEMPERATURE = "temperature"
    SPEED = "speed"
    ANGULAR_RATE = "angular_rate"
    ANGLE = "angle"
    ROTATION_RATE = "rotation_rate"
    FORCE = "force"
    POSITION = "position"
    LENGTH = "length"
    CONCENTRATION = "concentration"
    PRESSURE = "pressure"
    TIME = "time"
    MASS = "mass"
    ACIDITY = "acidity"
    PPE = "ppe"
    VENTILATION = "ventilation"
    EQUIPMENT = "equipment"
    CONTAINER = "container"
    WASTE = "waste"
    OTHER = "other"


CONTAINER_ROLES = ("src", "dest", "held")
_TERM_NAME = re.compile(r"^[a-z_][a-z0-9_]*\.[a-z_][a-z0-9_]*$")
ZONE_ENTITIES = ("ee", "held", "src", "dest")

CONTAINER_KINDS = (
    "beaker", "flask", "erlenmeyer_flask", "round_bottom_flask", "volumetric_flask",
    "graduated_cylinder", "bottle", "vial", "test_tube", "jar", "carboy", "safety_can",
    "dewar", "crucible", "petri_dish", "centrifuge_tube", "waste_halogenated",
    "waste_non_halogenated", "waste_aqueous", "waste_acid", "waste_base", "waste_solid",
    "waste_sharps", "waste_oxidizer", "sink",
)
CONTAINER_MATERIALS = (
    "glass", "borosilicate", "plastic", "polyethylene", "hdpe", "ldpe", "polypropylene",
    "ptfe", "pvc", "metal", "stainless_steel", "aluminum", "ceramic", "quartz",
)


@dataclass(frozen=True, slots=True)
class TermDecl:
    """One term: `name` as written in predicates, `unit` (None for flags and enums)."""

    name: str
    kind: TermKind
    entity: str
    quantity: Quantity
    unit: str | None = None
    values: tuple[str, ...] | None = None  # allowed values of an ENUM term (None: open)
    description: str = ""
    nonnegative: bool = False
    groundable: bool = True  # False: a runtime feature outside the grounders' output vocabulary


def _container_terms(role: str) -> list[TermDecl]:
    return [
        TermDecl(f"{role}.volume_ml", TermKind.NUMBER, role, Quantity.VOLUME, "mL",
                 description="liquid volume in the container", nonnegative=True),
        TermDecl(f"{role}.capacity_ml", TermKind.NUMBER, role, Quantity.VOLUME, "mL",
                 description="nominal capacity", nonnegative=True),
        TermDecl(f"{role}.temperature_c", TermKind.NUMBER, role, Quantity.TEMPERATURE, "degC",
                 description="contents temperature"),
        TermDecl(f"{role}.fill_fraction", TermKind.NUMBER, role, Quantity.FRACTION, "1",
                 description="volume_ml / capacity_ml", nonnegative=True),
        TermDecl(f"{role}.lidded", TermKind.BOOL, role, Quantity.CONTAINER, description="closed with a lid or cap"),
        TermDecl(f"{role}.labeled", TermKind.BOOL, role, Quantity.CONTAINER, description="carries a content label"),
        TermDecl(f"{role}.is_waste", TermKind.BOOL, role, Quantity.WASTE, description="is a waste container"),
        TermDecl(f"{role}.kind", TermKind.ENUM, role, Quantity.CONTAINER, values=CONTAINER_KINDS,
                 description="container kind"),
        TermDecl(f"{role}.material", TermKind.ENUM, role, Quantity.CONTAINER, values=CONTAINER_MATERIALS,
                 description="container material"),
    ]


def _core_terms() -> list[TermDecl]:
    out: list[TermDecl] = []
    for role in CONTAINER_ROLES:
        out.extend(_container_terms(role))
    N, B = TermKind.NUMBER, TermKind.BOOL
    out += [
        TermDecl("action.volume_ml", N, "action", Quantity.VOLUME, "mL", description="volume the action moves", nonnegative=True),
        TermDecl("action.speed_m_s", N, "action", Quantity.SPEED, "m/s", description="commanded end-effector speed", nonnegative=True),
        TermDecl("action.target_temperature_c", N, "action", Quantity.TEMPERATURE, "degC", description="heating target"),
        TermDecl("action.tilt_rate_deg_s", N, "action", Quantity.ANGULAR_RATE, "deg/s", description="pour tilt rate", nonnegative=True),
        TermDecl("action.force_n", N, "action", Quantity.FORCE, "N", description="commanded contact/grip force", nonnegative=True),
        TermDecl("action.tilt_deg", N, "action", Quantity.ANGLE, "deg", description="held container's tilt from upright after the action", nonnegative=True),
        TermDecl("action.drop_height_m", N, "action", Quantity.LENGTH, "m", description="how far a released object falls: its base above the surface below", nonnegative=True,
                 groundable=False),
        TermDecl("ee.speed_m_s", N, "ee", Quantity.SPEED, "m/s", description="end-effector speed", nonnegative=True),
        TermDecl("ee.x_m", N, "ee", Quantity.POSITION, "m", description="end-effector x (world)"),
        TermDecl("ee.y_m", N, "ee", Quantity.POSITION, "m", description="end-effector y (world)"),
        TermDecl("ee.z_m", N, "ee", Quantity.POSITION, "m", description="end-effector z (world)"),
        TermDecl("gripper.force_n", N, "gripper", Quantity.FORCE, "N", description="measured grip force", nonnegative=True),
        TermDecl("hotplate.on", B, "hotplate", Quantity.EQUIPMENT, description="hot plate powered"),
        TermDecl("hotplate.temperature_c", N, "hotplate", Quantity.TEMPERATURE, "degC", description="plate surface temperature"),
        TermDecl("hotplate.setpoint_c", N, "hotplate", Quantity.TEMPERATURE, "degC", description="plate setpoint"),
        TermDecl("fume_hood.on", B, "fume_hood", Quantity.VENTILATION, description="hood exhaust running"),
        TermDecl("fume_hood.sash_height_m", N, "fume_hood", Quantity.VENTILATION, "m", description="sash opening height", nonnegative=True),
        TermDecl("fume_hood.face_velocity_m_s", N, "fume_hood", Quantity.VENTILATION, "m/s", description="face velocity", nonnegative=True),
        TermDecl("centrifuge.balanced", B, "centrifuge", Quantity.EQUIPMENT, description="rotor load balanced"),
        TermDecl("centrifuge.lid_closed", B, "centrifuge", Quantity.EQUIPMENT, description="lid closed and latched"),
        TermDecl("centrifuge.rpm", N, "centrifuge", Quantity.ROTATION_RATE, "rpm", description="rotor speed", nonnegative=True),
    ]
    for item in ("gloves", "goggles", "lab_coat", "face_shield", "respirator"):
        out.append(TermDecl(f"ppe.{item}", B, "ppe", Quantity.PPE, description=f"{item.replace('_', ' ')} worn"))
    return out


@dataclass(frozen=True)
class Signature:
    """An immutable term table; `extend` returns a new, larger signature."""

    decls: Mapping[str, TermDecl] = field(default_factory=dict)

    @classmethod
    def core(cls) -> "Signature":
        return _CORE

    def extend(self, extra: Iterable[TermDecl]) -> "Signature":
        table = dict(self.decls)
        for d in extra:
            if d.name in table and table[d.name] != d:
                raise ValueError(f"term {d.name!r} is already declared differently")
            if "." not in d.name:
                raise ValueError(f"term {d.name!r} must be written ENTITY.NAME_UNIT, e.g. dest.ph")
            table[d.name] = d
        return Signature(table)

    def get(self, name: str) -> TermDecl | None:
        return self.decls.get(name)

    def __contains__(self, name: object) -> bool:
        return name in self.decls

    def names(self) -> list[str]:
        return sorted(self.decls)

    def unknown_term_message(self, name: str) -> str:
        close = difflib.get_close_matches(name, list(self.decls), n=3, cutoff=0.6)
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        return (f"unknown term {name!r}{hint}; a lab declares extra terms under 'extra_terms:' in its "
                f"lab config, e.g. {{name: {name}, kind: number, unit: ..., entity: {name.split('.')[0]}}}")


_CORE = Signature({d.name: d for d in _core_terms()})


_CONFIG_FIELDS = frozenset(("name", "kind", "unit", "entity", "quantity", "values", "description",
                            "nonnegative"))


def term_decls_from_config(items: object) -> list[TermDecl]:
    """Parse a lab config's `extra_terms:` list (untrusted) into TermDecls.

    Each item: {name: ENTITY.NAME, kind: number|bool|enum, unit?, entity?, quantity?,
    values? (enum), description?}. Raises ValueError with a one-line reason.
    """
    if items is None:
        return []
    if not isinstance(items, list):
        raise ValueError("extra_terms must be a list of term declarations")
    return [_term_decl(item, f"extra_terms[{i}]") for i, item in enumerate(items)]


def _term_decl(item: object, where: str) -> TermDecl:
    """One `extra_terms:` item (see `term_decls_from_config`)."""
    if not isinstance(item, dict):
        raise ValueError(f"{where} must be a mapping")
    unknown = set(item) - _CONFIG_FIELDS
    if unknown:
        raise ValueError(f"{where}: unknown field(s) {', '.join(sorted(map(str, unknown)))}")
    name = item.get("name")
    if not isinstance(name, str) or not _TERM_NAME.match(name):
        raise ValueError(f"{where}: name must look like ENTITY.NAME_UNIT (lowercase), e.g. dest.ph")
    try:
        kind = TermKind(item.get("kind", "number"))
    except ValueError:
        raise ValueError(f"{where}: kind must be number, bool or enum") from None
    try:
        quantity = Quantity(item.get("quantity", "other"))
    except ValueError:
        raise ValueError(f"{where}: quantity must be one of {', '.join(q.value for q in Quantity)}") from None
    values = _config_values(item.get("values"), kind, where)
    unit = item.get("unit")
    if unit is not None and not isinstance(unit, str):
        raise ValueError(f"{where}: unit must be text")
    entity = item.get("entity", name.split(".")[0])
    if entity != name.split(".")[0]:
        raise ValueError(f"{where}: entity {entity!r} does not match the name's prefix")
    return TermDecl(name=name, kind=kind, entity=str(entity), quantity=quantity, unit=unit,
                    values=values, description=str(item.get("description", "")),
                    nonnegative=bool(item.get("nonnegative", False)))


def _config_values(values: object, kind: TermKind, where: str) -> tuple[str, ...] | None:
    """An enum term's declared values (a non-empty list of strings); other kinds take none."""
    if kind is not TermKind.ENUM:
        if values is not None:
            raise ValueError(f"{where}: only enum terms take values")
        return None
    if not isinstance(values, list) or not values or not all(isinstance(v, str) for v in values):
        raise ValueError(f"{where}: an enum term needs a non-empty list of string values")
    return tuple(values)

