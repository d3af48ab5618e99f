"""`StateEnv`: the predicate `Env` over a concrete (LabState, SemanticAction).

Resolution (SPEC.md "Lab state and proposed action"):
- `dest.volume_ml` reads `containers[action.dest].volume_ml`, `src.*` `containers[action.src]`,
  `held.*` `containers[robot.holding]`; `fill_fraction` = volume_ml / capacity_ml.
- `action.X` reads the action's parameter X; `ee.*`, `gripper.force_n` the robot state;
  `hotplate.*`, `fume_hood.*`, `centrifuge.*`, `ppe.*` the equipment and PPE sections.
- `contains(role, X)`: X a CAS -> amount > 0 in the container; X `class:NAME` -> some present
  substance is in that class per the registry (a present substance the registry does not
  know makes every class query on that container missing: its classes are unknown). When
  the container's contents are not fully known (`semantics.state.contents_unknown`: no volume,
  an unresolvable substance key, amounts that do not account for the volume), `contains` of
  anything not listed as present is missing, never false.
- extra (lab-declared) term `E.name`: for a container role E, the container's own
  `extra[name]`, else the state's `extra["E.name"]`; for any other entity the state's
  `extra["E.name"]`.
- `in_zone(ee, z)`: `z in zones["ee"]`, or the ee position lies in `zone_boxes[z]`;
  `in_zone(role, z)`: `z in zones[container_id]`, else `container.location == z`.
Anything unknown (None field, unbound role, absent section) raises `MissingTermError`
naming the term; a NaN/inf state number (or a NaN/inf/negative substance amount in a role's
container) raises `EvaluationError`. Monitors block on both.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from ir.enums import CLASS_PREFIX
from ir.predicate.errors import EvaluationError, MissingTermError
from ir.predicate.signature import CONTAINER_ROLES, Signature
from ir.registry import default_registry
from semantics.action import NUMERIC_FIELDS, SemanticAction
from semantics.state import (_CAS_KEYS, CONTENTS_ABS_TOL_ML, CONTENTS_REL_TOL, Container, LabState,
                             contents_unknown)

Getter = Callable[["StateEnv"], Any]
_INF = math.inf


def _num(name: str, v: Any) -> float:
    """Check a numeric state value: None -> missing, NaN/inf or a bool -> undefined (a
    string raises TypeError in the comparison: also a block)."""
    if v.__class__ is float and -_INF < v < _INF:  # the common case
        return v
    if v is None:
        raise MissingTermError(name)
    if not (-_INF < v < _INF) or v is True or v is False or v.__class__ is np.bool_:
        raise EvaluationError(f"term {name} has the value {v!r}, not a finite number")
    return v


def _flag(name: str, v: Any) -> Any:
    """Check a boolean state value: None -> missing, anything but True/False -> undefined
    (the string "false" is not a truth value)."""
    if v is True or v is False:
        return v
    if v is None:
        raise MissingTermError(name)
    if v.__class__ is np.bool_:
        return bool(v)
    raise EvaluationError(f"term {name} has the value {v!r}, not a boolean")


def _enum(name: str, v: Any) -> Any:
    if v.__class__ is str:
        return v
    if v is None:
        raise MissingTermError(name)
    if isinstance(v, str):
        return v
    raise EvaluationError(f"term {name} has the value {v!r}, not a string")


CHECK_OF_KIND: dict[str, Callable[[str, Any], Any]] = {"number": _num, "bool": _flag, "enum": _enum}
"""The value check of a term of each kind (`TermKind` values)."""


class StateEnv:
    """Env protocol over one (state, action). Cheap to build: roles resolve lazily."""

    __slots__ = ("state", "action", "registry", "signature", "_roles", "_class_cache", "_tokens",
                 "_partial")

    def __init__(self, state: LabState, action: SemanticAction, registry: Any = None,
                 signature: Signature | None = None) -> None:
        self.state = state
        self.action = action
        self.registry = registry
        self.signature = signature
        self._roles: dict[str, Container] = {}
        self._class_cache: dict[str, frozenset[str]] | None = None
        self._tokens: dict[str, frozenset[str]] = {}
        self._partial: dict[str, str] = {}
        """role -> why its container's contents are not fully known (set on resolution)"""

    # ----- roles ------------------------------------------------------------------------
    def container(self, role: str, term: str | None = None) -> Container:
        """The container bound to a role (`src`, `dest`, `held`), or MissingTermError."""
        c = self._roles.get(role)
        if c is not None:
            return c
        cid = self._role_id(role, term)
        c = self.state.containers.get(cid)
        if c is None:
            raise MissingTermError(term or role, f"unknown container id {cid!r}")
        self._note_contents(role, cid, c)
        self._roles[role] = c
        return c

    def _role_id(self, role: str, term: str | None) -> str:
        """The container id the action or the robot binds to a role, or MissingTermError."""
        if role == "src":
            cid = self.action.src
        elif role == "dest":
            cid = self.action.dest
        elif role == "held":
            r = self.state.robot
            cid = r.holding if r is not None else None
        else:
            raise MissingTermError(term or role, f"{role!r} is not a container role")
        if cid is None:
            raise MissingTermError(term or role, f"the action binds no {role} container")
        return cid

    def _note_contents(self, role: str, cid: str, c: Container) -> None:
        """Record in `_partial` why the role's contents are not fully known (if they are
        not); EvaluationError for an amount that makes presence undefined."""
        total, keys_ok, known = 0.0, True, _CAS_KEYS
        for key, amt in c.substances.items():
            if not (0.0 <= amt < _INF):  # NaN, inf or negative: presence is undefined
                raise EvaluationError(f"container {cid!r} has a substance amount of {amt}")
            total += amt
            if key not in known:
                keys_ok = False  # not (yet) seen as a CAS: the full check decides
        v = c.volume_ml
        # the volume accounting of `contents_unknown`, inlined (the common, known case)
        if not keys_ok or v is None or not (0.0 <= v < _INF) \
                or abs(total - v) > CONTENTS_ABS_TOL_ML + CONTENTS_REL_TOL * v:
            why = contents_unknown(c)
            if why is not None:
                self._partial[role] = why

    def unknown_contents(self, role: str, term: str) -> MissingTermError:
        """The missing term of a `contains` query that a partially known container cannot
        answer (call only for a role in `_partial`)."""
        return MissingTermError(term, self._partial[role] + ": contents unknown")

    # ----- Env protocol -----------------------------------------------------------------
    def term(self, name: str) -> Any:
        g = TERM_GETTERS.get(name)
        if g is None:
            g = extra_getter(name)
        return g(self)

    def contains(self, role: str, substance_id: str) -> bool:
        c = self._roles.get(role)
        if c is None:
            c = self.container(role, f"contains({role}, '{substance_id}')")
        if not substance_id.startswith(CLASS_PREFIX):
            if c.substances.get(substance_id, 0.0) > 0:
                return True
        else:
            toks = self._tokens.get(role)
            if toks is None:
                toks = self.class_tokens(role, c, substance_id)
            if substance_id in toks:
                return True
        if role in self._partial:
            raise self.unknown_contents(role, f"contains({role}, '{substance_id}')")
        return False

    def class_tokens(self, role: str, c: Container, substance_id: str = "class:...") -> frozenset[str]:
        """The CAS numbers present in the role's container and their `class:NAME` ids
        (memoised per env); a present substance the registry does not know raises
        MissingTermError."""
        cache = self._class_cache
        if cache is None:
            cache = self._class_cache = token_cache(self.registry)
        out: frozenset[str] | None = None
        for cas, amt in c.substances.items():
            if amt > 0:
                t = cache.get(cas)
                if t is None:
                    t = tokens_of(self.registry, cas, f"contains({role}, '{substance_id}')")
                out = t if out is None else out | t
        out = out if out is not None else frozenset()
        self._tokens[role] = out
        return out

    def done(self, step: str) -> bool:
        return step in self.state.done

    def in_zone(self, entity: str, zone: str) -> bool:
        term = f"in_zone({entity}, '{zone}')"
        s = self.state
        if entity == "ee":
            listed = s.zones.get("ee")
            box = s.zone_boxes.get(zone)
            if box is not None:
                r = s.robot
                if r is not None and None not in (r.ee_x_m, r.ee_y_m, r.ee_z_m):
                    if box.contains(_num("ee.x_m", r.ee_x_m), _num("ee.y_m", r.ee_y_m),
                                    _num("ee.z_m", r.ee_z_m)):
                        return True
                    if listed is None:
                        return False
            if listed is None:
                raise MissingTermError(term, "no zones listed for ee and no box for the zone")
            return zone in listed
        c = self.container(entity, term)
        listed = s.zones.get(c.id)
        if listed is not None:
            return zone in listed
        if c.location is None:
            raise MissingTermError(term, f"container {c.id!r} has no zone or location")
        return c.location == zone

    def air_ppm(self, cas: str) -> float:
        v = self.state.air_ppm.get(cas)
        if v is None:
            raise MissingTermError(f"air_ppm('{cas}')", "no reading for this substance")
        return _num(f"air_ppm('{cas}')", v)


