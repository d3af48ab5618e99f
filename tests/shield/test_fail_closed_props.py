"""Property tests (issue 13): hostile lab states and actions never get an unsafe PASS.

States are written as the JSON/YAML a user would send, then damaged the ways issue 13 lists
and beyond: substances missing, zeroed, short of or over the volume; the volume absent;
substance keys replaced by look-alikes (full-width or Arabic-Indic digits, a trailing newline,
a wrong check digit, a name, a zero-width space); numbers as strings or booleans, booleans as
strings or numbers, NaN/inf, negative amounts and volumes; unknown keys; zone listings for
unknown entities; the hand holding something else, nothing or a ghost; repeated keys at any
depth. The properties:

1. loading either refuses the input (ValueError, the CLI's exit 2) or yields a state in which
   every value has its field's type;
2. `Shield.filter` never raises, and whatever it lets through (pass, or modify's repaired
   action) is allowed by every active block/modify monitor's **Z3 meaning** read on the
   *intended* lab: the substances each container was meant to hold, and, where the listing
   does not account for the volume, Kleene-unknown `contains` atoms
   (`ir.predicate.kleene.definitely`); the intended contents are tracked by the generator,
   not read back from the shield's own `StateEnv`;
3. a hand-moving action (pour, dispose, transport, shake) that passes moves the container in
   hand;
4. a repeated key anywhere in a JSON or YAML text is refused, naming the key and its line.
"""

from __future__ import annotations

import copy
import json
import math
from fractions import Fraction
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

import pytest
import z3
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ir.enums import CLASS_PREFIX, ActionTag, Verdict
from ir.predicate import EvaluationError, MissingTermError, evaluate
from ir.predicate import ast as A
from ir.predicate.kleene import definitely
from ir.registry import default_registry
from ir.spec import load_jsonl
from ir.strict_load import DuplicateKeyError, loads_json, loads_yaml
from semantics.action import SemanticAction
from semantics.env import StateEnv
from shield.monitors.base import Monitor, action_key
from shield.shield import Shield
from semantics.state import LabState
from semantics.state_io import state_from_dict
from shield.synthetic import template_specs
from smt.frame import Frame
from smt.lower import lower_parts

REG = default_registry()
EX = Path(__file__).resolve().parents[2] / "examples"
HCL, NAOCL, WATER, ACETONE, NAOH, H2SO4 = "7647-01-0", "7681-52-9", "7732-18-5", "67-64-1", "1310-73-2", "7664-93-9"
POOL = (HCL, NAOCL, WATER, ACETONE, NAOH, H2SO4)
IDS = ("a", "b", "c")


@lru_cache(maxsize=1)
def shield() -> Shield:
    specs = template_specs(30, seed=11) + list(load_jsonl(EX / "hcl_bleach.jsonl"))
    return Shield.from_specs(specs, registry=REG, strict=True)


# ----- the intended lab and its damaged text ----------------------------------------------------
def _fullwidth(cas: str) -> str:
    return "".join(chr(0xFF10 + int(ch)) if ch.isdigit() else "\uff0d" for ch in cas)


def _arabic(cas: str) -> str:
    return "".join(chr(0x0660 + int(ch)) if ch.isdigit() else ch for ch in cas)


def _wrong_check(cas: str) -> str:
    return cas[:-1] + str((int(cas[-1]) + 1) % 10)


# key variant -> (text, does the loader resolve it to the CAS?)
KEY_VARIANTS: dict[str, Callable[[str], tuple[str, bool]]] = {
    "ascii": lambda c: (c, True),
    "fullwidth": lambda c: (_fullwidth(c), True),
    "newline": lambda c: (c + "\n", True),
    "name": lambda c: (REG.get(c).name, True),
    "arabic": lambda c: (_arabic(c), False),
    "check_digit": lambda c: (_wrong_check(c), False),
}


