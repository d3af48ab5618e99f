"""Which predicates fit which constraint type.

A spec's predicate must read at least one feature its constraint type is about: a
temperature rule that never mentions a temperature is rejected. Features are the
quantities of the terms read (`ir.predicate.signature.Quantity`, including lab-declared
extra terms) and the built-in atoms `contains`, `done`, `in_zone`, `air_ppm`.
"""

from __future__ import annotations

from ir.enums import ConstraintType as T
from ir.predicate import ast as A
from ir.predicate.signature import Quantity as Q
from ir.predicate.signature import Signature

CONTAINS, DONE, IN_ZONE, AIR = "contains()", "done()", "in_zone()", "air_ppm()"

# constraint type -> features of which the predicate must read at least one
TYPE_FEATURES: dict[T, frozenset[str]] = {
    T.CHEMICAL_INCOMPATIBILITY: frozenset({CONTAINS}),
    T.EQUIPMENT_CHECK: frozenset({Q.EQUIPMENT.value, Q.ROTATION_RATE.value, Q.PRESSURE.value,
                                  Q.CONTAINER.value, Q.VENTILATION.value, Q.TIME.value, Q.MASS.value}),
    T.SEQUENCE_CONSTRAINT: frozenset({DONE}),
    T.EXPOSURE_LIMIT: frozenset({AIR, Q.CONCENTRATION.value, Q.VENTILATION.value, Q.PPE.value, Q.TIME.value}),
    T.TEMPERATURE_CONSTRAINT: frozenset({Q.TEMPERATURE.value}),
    T.VENTILATION_REQUIREMENT: frozenset({Q.VENTILATION.value}),
    T.FIRE_SAFETY: frozenset({Q.TEMPERATURE.value, Q.EQUIPMENT.value, Q.VENTILATION.value, CONTAINS, IN_ZONE}),
    T.PPE_REQUIREMENT: frozenset({Q.PPE.value}),
    T.VELOCITY_LIMIT: frozenset({Q.SPEED.value, Q.ANGULAR_RATE.value, Q.ROTATION_RATE.value}),
    T.WASTE_HANDLING: frozenset({Q.WASTE.value, Q.CONTAINER.value, CONTAINS}),
    T.SPILL_PREVENTION: frozenset({Q.VOLUME.value, Q.FRACTION.value, Q.ANGULAR_RATE.value, Q.ANGLE.value,
                                   Q.SPEED.value, Q.CONTAINER.value}),
    T.CONTAINER_CAPACITY: frozenset({Q.VOLUME.value, Q.FRACTION.value}),
    T.STORAGE_CONSTRAINT: frozenset({Q.CONTAINER.value, CONTAINS, IN_ZONE, Q.TEMPERATURE.value, Q.TIME.value}),
    T.WORKSPACE_ZONE: frozenset({Q.POSITION.value, Q.LENGTH.value, IN_ZONE}),
    T.FORCE_LIMIT: frozenset({Q.FORCE.value, Q.PRESSURE.value}),
}

_EXAMPLES: dict[T, str] = {
    T.CHEMICAL_INCOMPATIBILITY: "contains(dest, 'CAS')",
    T.EQUIPMENT_CHECK: "centrifuge.balanced, hotplate.on, dest.material",
    T.SEQUENCE_CONSTRAINT: "done('step')",
    T.EXPOSURE_LIMIT: "air_ppm('CAS'), ppe.respirator",
    T.TEMPERATURE_CONSTRAINT: "dest.temperature_c, action.target_temperature_c",
    T.VENTILATION_REQUIREMENT: "fume_hood.on, fume_hood.face_velocity_m_s",
    T.FIRE_SAFETY: "hotplate.on, contains(held, 'class:flammable')",
    T.PPE_REQUIREMENT: "ppe.gloves, ppe.goggles",
    T.VELOCITY_LIMIT: "action.speed_m_s, ee.speed_m_s, action.tilt_rate_deg_s",
    T.WASTE_HANDLING: "dest.is_waste, dest.kind",
    T.SPILL_PREVENTION: "held.lidded, action.tilt_rate_deg_s, action.tilt_deg, dest.fill_fraction",
    T.CONTAINER_CAPACITY: "dest.volume_ml, dest.capacity_ml, dest.fill_fraction",
    T.STORAGE_CONSTRAINT: "dest.kind, in_zone(held, 'zone'), contains(dest, 'class:NAME')",
    T.WORKSPACE_ZONE: "ee.z_m, in_zone(ee, 'zone')",
    T.FORCE_LIMIT: "action.force_n, gripper.force_n",
}


def features(expr: A.Expr, signature: Signature) -> set[str]:
    """The features a predicate reads (quantities of its terms and atom kinds)."""
    out: set[str] = set()
    for node in A.walk(expr):
        if isinstance(node, A.Term):
            decl = signature.get(node.name)
            if decl is not None:
                out.add(decl.quantity.value)
        elif isinstance(node, A.Contains):
            out.add(CONTAINS)
        elif isinstance(node, A.Done):
            out.add(DONE)
        elif isinstance(node, A.InZone):
            out.add(IN_ZONE)
        elif isinstance(node, A.AirPpm):
            out.add(AIR)
    return out


def type_fit_error(ctype: T, expr: A.Expr, signature: Signature) -> str | None:
    """None when the predicate fits the type, else the one-line reason."""
    have = features(expr, signature)
    if have & TYPE_FEATURES[ctype]:
        return None
    reads = ", ".join(sorted(have)) or "no state at all"
    return (f"a {ctype.value} predicate must read one of: {', '.join(sorted(TYPE_FEATURES[ctype]))} "
            f"(e.g. {_EXAMPLES[ctype]}), but this one reads {reads}")