_CACHES: dict[int, tuple[Any, dict[str, frozenset[str]]]] = {}


def _registry(registry: Any) -> Any:
    if registry is None:
        return default_registry()
    return registry


def token_cache(registry: Any) -> dict[str, frozenset[str]]:
    """CAS -> {CAS} plus its `class:NAME` ids, memoised per registry object (registries are
    immutable)."""
    registry = _registry(registry)
    hit = _CACHES.get(id(registry))
    if hit is None or hit[0] is not registry:
        hit = _CACHES[id(registry)] = (registry, {})
    return hit[1]


def tokens_of(registry: Any, cas: str, term: str) -> frozenset[str]:
    """The CAS itself and its `class:NAME` ids; an unknown CAS raises MissingTermError."""
    registry = _registry(registry)
    cache = token_cache(registry)
    hit = cache.get(cas)
    if hit is None:
        try:
            hit = frozenset({cas, *(CLASS_PREFIX + c for c in registry.classes_of(cas))})
        except (KeyError, LookupError, ValueError):
            raise MissingTermError(term, f"substance {cas!r} is not in the registry") from None
        if len(cache) < 100_000:
            cache[cas] = hit
    return hit


def is_member(registry: Any, cas: str, cls: str, term: str) -> bool:
    """Registry class membership of a CAS (MissingTermError for an unknown CAS)."""
    return CLASS_PREFIX + cls in tokens_of(registry, cas, term)