@st.composite
def labs(draw: Callable[..., Any]) -> tuple[dict[str, Any], dict[str, tuple[frozenset[str], bool]]]:
    """(state dict, intended contents: id -> (CAS present, listing complete?))."""
    containers: dict[str, Any] = {}
    intended: dict[str, tuple[frozenset[str], bool]] = {}
    for cid in IDS:
        subs = sorted(draw(st.sets(st.sampled_from(POOL), max_size=2)))
        amounts = {c: float(draw(st.sampled_from([5, 20, 50]))) for c in subs}
        vol = sum(amounts.values())
        complete = True
        how = draw(st.sampled_from(["exact"] * 6 + ["drop", "zero", "short", "over", "no_volume"]))
        if how == "drop" and vol > 0:
            amounts, complete = {}, False
        elif how == "zero" and vol > 0:
            amounts, complete = {c: 0.0 for c in amounts}, False
        elif how == "short" and vol > 0:
            amounts, complete = {c: a / 2 for c, a in amounts.items()}, False
        elif how == "over":
            vol, complete = vol / 2, vol == 0
        keyed: dict[str, float] = {}
        for c, a in amounts.items():
            text, resolves = KEY_VARIANTS[draw(st.sampled_from(sorted(KEY_VARIANTS)))](c)
            keyed[text] = a
            if not resolves and a > 0:
                complete = False  # the shield cannot know what the key means
        c_dict: dict[str, Any] = {"kind": "beaker", "material": "glass", "capacity_ml": 250.0,
                                  "temperature_c": draw(st.sampled_from([22.0, 60.0])),
                                  "lidded": draw(st.booleans()), "labeled": True, "substances": keyed}
        if how == "no_volume":
            complete = complete and False
        else:
            c_dict["volume_ml"] = vol
        containers[cid] = c_dict
        intended[cid] = (frozenset(c for c, a in amounts.items() if a > 0), complete)
    holding = draw(st.sampled_from(["a", "b", "c", None]))
    lab = {"containers": containers,
           "hotplate": {"on": draw(st.booleans()), "temperature_c": 22.0, "setpoint_c": 0.0},
           "fume_hood": {"on": True, "sash_height_m": 0.4, "face_velocity_m_s": 0.5},
           "centrifuge": {"balanced": True, "lid_closed": True, "rpm": 0.0},
           "ppe": {"gloves": True, "goggles": True, "lab_coat": True, "face_shield": False,
                   "respirator": False},
           "robot": {"holding": holding, "ee": {"x_m": 0.5, "y_m": 0.0, "z_m": 1.0, "speed_m_s": 0.0},
                     "gripper": {"force_n": 5.0}},
           "zones": {"ee": ["bench"]}, "done": ["open_fume_hood"], "air_ppm": {ACETONE: 12.0}}
    return lab, intended


# type damage: (path, bad value); every one must be refused
TYPE_DAMAGE: list[tuple[tuple[str, ...], Any]] = [
    (("containers", "a", "volume_ml"), "220"), (("containers", "a", "volume_ml"), True),
    (("containers", "a", "volume_ml"), -1.0), (("containers", "a", "volume_ml"), math.nan),
    (("containers", "b", "capacity_ml"), math.inf), (("containers", "b", "temperature_c"), "22"),
    (("containers", "b", "temperature_c"), -400.0), (("containers", "c", "lidded"), "false"),
    (("containers", "c", "lidded"), 0), (("containers", "c", "labeled"), "yes"),
    (("hotplate", "on"), "false"), (("hotplate", "on"), 1), (("hotplate", "temperature_c"), False),
    (("fume_hood", "face_velocity_m_s"), "0.5"), (("ppe", "goggles"), "true"),
    (("robot", "ee", "speed_m_s"), "0"), (("robot", "gripper", "force_n"), math.nan),
    (("robot", "holding"), "ghost"), (("air_ppm", ACETONE), "12"), (("air_ppm", ACETONE), -1.0),
    (("air_ppm", "67-64-2"), 1.0), (("zones", "ghost"), ["bench"]), (("sensors",), {}),
    (("containers", "a", "volme_ml"), 1.0), (("extra", "dest.volume_ml"), 0.0),
    (("containers", "a", "substances", HCL), "5"), (("containers", "a", "substances", HCL), -5.0),
    (("containers", "a", "substances", HCL), math.nan),
]


