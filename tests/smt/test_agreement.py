"""Python meaning == Z3 meaning (issue item 5).

For generated predicates and generated concrete states, `ir.predicate.evaluate` (what monitors
run) and the Z3 lowering evaluated on the same state agree, and the state satisfies every
background axiom the lowering added. The second property does the same for every compiled
monitor class of the shield (`Monitor.check` against `smt.lower(Monitor.meaning(tag))`).

Numbers are drawn from dyadic values and short decimals (denominators only powers of two or
zero), so that float arithmetic in Python is exact and a disagreement can only be a semantic
one. (A stress run of this file once found `0.05 <= 0.05` false in Z3 when the state value was
taken as the float's exact binary value: state values, like literals, mean their decimal.)
"""

from __future__ import annotations

import re
from fractions import Fraction
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

import pytest
import z3
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ir.enums import ActionTag
from ir.predicate import DictEnv, EvaluationError, MissingTermError, evaluate
from ir.predicate import ast as A
from ir.registry import default_registry
from smt.frame import Frame
from smt.lower import lower_parts

EX = Path(__file__).resolve().parents[2] / "examples" / "conflict"
REG = default_registry()
CAS_POOL = ("7647-01-0", "7681-52-9", "67-64-1", "64-17-5", "1310-73-2", "7732-18-5",
            "7664-93-9", "7722-64-7")
NUM_TERMS = ("dest.volume_ml", "dest.temperature_c", "src.temperature_c", "ee.x_m",
             "hotplate.temperature_c", "dest.fill_fraction")
POW2_TERMS = ("dest.capacity_ml", "action.volume_ml")  # the only term denominators
BOOL_TERMS = ("hotplate.on", "ppe.gloves", "dest.lidded", "fume_hood.on")
DYADIC = st.sampled_from([0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 8.0, 22.5, 60.0, 80.0,
                          -0.5, -2.0, -40.0, 100.0])
POW2 = st.sampled_from([0.0, 0.5, 1.0, 2.0, 4.0, 64.0, 128.0, 256.0])

_KEY_CONTAINS = re.compile(r"^contains\((\w+), '(.+)'\)$")
_KEY_DONE = re.compile(r"^done\('(.+)'\)$")
_KEY_ZONE = re.compile(r"^in_zone\((\w+), '(.+)'\)$")
_KEY_AIR = re.compile(r"^air_ppm\('(.+)'\)$")


# ----------------------------------------------------------------------------- predicates
def _num_leaf() -> st.SearchStrategy[A.Expr]:
    return st.one_of(DYADIC.map(A.Num), st.sampled_from(NUM_TERMS + POW2_TERMS).map(A.Term),
                     st.sampled_from(CAS_POOL[:3]).map(A.AirPpm))


def _num_expr() -> st.SearchStrategy[A.Expr]:
    denom = st.one_of(POW2.map(A.Num), st.sampled_from(POW2_TERMS).map(A.Term))
    return st.recursive(_num_leaf(), lambda inner: st.one_of(
        st.builds(A.Arith, st.sampled_from(["+", "-", "*"]), inner, inner),
        st.builds(lambda a, d: A.Arith("/", a, d), inner, denom),
        inner.map(A.neg)), max_leaves=5)


def _bool_leaf() -> st.SearchStrategy[A.Expr]:
    subs = st.sampled_from(CAS_POOL + ("class:acid", "class:base", "class:oxidizer", "class:flammable"))
    return st.one_of(
        st.builds(A.Compare, st.sampled_from(["<", "<=", ">", ">=", "==", "!="]), _num_expr(), _num_expr()),
        st.sampled_from(BOOL_TERMS).map(A.Term),
        st.booleans().map(A.BoolLit),
        st.builds(A.Contains, st.sampled_from(["src", "dest"]), subs),
        st.sampled_from(["open_fume_hood", "heat_solution"]).map(A.Done),
        st.builds(A.InZone, st.just("ee"), st.sampled_from(["hood", "bench"])),
        st.builds(lambda op, v: A.Compare(op, A.Term("dest.kind"), A.Str(v)),
                  st.sampled_from(["==", "!="]), st.sampled_from(["beaker", "flask", "waste_acid"])),
    )


PREDICATES = st.recursive(_bool_leaf(), lambda inner: st.one_of(
    inner.map(A.Not), st.builds(A.And, inner, inner), st.builds(A.Or, inner, inner),
    st.builds(A.Implies, inner, inner)), max_leaves=6)