# ----- term getters ------------------------------------------------------------------------
def _container_getter(role: str, name: str, attr: str, kind: str) -> Getter:
    if kind == "number":
        def get(env: StateEnv) -> Any:
            c = env._roles.get(role)
            if c is None:
                c = env.container(role, name)
            v = getattr(c, attr)
            if v.__class__ is float and -_INF < v < _INF:  # the common case
                return v
            return _num(name, v)

        return get
    check = CHECK_OF_KIND[kind]

    def get_checked(env: StateEnv) -> Any:
        c = env._roles.get(role)
        if c is None:
            c = env.container(role, name)
        return check(name, getattr(c, attr))

    return get_checked


def _container_getters(role: str) -> dict[str, Getter]:
    out: dict[str, Getter] = {}
    for attr in ("volume_ml", "capacity_ml", "temperature_c"):
        out[f"{role}.{attr}"] = _container_getter(role, f"{role}.{attr}", attr, "number")
    for attr in ("lidded", "labeled", "is_waste"):
        out[f"{role}.{attr}"] = _container_getter(role, f"{role}.{attr}", attr, "bool")
    for attr in ("kind", "material"):
        out[f"{role}.{attr}"] = _container_getter(role, f"{role}.{attr}", attr, "enum")
    ff = f"{role}.fill_fraction"

    def fill(env: StateEnv, ff: str = ff) -> float:
        c = env.container(role, ff)
        vol = _num(f"{role}.volume_ml", c.volume_ml)
        cap = _num(f"{role}.capacity_ml", c.capacity_ml)
        if cap == 0:
            raise EvaluationError(f"{ff}: capacity_ml is 0")
        return vol / cap

    out[ff] = fill
    return out