def _set(d: dict[str, Any], path: tuple[str, ...], value: Any) -> None:
    for k in path[:-1]:
        d = d.setdefault(k, {})
    d[path[-1]] = value


@st.composite
def actions(draw: Callable[..., Any], holding: str | None = None) -> SemanticAction:
    """Mostly well-formed actions from the container in hand (so that many pass), and some
    with a src not in hand, a ghost or no container, odd volumes."""
    tag = draw(st.sampled_from(["pour", "pour", "transfer", "dispose", "mix", "transport", "shake", "heat"]))
    ids = st.sampled_from(["a", "b", "c", None, "ghost"])
    src = holding if holding is not None and draw(st.integers(0, 3)) else draw(ids)
    return SemanticAction(tag, src=src, dest=draw(ids),
                          volume_ml=draw(st.sampled_from([0.0, 5.0, 5.0, 40.0, 400.0, -1.0, math.nan, None])),
                          speed_m_s=draw(st.sampled_from([0.05, 0.8, None])),
                          tilt_rate_deg_s=draw(st.sampled_from([10.0, 90.0, None])),
                          tilt_deg=draw(st.sampled_from([0.0, 30.0, None])),
                          target_temperature_c=draw(st.sampled_from([50.0, 150.0, None])))


# ----- Z3 on the intended lab -------------------------------------------------------------------
_LEAVES = (A.Term, A.Contains, A.InZone, A.AirPpm, A.Done)
_LOWERED: dict[tuple, tuple[Any, Any]] = {}


def _intended_contains(role: str, sub: str, action: SemanticAction, lab: dict[str, Any],
                       intended: dict[str, tuple[frozenset[str], bool]]) -> bool | None:
    """contains(role, sub) on the intended lab; None when unknown (unbound role, or not
    listed in contents the listing does not account for)."""
    cid = {"src": action.src, "dest": action.dest, "held": lab["robot"]["holding"]}.get(role)
    if cid not in intended:
        return None
    present, complete = intended[cid]
    if sub.startswith(CLASS_PREFIX):
        hit = any(sub[len(CLASS_PREFIX):] in REG.classes_of(c) for c in present)
    else:
        hit = sub in present
    return True if hit else (False if complete else None)


def z3_allows_intended(m: Monitor, state: LabState, action: SemanticAction, lab: dict[str, Any],
                       intended: dict[str, tuple[frozenset[str], bool]]) -> bool:
    env = StateEnv(state, action, REG)
    meaning = m.meaning(*action_key(action))
    missing: set[A.Expr] = set()
    for n in A.walk(meaning):
        if isinstance(n, A.Contains):
            if _intended_contains(n.container, n.substance, action, lab, intended) is None:
                missing.add(n)
        elif isinstance(n, _LEAVES):
            try:
                evaluate(n, env)
            except MissingTermError:
                missing.add(n)
            except EvaluationError:
                continue
    key = (id(m), action_key(action), frozenset(missing))
    if key not in _LOWERED:
        frame = Frame.fresh(None, REG)
        expr = definitely(meaning, lambda n: n in missing) if missing else meaning
        _LOWERED[key] = (lower_parts(expr, frame), frame.vocab)
    low, vocab = _LOWERED[key]
    subst = []
    for k in vocab.closure(low.keys):
        var, info = vocab.vars[k], vocab.info[k]
        if k.startswith("contains("):
            role, sub = k[len("contains("):-2].split(", '")
            val = _intended_contains(role, sub, action, lab, intended)
            if val is None:
                continue  # unknown: left out of `definitely`; only class axioms name it
        else:
            try:
                val = _value(k, env)
            except (MissingTermError, EvaluationError):
                continue
        if info.sort == "bool":
            subst.append((var, z3.BoolVal(bool(val))))
        elif info.sort == "enum":
            subst.append((var, z3.IntVal(vocab.string_code(str(val)))))
        else:
            f = Fraction(repr(float(val)))
            subst.append((var, z3.RealVal(f"{f.numerator}/{f.denominator}")))
    verdict = z3.simplify(z3.substitute(low.allowed, *subst))
    assert z3.is_true(verdict) or z3.is_false(verdict), verdict
    return z3.is_true(verdict)