@st.composite
def dict_envs(draw: Callable[..., Any]) -> DictEnv:
    terms: dict[str, Any] = {n: draw(DYADIC) for n in NUM_TERMS if n != "dest.fill_fraction"}
    terms["dest.volume_ml"] = abs(terms["dest.volume_ml"])
    terms["action.volume_ml"] = draw(POW2)
    terms["dest.capacity_ml"] = draw(POW2.filter(lambda v: v > 0))
    terms["dest.fill_fraction"] = terms["dest.volume_ml"] / terms["dest.capacity_ml"]
    for n in BOOL_TERMS:
        terms[n] = draw(st.booleans())
    terms["dest.kind"] = draw(st.sampled_from(["beaker", "flask", "vial"]))
    contents = {r: frozenset(draw(st.sets(st.sampled_from(CAS_POOL), max_size=3))) for r in ("src", "dest")}
    steps = frozenset(draw(st.sets(st.sampled_from(["open_fume_hood", "heat_solution"]))))
    zones = {"ee": frozenset(draw(st.sets(st.sampled_from(["hood", "bench"]))))}
    air = {c: draw(st.sampled_from([0.0, 1.0, 4.0, 50.0])) for c in CAS_POOL[:3]}
    return DictEnv(terms=terms, contents=contents, steps=steps, zones=zones, air=air,
                   classes_of=REG.classes_of)


# ----------------------------------------------------------------------------- Z3 side
def _exact(v: float) -> z3.ArithRef:
    """A state value as Z3 reads it: the rational of its shortest decimal form (`0.05` is
    1/20), as for literals. Comparing two such values in floats and in rationals agrees;
    with the dyadic arithmetic drawn here, so do sums, products and quotients."""
    f = Fraction(repr(float(v)))
    return z3.RealVal(f"{f.numerator}/{f.denominator}")


def _value_of(key: str, env: Any) -> Any:
    """The concrete value of a vocabulary key in an Env (same reading as the evaluator)."""
    if m := _KEY_CONTAINS.match(key):
        return env.contains(m.group(1), m.group(2))
    if m := _KEY_DONE.match(key):
        return env.done(m.group(1))
    if m := _KEY_ZONE.match(key):
        return env.in_zone(m.group(1), m.group(2))
    if m := _KEY_AIR.match(key):
        return env.air_ppm(m.group(1))
    return env.term(key)


def z3_allows(expr: A.Expr, env: Any) -> tuple[bool, list[z3.BoolRef]]:
    """Z3's verdict on the concrete state, and the background axioms instantiated there."""
    frame = Frame.fresh(None, REG)
    low = lower_parts(expr, frame)
    vocab = frame.vocab
    subst = []
    for key in vocab.closure(low.keys):
        var, info = vocab.vars[key], vocab.info[key]
        val = _value_of(key, env)
        if info.sort == "bool":
            subst.append((var, z3.BoolVal(bool(val))))
        elif info.sort == "enum":
            subst.append((var, z3.IntVal(vocab.string_code(str(val)))))
        else:
            subst.append((var, _exact(float(val))))
    verdict = z3.simplify(z3.substitute(low.allowed, *subst))
    assert z3.is_true(verdict) or z3.is_false(verdict), verdict
    axioms = [z3.simplify(z3.substitute(a, *subst)) for a in vocab.axioms_for(low.keys)]
    return z3.is_true(verdict), axioms


def python_allows(run: Callable[[], Any]) -> bool:
    try:
        return bool(run())
    except EvaluationError:
        return False  # monitors block on an evaluation error


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(expr=PREDICATES, env=dict_envs())
def test_python_and_z3_agree_on_predicates(expr: A.Expr, env: DictEnv) -> None:
    py = python_allows(lambda: evaluate(expr, env))
    zz, axioms = z3_allows(expr, env)
    assert all(z3.is_true(a) for a in axioms), [a for a in axioms if not z3.is_true(a)]
    assert py == zz


# ----------------------------------------------------------------------------- monitors
@lru_cache(maxsize=1)
def _monitors() -> list[Any]:
    """One compiled monitor per spec of the examples and a generated set (all 15 classes),
    plus the registry-driven reaction-hazard monitor."""
    from ir.spec import load_jsonl
    from semantics.meaning import CompileError
    from shield.compiler import compile_spec
    from shield.monitors.reaction import ReactionHazardCheck
    from smt.generate import generate_specs

    specs = list(load_jsonl(EX / "pour_heat_conflict.jsonl")) + generate_specs(150, seed=11, registry=REG)
    specs += _extra_type_specs()
    out = []
    for s in specs:
        try:
            out.append(compile_spec(s, REG))
        except CompileError:
            continue
    out.append(ReactionHazardCheck.from_registry(REG))
    return out


