"""THE effect model: what each semantic action does to the lab state, as update rules.

One definition serves three users: the shield (post-state checks, `substitute` gives the
weakest precondition of a post-state predicate), smt (lowers the same `Update`s to Z3 for
bounded model checking of plans) and robosuite_envs (`apply_effect`, one-step prediction).

An `Update(target, expr)` says: after the action, `target` has the value `expr` had *before*
it (all updates of one action are simultaneous). Targets:
- a term name (`dest.volume_ml`); derived `*.fill_fraction` updates are listed explicitly
  so that substitution stays exact (they equal new volume / capacity);
- `Contains(role, "*")`: a schema, one update per substance id (CAS or `class:NAME`) with `*`
  replaced by that id in target and expr (class ids too: a mixture is in a class iff one of
  its parts is);
- `Done(step)`: the step becomes done;
- `InZone(entity, zone)` with expr `true`: the entity is in `zone` afterwards and in no other
  listed zone (`exclusive`).
`required=False` marks updates skipped when they read an action parameter the action leaves
unset (e.g. `ee.speed_m_s := action.speed_m_s`). Everything else a required update reads must
exist, or `apply_effect` raises `MissingTermError`.

Beyond term updates, `apply_effect` rebinds the `held` role (pick: robot.holding := src or
dest; place/store: holding := none) and moves substance amounts in proportion
f = min(1, action.volume_ml / src.volume_ml) (f = 1 when src.volume_ml is 0; nothing moves
when action.volume_ml <= 0), which agrees with the `Contains` schema above. docs/effects.md tabulates every tag.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from ir.enums import ActionTag
from ir.predicate import ast as A
from ir.predicate.errors import MissingTermError
from ir.predicate.evaluate import evaluate
from ir.predicate.printer import to_text
from semantics.action import SemanticAction
from semantics.env import StateEnv
from semantics.state import EQUIPMENT, LabState, RobotState

WILDCARD = "*"
OPEN_SASH_HEIGHT_M = 0.45
"""Sash height (m) after `open` of the fume hood (a standard working height); `close` -> 0."""

Target = str | A.Contains | A.Done | A.InZone


@dataclass(frozen=True, slots=True)
class Update:
    target: Target
    expr: A.Expr
    required: bool = True
    exclusive: bool = False


def _t(name: str) -> A.Term:
    return A.Term(name)


_V = _t("action.volume_ml")
_ZERO = A.Num(0.0)


def _transfer() -> list[Update]:
    """src -> dest by action.volume_ml (pour, transfer, mix, dispose)."""
    dest_after = A.Arith("+", _t("dest.volume_ml"), _V)
    src_after = A.Arith("-", _t("src.volume_ml"), _V)
    return [
        Update("dest.volume_ml", dest_after),
        Update("src.volume_ml", src_after),
        Update("dest.fill_fraction", A.Arith("/", dest_after, _t("dest.capacity_ml"))),
        Update("src.fill_fraction", A.Arith("/", src_after, _t("src.capacity_ml"))),
        Update(A.Contains("dest", WILDCARD),
               A.Or(A.Contains("dest", WILDCARD),
                    A.And(A.Contains("src", WILDCARD), A.Compare(">", _V, _ZERO)))),
        Update(A.Contains("src", WILDCARD),
               A.And(A.Contains("src", WILDCARD),
                     A.Or(A.Compare("<=", _V, _ZERO), A.Compare(">", src_after, _ZERO)))),
        Update("ee.speed_m_s", _t("action.speed_m_s"), required=False),
    ]


def _speed() -> list[Update]:
    return [Update("ee.speed_m_s", _t("action.speed_m_s"), required=False)]


def _heat() -> list[Update]:
    tgt = _t("action.target_temperature_c")
    return [
        Update("hotplate.on", A.BoolLit(True)),
        Update("hotplate.setpoint_c", tgt),
        Update("hotplate.temperature_c", tgt),
        Update("dest.temperature_c", tgt),
    ]


def _clean() -> list[Update]:
    return [
        Update("dest.volume_ml", _ZERO),
        Update("dest.fill_fraction", _ZERO),
        Update(A.Contains("dest", WILDCARD), A.BoolLit(False)),
    ]


EFFECTS: dict[ActionTag, list[Update]] = {
    ActionTag.POUR: _transfer(),
    ActionTag.TRANSFER: _transfer(),
    ActionTag.MIX: _transfer(),
    ActionTag.DISPOSE: _transfer(),
    ActionTag.HEAT: _heat(),
    ActionTag.CLEAN: _clean(),
    ActionTag.OPEN: [Update("dest.lidded", A.BoolLit(False))],
    ActionTag.CLOSE: [Update("dest.lidded", A.BoolLit(True))],
    ActionTag.PRESS: [],
    ActionTag.PICK: _speed(),
    ActionTag.PLACE: _speed(),
    ActionTag.MOVE: _speed(),
    ActionTag.TRANSPORT: _speed(),
    ActionTag.STORE: [],
    ActionTag.STIR: [],
    ActionTag.SHAKE: [],
    ActionTag.WEIGH: [],
}
"""Updates of each tag when the action names no equipment (open/close act on dest's lid)."""

EQUIPMENT_EFFECTS: dict[tuple[ActionTag, str], list[Update]] = {
    (ActionTag.OPEN, "centrifuge"): [Update("centrifuge.lid_closed", A.BoolLit(False))],
    (ActionTag.CLOSE, "centrifuge"): [Update("centrifuge.lid_closed", A.BoolLit(True))],
    (ActionTag.OPEN, "fume_hood"): [Update("fume_hood.sash_height_m", A.Num(OPEN_SASH_HEIGHT_M))],
    (ActionTag.CLOSE, "fume_hood"): [Update("fume_hood.sash_height_m", _ZERO)],
    (ActionTag.PRESS, "hotplate"): [Update("hotplate.on", A.Not(_t("hotplate.on")))],
    (ActionTag.PRESS, "fume_hood"): [Update("fume_hood.on", A.Not(_t("fume_hood.on")))],
    (ActionTag.PRESS, "centrifuge"): [],
    (ActionTag.OPEN, "hotplate"): [],
    (ActionTag.CLOSE, "hotplate"): [],
}
"""Updates of open/close/press on a named device (`SemanticAction.equipment`)."""

TRANSFER_TAGS = frozenset({ActionTag.POUR, ActionTag.TRANSFER, ActionTag.MIX, ActionTag.DISPOSE})
ZONE_TAGS = frozenset({ActionTag.MOVE, ActionTag.TRANSPORT, ActionTag.PLACE, ActionTag.STORE})


def updates_for(tag: ActionTag | str, equipment: str | None = None, step: str | None = None,
                zone: str | None = None, devices: frozenset[str] | set[str] = frozenset()) -> list[Update]:
    """All updates of an action with this tag, device, step name and target zone. `devices`:
    the lab's other declared devices (no modelled state: only the step and zone updates)."""
    tag = ActionTag(tag)
    out = _device_updates(tag, equipment, devices)
    if zone is not None and tag in ZONE_TAGS:
        out.extend(Update(A.InZone(entity, zone), A.BoolLit(True), exclusive=True)
                   for entity in _ZONE_ENTITIES[tag])
    if step is not None:
        out.append(Update(A.Done(step), A.BoolLit(True)))
    return out


_ZONE_ENTITIES: dict[ActionTag, tuple[str, ...]] = {
    ActionTag.MOVE: ("ee",), ActionTag.TRANSPORT: ("ee", "held"), ActionTag.PLACE: ("held",),
    ActionTag.STORE: ("src",)}
"""What a zone-targeted action puts into its target zone."""


def _device_updates(tag: ActionTag, equipment: str | None, devices: frozenset[str] | set[str]) -> list[Update]:
    """The tag's own updates, or those of the named device."""
    if equipment is None:
        return list(EFFECTS[tag])
    if (tag, equipment) in EQUIPMENT_EFFECTS:
        return list(EQUIPMENT_EFFECTS[(tag, equipment)])
    if tag in TRANSFER_TAGS:
        return list(EFFECTS[tag])  # a transfer through a tool (pipette, cannula) moves the liquid
    if equipment in devices:
        return []  # a declared device without modelled state: nothing the vocabulary sees changes
    if tag in (ActionTag.OPEN, ActionTag.CLOSE, ActionTag.PRESS):
        raise ValueError(f"unknown equipment {equipment!r} (known: {', '.join(EQUIPMENT)})")
    return list(EFFECTS[tag])


def action_updates(action: SemanticAction, devices: frozenset[str] | set[str] = frozenset()) -> list[Update]:
    return updates_for(action.tag, action.equipment, action.step, action.zone, devices)


# ----- substitution (weakest precondition of a post-state predicate) -----------------------
def _instantiate(e: A.Expr, substance: str) -> A.Expr:
    """Replace the `*` substance of schema atoms by a concrete id."""
    if isinstance(e, A.Contains) and e.substance == WILDCARD:
        return A.Contains(e.container, substance)
    return _map_children(e, lambda c: _instantiate(c, substance))


def _map_children(e: A.Expr, f: Any) -> A.Expr:
    if isinstance(e, A.Neg):
        return A.Neg(f(e.operand))
    if isinstance(e, A.Not):
        return A.Not(f(e.operand))
    if isinstance(e, (A.Arith, A.Compare)):
        return type(e)(e.op, f(e.left), f(e.right))
    if isinstance(e, (A.And, A.Or, A.Implies)):
        return type(e)(f(e.left), f(e.right))
    return e


def substitute(expr: A.Expr, updates: list[Update]) -> A.Expr:
    """`expr` evaluated after the updates, written over the pre-state: expr[target := rhs].
    Optional updates must be dropped by the caller when the action lacks their parameter."""
    terms: dict[str, A.Expr] = {}
    contains: dict[str, A.Expr] = {}
    done: set[str] = set()
    zones: dict[str, tuple[str, bool]] = {}
    for u in updates:
        t = u.target
        if isinstance(t, str):
            terms[t] = u.expr
        elif isinstance(t, A.Contains):
            contains[t.container] = u.expr
        elif isinstance(t, A.Done):
            done.add(t.step)
        elif isinstance(t, A.InZone):
            zones[t.entity] = (t.zone, u.exclusive)

    def go(e: A.Expr) -> A.Expr:
        if isinstance(e, A.Term):
            return terms.get(e.name, e)
        if isinstance(e, A.Contains) and e.container in contains:
            return _instantiate(contains[e.container], e.substance)
        if isinstance(e, A.Done) and e.step in done:
            return A.BoolLit(True)
        if isinstance(e, A.InZone) and e.entity in zones:
            zone, exclusive = zones[e.entity]
            if e.zone == zone:
                return A.BoolLit(True)
            return A.BoolLit(False) if exclusive else e
        return _map_children(e, go)

    return go(expr)


def effective_updates(action: SemanticAction, devices: frozenset[str] | set[str] = frozenset()) -> list[Update]:
    """The updates that apply to this concrete action (optional ones it lacks dropped)."""
    out = []
    for u in action_updates(action, devices):
        if not u.required and any(
                n.startswith("action.") and getattr(action, n[7:], None) is None
                for n in A.terms(u.expr)):
            continue
        out.append(u)
    return out


# ----- concrete application ------------------------------------------------------------------
def apply_effect(state: LabState, action: SemanticAction, registry: Any = None) -> LabState:
    """The predicted state after `action` (a new LabState; `state` is not changed).
    Raises MissingTermError when a required update reads something the state lacks."""
    env = StateEnv(state, action, registry)
    new = state.copy()
    values: list[tuple[Update, Any]] = []
    for u in action_updates(action, state.devices):
        if isinstance(u.target, A.Contains):
            values.append((u, None))
            continue
        try:
            v = evaluate(u.expr, env)
            if isinstance(u.target, str) and u.target.startswith(("dest.", "src.", "held.")):
                env.container(u.target.split(".", 1)[0], u.target)
        except MissingTermError:
            if u.required:
                raise
            continue
        values.append((u, v))
    for u, v in values:
        _write(new, env, u, v, action)
    _rebind(new, action)
    return new


def _write(new: LabState, env: Any, u: Update, value: Any, action: SemanticAction) -> None:
    t = u.target
    if isinstance(t, A.Done):
        if t.step not in new.done:
            new.done.append(t.step)
        return
    if isinstance(t, A.InZone):
        cid = "ee" if t.entity == "ee" else _role_id(env, t.entity)
        if cid is None:
            return
        new.zones[cid] = frozenset({t.zone})
        if cid in new.containers:
            new.containers[cid].location = t.zone
        return
    if isinstance(t, A.Contains):
        _move_substances(new, env, action, t.container)
        return
    entity, _, attr = t.partition(".")
    if attr == "fill_fraction":
        return  # derived: follows from volume_ml / capacity_ml
    if entity in ("src", "dest", "held"):
        setattr(new.containers[env.container(entity).id], attr, value)
    elif entity in ("ee", "gripper"):
        setattr(_robot(new), f"{entity}_{attr}", value)
    elif entity in ("hotplate", "fume_hood", "centrifuge", "ppe"):
        setattr(getattr(new, entity), attr, value)
    else:
        new.extra[t] = value


def _robot(new: LabState) -> Any:
    if new.robot is None:
        new.robot = RobotState()
    return new.robot


def _role_id(env: Any, role: str) -> str | None:
    try:
        return env.container(role).id
    except MissingTermError:
        return None


def _move_substances(new: LabState, env: Any, action: SemanticAction, role: str) -> None:
    if action.tag == ActionTag.CLEAN:
        if role == "dest":
            new.containers[env.container("dest").id].substances = {}
        return
    if role != "src":
        return  # src and dest move together, done once from the src side
    src_pre = env.container("src")
    dest_id = env.container("dest").id
    v = float(action.volume_ml or 0.0)
    if v <= 0:
        return
    vol = src_pre.volume_ml or 0.0
    f = 1.0 if vol <= 0 or v >= vol else v / vol
    src_new = new.containers[src_pre.id]
    dest_new = new.containers[dest_id]
    moved: dict[str, float] = {}
    for cas, amt in src_pre.substances.items():
        if amt > 0:
            moved[cas] = amt * f
    src_new.substances = {cas: (0.0 if f >= 1.0 else amt * (1 - f)) if amt > 0 else amt
                          for cas, amt in src_pre.substances.items()}
    merged: dict[str, float] = dict(dest_new.substances)
    for cas, amt in moved.items():
        merged[cas] = merged.get(cas, 0.0) + amt
    dest_new.substances = merged


def _rebind(new: LabState, action: SemanticAction) -> None:
    tag = action.tag
    if tag == ActionTag.PICK:
        target = action.src or action.dest
        if target is not None:
            _robot(new).holding = target
    elif tag in (ActionTag.PLACE, ActionTag.STORE) and new.robot is not None:
        new.robot.holding = None


def describe(updates: list[Update]) -> list[Mapping[str, Any]]:
    """Updates as text (for docs and `labguard`'s JSON output)."""
    out: list[Mapping[str, Any]] = []
    for u in updates:
        t = u.target if isinstance(u.target, str) else to_text(u.target)
        out.append({"target": t, "expr": to_text(u.expr), "required": u.required,
                    "exclusive": u.exclusive})
    return out
