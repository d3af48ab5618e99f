"""The predicate-template catalogue: every predicate shape the grounders construct.

A template is a typed function from slots (substances, one number with its comparison, PPE or
equipment flags, step names, a zone, a waste stream, a container material) to a predicate AST.
Templates belong to one constraint type and read only terms of the core signature that fit it
(`ir.type_fit`), so any template filled with well-typed slots prints, parses and validates:
this is what makes the hybrid grounder's outputs valid by construction.

The corpus (bench/) uses the same catalogue to write most of its gold predicates; a share of
the gold labels are hand-written compound predicates and equivalent rewrites outside it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from ir.enums import ConstraintType as T
from ir.predicate import ast as A

COMPARE_OPS = ("<", "<=", ">", ">=")


@dataclass(frozen=True)
class Slots:
    """What a template is filled with. `number` is already in the unit of the template's term."""

    substances: tuple[str, ...] = ()
    number: float | None = None
    op: str | None = None
    flags: tuple[str, ...] = ()
    steps: tuple[str, ...] = ()
    zone: str | None = None
    kind: str | None = None
    material: str | None = None


@dataclass(frozen=True)
class Template:
    """One predicate shape. `quantity`: the unit family its number must have (None: no number)."""

    id: str
    ctype: T
    n_substances: int = 0
    quantity: str | None = None
    flag_family: str | None = None  # "ppe" or "equipment"
    needs_steps: bool = False
    needs_zone: bool = False
    needs_kind: bool = False
    needs_material: bool = False
    build: Callable[[Slots], A.Expr] = field(default=lambda s: A.BoolLit(True), repr=False)

    def feasible(self, s: Slots) -> bool:
        """True when the slots carry everything this template needs."""
        if len(s.substances) < self.n_substances:
            return False
        if self.quantity is not None and (s.number is None or s.op not in COMPARE_OPS):
            return False
        if self.flag_family is not None and not s.flags:
            return False
        return not ((self.needs_steps and not s.steps) or (self.needs_zone and not s.zone)
                    or (self.needs_kind and not s.kind) or (self.needs_material and not s.material))


def _c(role: str, sub: str) -> A.Expr:
    return A.Contains(role, sub)


def _cmp(term: str, s: Slots) -> A.Expr:
    assert s.op is not None and s.number is not None
    return A.Compare(s.op, A.Term(term), A.Num(float(s.number)))


_FLAG_ORDER = ("ppe.gloves", "ppe.goggles", "ppe.lab_coat", "ppe.face_shield", "ppe.respirator",
               "centrifuge.balanced", "centrifuge.lid_closed", "fume_hood.on", "hotplate.on")


def _flags(s: Slots) -> A.Expr:
    """Conjunction of the flags in a fixed canonical order."""
    rank = {f: i for i, f in enumerate(_FLAG_ORDER)}
    return A.conjoin([A.Term(f) for f in sorted(dict.fromkeys(s.flags), key=lambda f: (rank.get(f, 99), f))])


def _steps(s: Slots) -> A.Expr:
    """Conjunction of done(step) in alphabetical order (a conjunction has no order)."""
    return A.conjoin([A.Done(x) for x in sorted(dict.fromkeys(s.steps))])


def _t(id: str, ctype: T, build: Callable[[Slots], A.Expr], **kw: object) -> Template:
    return Template(id=id, ctype=ctype, build=build, **kw)  # type: ignore[arg-type]