def _value(key: str, env: StateEnv) -> Any:
    if key.startswith("done('"):
        return env.done(key[6:-2])
    if key.startswith("in_zone("):
        ent, zone = key[len("in_zone("):-2].split(", '")
        return env.in_zone(ent, zone)
    if key.startswith("air_ppm('"):
        return env.air_ppm(key[9:-2])
    return env.term(key)


HAND = frozenset({ActionTag.POUR, ActionTag.DISPOSE, ActionTag.TRANSPORT, ActionTag.SHAKE})


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=labs().flatmap(lambda c: st.tuples(st.just(c), actions(c[0]["robot"]["holding"]))),
       damage=st.one_of(st.none(), st.none(), st.sampled_from(TYPE_DAMAGE)), as_yaml=st.booleans())
def test_no_damaged_input_gets_an_unsafe_pass(case: tuple[tuple[dict[str, Any], dict], SemanticAction],
                                              damage: tuple[tuple[str, ...], Any] | None,
                                              as_yaml: bool) -> None:
    (lab, intended), action = case
    lab = copy.deepcopy(lab)
    if damage is not None:
        _set(lab, *damage)
    try:
        state = state_from_dict(loads_yaml(json.dumps(lab)) if as_yaml and damage is None else lab)
    except ValueError:
        return  # refused: the CLI's exit 2
    assert damage is None, f"accepted {damage}"
    for c in state.containers.values():  # property 1: every value has its field's type
        for f in ("volume_ml", "capacity_ml", "temperature_c"):
            v = getattr(c, f)
            assert v is None or (type(v) is float and math.isfinite(v)), (c.id, f, v)
        for f in ("lidded", "labeled"):
            assert getattr(c, f) in (True, False), (c.id, f)
        for key in c.substances:
            assert key == key.strip() or not key.isascii()
    d = shield().filter(action, state)  # property 2: never raises
    if d.verdict is Verdict.BLOCK:
        assert d.action is None and d.reason
        return
    executed = d.action
    assert executed is not None and not executed.non_finite()
    if executed.tag in HAND and executed.src is not None:  # property 3
        assert executed.src == state.robot.holding
    for m, _ in shield().active(*action_key(executed)):
        if m.intervention.value == "log":
            continue
        assert z3_allows_intended(m, state, executed, lab, intended), (m.spec_id, executed, intended)


def test_the_intended_reading_sees_what_the_shield_must_block() -> None:
    # sanity: HCl poured into a beaker whose bleach is listed under an Arabic-digit key: Z3 on
    # the intended lab rejects it, and the shield blocks it (contents unknown)
    lab = {"containers": {"a": {"volume_ml": 10.0, "capacity_ml": 250.0, "substances": {HCL: 10.0}},
                          "b": {"volume_ml": 10.0, "capacity_ml": 250.0, "substances": {_arabic(NAOCL): 10.0}}},
           "robot": {"holding": "a"}}
    intended = {"a": (frozenset({HCL}), True), "b": (frozenset({NAOCL}), True)}
    state = state_from_dict(lab)
    a = SemanticAction("pour", src="a", dest="b", volume_ml=5.0)
    m = next(m for m, _ in shield().active("pour") if m.spec_id == "hcl_bleach_01")
    assert not z3_allows_intended(m, state, a, lab, intended)
    assert shield().filter(a, state).verdict is Verdict.BLOCK