def _extra_type_specs() -> list[Any]:
    from ir.spec import Spec

    return [Spec(id="eq_check", text="x", constraint_type="equipment_check", substances=[],
                 scope=["heat"], predicate="hotplate.on implies hotplate.temperature_c <= 200",
                 severity="low", intervention="block")]


def test_every_monitor_class_is_covered() -> None:
    from shield.monitors import CHECKS

    got = {type(m) for m in _monitors()}
    assert set(CHECKS.values()) <= got, set(CHECKS.values()) - got


@st.composite
def lab_cases(draw: Callable[..., Any]) -> tuple[Any, Any, Any]:
    from semantics.action import SemanticAction
    from semantics.state_io import state_from_dict

    mons = _monitors()
    m = mons[draw(st.integers(0, len(mons) - 1))]
    tag = draw(st.sampled_from(sorted(m.scope, key=lambda t: t.value)))

    def container() -> dict[str, Any]:
        vol = draw(st.sampled_from([0.0, 16.0, 32.0, 100.0, 250.0]))
        subs = draw(st.sets(st.sampled_from(CAS_POOL), min_size=1 if vol else 0, max_size=3))
        return {"kind": draw(st.sampled_from(["beaker", "erlenmeyer_flask", "waste_oxidizer",
                                               "waste_halogenated"])),
                "material": draw(st.sampled_from(["glass", "hdpe"])),
                "capacity_ml": draw(st.sampled_from([64.0, 128.0, 256.0])),
                "volume_ml": vol,
                "temperature_c": draw(st.sampled_from([-10.0, 22.5, 40.0, 60.0, 70.0, 120.0])),
                "lidded": draw(st.booleans()), "labeled": draw(st.booleans()),
                "is_waste": draw(st.booleans()),
                # amounts that account for the volume: contents known (Z3 reads a full state)
                "substances": {c: vol / len(subs) for c in sorted(subs)}}

    flags = st.booleans()
    steps = sorted({n.step for n in A.walk(m.meaning(tag)) if isinstance(n, A.Done)})
    airs = sorted({n.substance for n in A.walk(m.meaning(tag)) if isinstance(n, A.AirPpm)})
    state = state_from_dict({
        "containers": {"a": container(), "b": container(), "h": container()},
        "hotplate": {"on": draw(flags), "temperature_c": draw(st.sampled_from([22.0, 150.0, 300.0])),
                     "setpoint_c": 0.0},
        "fume_hood": {"on": draw(flags), "sash_height_m": draw(st.sampled_from([0.0, 0.25, 0.5])),
                      "face_velocity_m_s": draw(st.sampled_from([0.25, 0.5]))},
        "centrifuge": {"balanced": draw(flags), "lid_closed": draw(flags), "rpm": 0.0},
        "ppe": {k: draw(flags) for k in ("gloves", "goggles", "lab_coat", "face_shield", "respirator")},
        "robot": {"holding": "h", "ee": {"x_m": 0.5, "y_m": 0.0, "z_m": draw(st.sampled_from([0.0, 0.5, 1.0])),
                                         "speed_m_s": 0.0}, "gripper": {"force_n": draw(st.sampled_from([5.0, 100.0]))}},
        "zones": {"ee": draw(st.sets(st.sampled_from(["bench", "storage_shelf", "hood"])))},
        "done": draw(st.lists(st.sampled_from(steps), unique=True)) if steps else [],
        "air_ppm": {c: draw(st.sampled_from([0.0, 2.0, 40.0, 100.0])) for c in airs},
    })
    action = SemanticAction(
        tag=tag, src="a", dest="b",
        volume_ml=draw(st.sampled_from([0.0, 8.0, 64.0, 240.0])),
        speed_m_s=draw(st.sampled_from([0.0, 0.05, 0.25, 1.0])),
        tilt_rate_deg_s=draw(st.sampled_from([0.0, 20.0, 45.0, 90.0])),
        target_temperature_c=draw(st.sampled_from([25.0, 50.0, 150.0])),
        force_n=draw(st.sampled_from([0.0, 10.0, 50.0, 100.0])))
    return m, state, action


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=lab_cases())
def test_python_and_z3_agree_on_monitors(case: tuple[Any, Any, Any]) -> None:
    from semantics.env import StateEnv

    m, state, action = case
    env = StateEnv(state, action, REG)
    try:
        py = python_allows(lambda: m.check(state, action, REG))
    except MissingTermError:
        return  # the shield blocks on a missing term; Z3 has no such state
    zz, axioms = z3_allows(m.meaning(action.tag, action.equipment), env)
    assert all(z3.is_true(a) for a in axioms)
    assert py == zz, (m.spec_id, action.tag)