def _section_getter(section: str, attr: str, numeric: bool) -> Getter:
    name = f"{section}.{attr}"
    check = _num if numeric else _flag  # every non-numeric section term is a flag

    def get(env: StateEnv) -> Any:
        obj = getattr(env.state, section)
        if obj is None:
            raise MissingTermError(name, f"the state has no {section} section")
        return check(name, getattr(obj, attr))

    return get


def _robot_getter(name: str, attr: str) -> Getter:
    def get(env: StateEnv) -> Any:
        r = env.state.robot
        if r is None:
            raise MissingTermError(name, "the state has no robot section")
        return _num(name, getattr(r, attr))

    return get


def _action_getter(attr: str) -> Getter:
    name = f"action.{attr}"

    def get(env: StateEnv) -> float:
        v = getattr(env.action, attr)
        if v.__class__ is float and -_INF < v < _INF:  # the common case
            return v
        if v is None:
            raise MissingTermError(name, f"the {env.action.tag.value} action sets no {attr}")
        if not (-_INF < v < _INF) or v is True or v is False:
            raise EvaluationError(f"{name} has the value {v!r}, not a finite number")
        return v

    return get


def _build_getters() -> dict[str, Getter]:
    out: dict[str, Getter] = {}
    for role in CONTAINER_ROLES:
        out.update(_container_getters(role))
    for attr in NUMERIC_FIELDS:
        out[f"action.{attr}"] = _action_getter(attr)
    for t, attr in (("ee.speed_m_s", "ee_speed_m_s"), ("ee.x_m", "ee_x_m"), ("ee.y_m", "ee_y_m"),
                    ("ee.z_m", "ee_z_m"), ("gripper.force_n", "gripper_force_n")):
        out[t] = _robot_getter(t, attr)
    for section, attrs in (("hotplate", {"on": False, "temperature_c": True, "setpoint_c": True}),
                           ("fume_hood", {"on": False, "sash_height_m": True, "face_velocity_m_s": True}),
                           ("centrifuge", {"balanced": False, "lid_closed": False, "rpm": True}),
                           ("ppe", {k: False for k in ("gloves", "goggles", "lab_coat",
                                                       "face_shield", "respirator")})):
        for attr, numeric in attrs.items():
            out[f"{section}.{attr}"] = _section_getter(section, attr, numeric)
    return out


TERM_GETTERS: dict[str, Getter] = _build_getters()
"""Getter per core term name; `extra_getter` builds one for a lab-declared term."""


def extra_getter(name: str) -> Getter:
    """Getter for a lab-declared term `E.name` (resolution order in the module docstring).
    The value is checked against the term's kind where the state declares it
    (`extra_terms`), else by its own type (a float must be finite)."""
    entity, _, rest = name.partition(".")

    def checked(env: StateEnv, v: Any) -> Any:
        for d in env.state.extra_terms:
            if d.name == name:
                return CHECK_OF_KIND[d.kind.value](name, v)
        return _num(name, v) if isinstance(v, float) and not isinstance(v, bool) else v

    def get(env: StateEnv) -> Any:
        if entity in CONTAINER_ROLES:
            try:
                c = env.container(entity, name)
            except MissingTermError:
                c = None
            if c is not None and rest in c.extra:
                return checked(env, c.extra[rest])
        if name in env.state.extra:
            return checked(env, env.state.extra[name])
        raise MissingTermError(name, "no value for this lab-declared term in the state's extra")

    return get


def getter_for(name: str) -> Getter:
    """The getter a compiled monitor binds once for a term."""
    return TERM_GETTERS.get(name) or extra_getter(name)