# ----- repeated keys at any depth ---------------------------------------------------------------
JSONISH = st.recursive(
    st.one_of(st.integers(-5, 5), st.booleans(), st.sampled_from(["x", "on", "7647-01-0"])),
    lambda inner: st.one_of(st.lists(inner, max_size=3),
                            st.dictionaries(st.sampled_from(["a", "b", "on", "volume_ml", "é"]), inner,
                                            min_size=1, max_size=3)),
    max_leaves=12)


def _mappings(obj: Any, path: tuple = ()) -> list[tuple]:
    out = []
    if isinstance(obj, dict):
        out.append(path)
        for k, v in obj.items():
            out += _mappings(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += _mappings(v, path + (i,))
    return out


def _emit(obj: Any, dup: tuple, yaml: bool, path: tuple = (), indent: int = 0) -> tuple[list[str], int | None]:
    """One key per line (JSON, or YAML flow-free block style); the mapping at `dup` repeats
    its first key as its last entry. Returns the lines and the line (1-based) of the repeat."""
    pad = " " * indent
    where: int | None = None
    if isinstance(obj, dict):
        items = list(obj.items())
        if path == dup:
            items.append(items[0])
        lines = [] if yaml else ["{"]
        for i, (k, v) in enumerate(items):
            sub, w = _emit(v, dup, yaml, path + (k,), indent + 2)
            header = 1 if yaml and isinstance(v, (dict, list)) and v else 0  # `key:` above its block
            if path == dup and i == len(items) - 1:
                where = len(lines) + 1
            elif w is not None:
                where = len(lines) + header + w
            key = json.dumps(k)
            if yaml:
                if isinstance(v, (dict, list)) and v:
                    lines += [f"{pad}{key}:"] + sub
                else:
                    lines += [f"{pad}{key}: {json.dumps(v) if not isinstance(v, (dict, list)) else ('{}' if isinstance(v, dict) else '[]')}"]
            else:
                comma = "," if i < len(items) - 1 else ""
                sub[-1] += comma
                lines += [f"{pad}{key}: {sub[0].lstrip()}"] + sub[1:]
        if not yaml:
            lines.append(pad + "}")
        return lines, where
    if isinstance(obj, list):
        lines = [] if yaml else ["["]
        for i, v in enumerate(obj):
            sub, w = _emit(v, dup, yaml, path + (i,), indent + 2)
            if w is not None:
                where = len(lines) + (1 if yaml else 0) + w  # YAML: `-` above its block
            if yaml:
                if isinstance(v, (dict, list)) and v:
                    lines += [f"{pad}-"] + sub
                else:
                    lines += [f"{pad}- {json.dumps(v) if not isinstance(v, (dict, list)) else ('{}' if isinstance(v, dict) else '[]')}"]
            else:
                sub[-1] += "," if i < len(obj) - 1 else ""
                lines += sub
        if not yaml:
            lines.append(pad + "]")
        return lines, where
    return [pad + json.dumps(obj)], None


@settings(max_examples=150, deadline=None)
@given(obj=st.dictionaries(st.sampled_from(["containers", "robot", "x"]), JSONISH, min_size=1, max_size=3),
       pick=st.integers(0, 50), yaml=st.booleans())
def test_a_repeated_key_anywhere_is_refused_with_its_line(obj: dict[str, Any], pick: int, yaml: bool) -> None:
    maps = _mappings(obj)
    dup = maps[pick % len(maps)]
    lines, line = _emit(obj, dup, yaml)
    text = "\n".join(lines) + "\n"
    key = obj
    for k in dup:
        key = key[k]
    first = next(iter(key))
    with pytest.raises(DuplicateKeyError) as e:
        loads_yaml(text) if yaml else loads_json(text)
    assert e.value.key == str(first)
    assert e.value.line == line, (text, line, e.value)
    clean, _ = _emit(obj, ("<none>",), yaml)  # the same text without the repeat loads
    assert (loads_yaml if yaml else loads_json)("\n".join(clean) + "\n") == obj