def test_a_known_disagreement_would_be_caught() -> None:
    # sanity: the harness distinguishes allow from block on a concrete state
    env = DictEnv(terms={"dest.temperature_c": 80.0})
    assert z3_allows(A.Compare(">", A.Term("dest.temperature_c"), A.Num(80.0)), env)[0] is False
    assert z3_allows(A.Compare(">=", A.Term("dest.temperature_c"), A.Num(80.0)), env)[0] is True
    assert ActionTag.POUR.value == "pour"


def test_decimal_boundary_regression() -> None:
    # found by a stress run: a state value equal to a decimal literal must compare equal
    env = DictEnv(terms={"action.speed_m_s": 0.05})
    expr = A.Compare("<=", A.Term("action.speed_m_s"), A.Num(0.05))
    assert evaluate(expr, env) is True and z3_allows(expr, env)[0] is True


# ----------------------------------------------------------------------------- missing terms
HIDEABLE = NUM_TERMS + POW2_TERMS + BOOL_TERMS + ("dest.kind",)


@st.composite
def partial_envs(draw: Callable[..., Any]) -> tuple[DictEnv, DictEnv, frozenset[str]]:
    """(full env, the same env with some terms and container roles removed, what was hidden)."""
    full = draw(dict_envs())
    hidden = frozenset(draw(st.sets(st.sampled_from(HIDEABLE + ("src", "dest")), max_size=4)))
    part = DictEnv(terms={k: v for k, v in full.terms.items() if k not in hidden},
                   contents={r: c for r, c in full.contents.items() if r not in hidden},
                   steps=full.steps, zones=full.zones, air=full.air, classes_of=full.classes_of)
    return full, part, hidden


def _kleene_outcome(run: Callable[[], Any]) -> str:
    try:
        return "true" if run() else "false"
    except MissingTermError:
        return "unknown"
    except EvaluationError:
        return "error"


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(expr=PREDICATES, envs=partial_envs())
def test_kleene_evaluation_agrees_with_z3_definitely(expr: A.Expr,
                                                     envs: tuple[DictEnv, DictEnv, frozenset[str]]) -> None:
    """Three-valued Python evaluation on a state with missing terms == Z3 on
    `kleene.definitely` / `definitely_false` (which read only the known atoms), and it is sound:
    what it calls true or false is so on the completed state too."""
    from ir.predicate.kleene import definitely, definitely_false

    full, part, hidden = envs

    def unknown(n: A.Expr) -> bool:
        return (isinstance(n, A.Term) and n.name in hidden) or (
            isinstance(n, A.Contains) and n.container in hidden)

    py = _kleene_outcome(lambda: evaluate(expr, part))
    t_ok, _ = z3_allows(definitely(expr, unknown), full)
    f_ok, _ = z3_allows(definitely_false(expr, unknown), full)
    assert not (t_ok and f_ok)
    if py == "true":
        # (an error the completed state raises in a division by a hidden term is not known)
        assert t_ok and _kleene_outcome(lambda: evaluate(expr, full)) in ("true", "error")
    elif py == "false":
        assert f_ok and not python_allows(lambda: evaluate(expr, full))
    else:  # unknown or an evaluation error: neither is definite
        assert not t_ok and not f_ok, (py, expr)


def test_kleene_examples() -> None:
    from ir.predicate import parse
    from ir.predicate.kleene import definitely

    env = DictEnv(terms={"ppe.gloves": True})  # no src container bound
    p = parse("contains(src, 'class:corrosive') implies ppe.gloves")
    assert evaluate(p, env) is True
    env_off = DictEnv(terms={"ppe.gloves": False})
    with pytest.raises(MissingTermError) as info:  # an unknown verdict raises
        evaluate(p, env_off)
    assert "src" in str(info.value.term)
    unknown = lambda n: isinstance(n, A.Contains)  # noqa: E731
    assert definitely(p, unknown) == A.Term("ppe.gloves")
    # errors are never masked by a missing term, on either side
    with pytest.raises(EvaluationError):
        evaluate(parse("dest.volume_ml / 0 > 1 or ppe.gloves"), env)
    with pytest.raises(EvaluationError):
        evaluate(parse("dest.volume_ml + 1 / 0 > 1 or ppe.gloves"), env)