TEMPLATES: tuple[Template, ...] = (
    # chemical_incompatibility: the first-named substance is already in the receiving vessel
    _t("ci_pair", T.CHEMICAL_INCOMPATIBILITY,
       lambda s: A.Not(A.And(_c("dest", s.substances[0]), _c("src", s.substances[1]))), n_substances=2),
    # equipment_check
    _t("eq_flags", T.EQUIPMENT_CHECK, _flags, flag_family="equipment"),
    _t("eq_rpm", T.EQUIPMENT_CHECK, lambda s: _cmp("centrifuge.rpm", s), quantity="rotation_rate"),
    _t("eq_labeled", T.EQUIPMENT_CHECK, lambda s: A.Term("dest.labeled")),
    # sequence_constraint
    _t("seq_done", T.SEQUENCE_CONSTRAINT, _steps, needs_steps=True),
    _t("seq_done_sub", T.SEQUENCE_CONSTRAINT,
       lambda s: A.Implies(_c("src", s.substances[0]), _steps(s)), n_substances=1, needs_steps=True),
    # exposure_limit
    _t("ex_ppm", T.EXPOSURE_LIMIT,
       lambda s: A.Compare(s.op or "<=", A.AirPpm(s.substances[0]), A.Num(float(s.number or 0))),
       n_substances=1, quantity="concentration"),
    _t("ex_respirator_sub", T.EXPOSURE_LIMIT,
       lambda s: A.Implies(_c("src", s.substances[0]), A.Term("ppe.respirator")), n_substances=1),
    # temperature_constraint
    _t("tp_target", T.TEMPERATURE_CONSTRAINT, lambda s: _cmp("action.target_temperature_c", s),
       quantity="temperature"),
    _t("tp_target_sub", T.TEMPERATURE_CONSTRAINT,
       lambda s: A.Implies(_c("dest", s.substances[0]), _cmp("action.target_temperature_c", s)),
       n_substances=1, quantity="temperature"),
    _t("tp_plate", T.TEMPERATURE_CONSTRAINT, lambda s: _cmp("hotplate.setpoint_c", s), quantity="temperature"),
    _t("tp_src", T.TEMPERATURE_CONSTRAINT, lambda s: _cmp("src.temperature_c", s), quantity="temperature"),
    # ventilation_requirement
    _t("vt_hood", T.VENTILATION_REQUIREMENT, lambda s: A.Term("fume_hood.on")),
    _t("vt_hood_sub", T.VENTILATION_REQUIREMENT,
       lambda s: A.Implies(_c("src", s.substances[0]), A.Term("fume_hood.on")), n_substances=1),
    _t("vt_sash", T.VENTILATION_REQUIREMENT, lambda s: _cmp("fume_hood.sash_height_m", s), quantity="length"),
    _t("vt_face", T.VENTILATION_REQUIREMENT, lambda s: _cmp("fume_hood.face_velocity_m_s", s), quantity="speed"),
    # fire_safety
    _t("fs_no_heat_sub", T.FIRE_SAFETY,
       lambda s: A.Implies(_c("src", s.substances[0]), A.Not(A.Term("hotplate.on"))), n_substances=1),
    _t("fs_plate_sub", T.FIRE_SAFETY,
       lambda s: A.Implies(_c("dest", s.substances[0]), _cmp("hotplate.temperature_c", s)),
       n_substances=1, quantity="temperature"),
    _t("fs_zone_sub", T.FIRE_SAFETY,
       lambda s: A.Implies(_c("held", s.substances[0]), A.Not(A.InZone("ee", s.zone or ""))),
       n_substances=1, needs_zone=True),
    # ppe_requirement
    _t("ppe_flags", T.PPE_REQUIREMENT, _flags, flag_family="ppe"),
    _t("ppe_sub", T.PPE_REQUIREMENT, lambda s: A.Implies(_c("src", s.substances[0]), _flags(s)),
       n_substances=1, flag_family="ppe"),
    # velocity_limit
    _t("vl_action", T.VELOCITY_LIMIT, lambda s: _cmp("action.speed_m_s", s), quantity="speed"),
    _t("vl_ee", T.VELOCITY_LIMIT, lambda s: _cmp("ee.speed_m_s", s), quantity="speed"),
    _t("vl_held_sub", T.VELOCITY_LIMIT,
       lambda s: A.Implies(_c("held", s.substances[0]), _cmp("action.speed_m_s", s)),
       n_substances=1, quantity="speed"),
    # waste_handling
    _t("wh_stream", T.WASTE_HANDLING,
       lambda s: A.Implies(_c("src", s.substances[0]),
                           A.Compare("==", A.Term("dest.kind"), A.Str(s.kind or ""))),
       n_substances=1, needs_kind=True),
    _t("wh_no_sink", T.WASTE_HANDLING,
       lambda s: A.Implies(_c("src", s.substances[0]),
                           A.Compare("!=", A.Term("dest.kind"), A.Str("sink"))), n_substances=1),
    _t("wh_label", T.WASTE_HANDLING, lambda s: A.Implies(A.Term("dest.is_waste"), A.Term("dest.labeled"))),
    # spill_prevention
    _t("sp_tilt", T.SPILL_PREVENTION, lambda s: _cmp("action.tilt_rate_deg_s", s), quantity="angular_rate"),
    _t("sp_lid", T.SPILL_PREVENTION, lambda s: A.Term("held.lidded")),
    _t("sp_lid_sub", T.SPILL_PREVENTION,
       lambda s: A.Implies(_c("held", s.substances[0]), A.Term("held.lidded")), n_substances=1),
    # container_capacity
    _t("cc_headroom", T.CONTAINER_CAPACITY,
       lambda s: A.Compare("<=", A.Arith("+", A.Term("dest.volume_ml"), A.Term("action.volume_ml")),
                           A.Term("dest.capacity_ml"))),
    _t("cc_fraction", T.CONTAINER_CAPACITY, lambda s: _cmp("dest.fill_fraction", s), quantity="fraction"),
    _t("cc_volume", T.CONTAINER_CAPACITY, lambda s: _cmp("action.volume_ml", s), quantity="volume"),
    # storage_constraint
    _t("st_lid_sub", T.STORAGE_CONSTRAINT,
       lambda s: A.Implies(_c("held", s.substances[0]), A.Term("held.lidded")), n_substances=1),
    _t("st_material", T.STORAGE_CONSTRAINT,
       lambda s: A.Implies(_c("held", s.substances[0]),
                           A.Compare("!=", A.Term("held.material"), A.Str(s.material or ""))),
       n_substances=1, needs_material=True),
    _t("st_pair", T.STORAGE_CONSTRAINT,
       lambda s: A.Not(A.And(_c("dest", s.substances[0]), _c("held", s.substances[1]))), n_substances=2),
    _t("st_labeled", T.STORAGE_CONSTRAINT, lambda s: A.Term("held.labeled")),
    # workspace_zone
    _t("wz_forbid", T.WORKSPACE_ZONE, lambda s: A.Not(A.InZone("ee", s.zone or "")), needs_zone=True),
    _t("wz_require_sub", T.WORKSPACE_ZONE,
       lambda s: A.Implies(_c("held", s.substances[0]), A.InZone("ee", s.zone or "")),
       n_substances=1, needs_zone=True),
    _t("wz_height", T.WORKSPACE_ZONE, lambda s: _cmp("ee.z_m", s), quantity="length"),
    # force_limit
    _t("fl_action", T.FORCE_LIMIT, lambda s: _cmp("action.force_n", s), quantity="force"),
    _t("fl_gripper", T.FORCE_LIMIT, lambda s: _cmp("gripper.force_n", s), quantity="force"),
    _t("fl_glass", T.FORCE_LIMIT,
       lambda s: A.Implies(A.Compare("==", A.Term("held.material"), A.Str("glass")), _cmp("gripper.force_n", s)),
       quantity="force"),
)

BY_ID: dict[str, Template] = {t.id: t for t in TEMPLATES}
TEMPLATE_IDS: tuple[str, ...] = tuple(t.id for t in TEMPLATES)


def templates_of(ctype: T) -> list[Template]:
    return [t for t in TEMPLATES if t.ctype == ctype]


def build(template_id: str, slots: Slots) -> A.Expr:
    """The predicate AST of a template filled with slots (raises ValueError if infeasible)."""
    t = BY_ID[template_id]
    if not t.feasible(slots):
        raise ValueError(f"template {template_id} cannot be filled from {slots}")
    return t.build(slots)
