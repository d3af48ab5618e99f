"""Fuzz: over random states and actions, `Shield.filter` never raises and never lets through
(pass, or the repaired action of modify) an action that some active monitor's Z3 meaning
rejects on that state. Z3's verdict comes from `smt.lower` of `Monitor.meaning` (its Kleene
`definitely` where the state or action lacks a term), with every vocabulary variable replaced
by its concrete value in the state."""

from __future__ import annotations

import math
from fractions import Fraction
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

import z3
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shieldkit import ACETONE, DCM, H2SO4, HCL, NAOCL, NAOH, WATER

from ir.enums import ActionTag, Verdict
from ir.predicate import EvaluationError, MissingTermError, evaluate
from ir.predicate import ast as A
from ir.predicate.kleene import definitely
from ir.registry import default_registry
from ir.spec import load_jsonl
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
POOL = (HCL, NAOCL, WATER, ACETONE, DCM, NAOH, H2SO4, "64-17-5")
EXTRA = [
    {"id": "cap_mod", "text": "fill at most 90%", "constraint_type": "container_capacity", "substances": [],
     "scope": ["pour", "transfer"], "predicate": "dest.fill_fraction <= 0.9", "severity": "medium",
     "intervention": "modify"},
    {"id": "hot_mod", "text": "heat at most 90 C", "constraint_type": "temperature_constraint", "substances": [],
     "scope": ["heat"], "predicate": "dest.temperature_c <= 90", "severity": "high", "intervention": "modify"},
    {"id": "lid_log", "text": "transport lidded", "constraint_type": "spill_prevention", "substances": [],
     "scope": ["transport", "move"], "predicate": "held.lidded", "severity": "low", "intervention": "log"},
]


@lru_cache(maxsize=1)
def shield() -> Shield:
    specs = template_specs(45, seed=5) + list(load_jsonl(EX / "hcl_bleach.jsonl")) + EXTRA
    return Shield.from_specs(specs, registry=REG, strict=True)


_LOWERED: dict[tuple[int, tuple], tuple[Any, Any]] = {}


_LEAVES = (A.Term, A.Contains, A.InZone, A.AirPpm, A.Done)


def z3_allows(m: Monitor, state: LabState, action: SemanticAction) -> bool:
    """Z3 on the meaning's Kleene `definitely` (ir.predicate.kleene) over the atoms the state
    and action leave missing, every other variable replaced by its concrete value."""
    env = StateEnv(state, action, REG)
    meaning = m.meaning(*action_key(action))
    missing = set()
    for n in A.walk(meaning):
        if isinstance(n, _LEAVES):
            try:
                evaluate(n, env)
            except MissingTermError:
                missing.add(n)
            except EvaluationError:
                continue  # a NaN/inf reading is known (and blocks), not missing
    key = (id(m), action_key(action), frozenset(missing))
    if key not in _LOWERED:
        frame = Frame.fresh(None, REG)
        expr = definitely(meaning, lambda n: n in missing) if missing else meaning
        _LOWERED[key] = (lower_parts(expr, frame), frame.vocab)
    low, vocab = _LOWERED[key]
    subst = []
    for k in vocab.closure(low.keys):
        var, info = vocab.vars[k], vocab.info[k]
        try:
            val = _value(k, env)
        except MissingTermError:
            continue  # unknown (e.g. a class member in partly known contents): `definitely`
            # left it out of the formula; only the class axioms name it
        
        if info.sort == "bool":
            subst.append((var, z3.BoolVal(bool(val))))
        elif info.sort == "enum":
            subst.append((var, z3.IntVal(vocab.string_code(str(val)))))
        else:
            f = Fraction(repr(float(val)))  # as smt lowers literals: the shortest decimal
            subst.append((var, z3.RealVal(f"{f.numerator}/{f.denominator}")))
    verdict = z3.simplify(z3.substitute(low.allowed, *subst))
    assert z3.is_true(verdict) or z3.is_false(verdict), verdict
    return z3.is_true(verdict)


def _value(key: str, env: StateEnv) -> Any:
    if key.startswith("contains("):
        role, sub = key[len("contains("):-2].split(", '")
        return env.contains(role, sub)
    if key.startswith("done('"):
        return env.done(key[6:-2])
    if key.startswith("in_zone("):
        ent, zone = key[len("in_zone("):-2].split(", '")
        return env.in_zone(ent, zone)
    if key.startswith("air_ppm('"):
        return env.air_ppm(key[9:-2])
    return env.term(key)


NUM = st.one_of(st.sampled_from([0.0, 0.5, 2.0, 10.0, 25.0, 50.0, 64.0, 100.0, 150.0, 240.0]),
                st.floats(min_value=0, max_value=500, allow_nan=False, allow_infinity=False))
ODD = st.sampled_from([None, float("nan"), float("inf"), -1.0])


@st.composite
def cases(draw: Callable[..., Any]) -> tuple[LabState, SemanticAction]:
    def container() -> dict[str, Any]:
        return {"kind": draw(st.sampled_from(["beaker", "flask", "waste_halogenated", "waste_aqueous"])),
                "material": "glass",
                "capacity_ml": draw(st.sampled_from([100.0, 250.0, 500.0])),
                "volume_ml": draw(NUM), "temperature_c": draw(st.sampled_from([20.0, 60.0, 95.0])),
                "lidded": draw(st.booleans()), "labeled": draw(st.booleans()),
                "substances": {c: draw(st.sampled_from([0.0, 5.0, 50.0]))
                               for c in draw(st.sets(st.sampled_from(POOL), max_size=3))}}
    b = st.booleans()
    maybe = lambda s: draw(st.one_of(st.none(), s)) if draw(st.integers(0, 9)) == 0 else draw(s)  # noqa: E731
    state = state_from_dict({
        "containers": {"a": container(), "b": container(), "h": container()},
        "hotplate": {"on": draw(b), "temperature_c": 22.0, "setpoint_c": 0.0},
        "fume_hood": {"on": draw(b) or draw(b), "sash_height_m": 0.4, "face_velocity_m_s": draw(st.sampled_from([0.1, 0.5]))},
        "centrifuge": {"balanced": draw(b) or draw(b), "lid_closed": draw(b) or draw(b), "rpm": 0.0},
        "ppe": {"gloves": maybe(b), "goggles": draw(b), "lab_coat": True, "face_shield": False, "respirator": draw(b)},
        "robot": {"holding": draw(st.sampled_from([None, "h", "a"])),
                  "ee": {"x_m": 0.5, "y_m": 0.0, "z_m": draw(st.sampled_from([0.3, 1.0, 1.0, 2.5])), "speed_m_s": 0.0},
                  "gripper": {"force_n": 5.0}},
        "zones": {"ee": draw(st.sets(st.sampled_from(["bench", "hood"])))},
        "done": draw(st.sampled_from([["open_fume_hood"], ["open_fume_hood", "weigh"], []])),
        "air_ppm": {ACETONE: draw(st.sampled_from([0.0, 100.0, 900.0]))} if draw(b) else {},
    })

    def param(s: st.SearchStrategy) -> Any:
        return draw(ODD) if draw(st.integers(0, 24)) == 0 else draw(s)

    tag = draw(st.sampled_from(sorted(ActionTag, key=lambda t: t.value)))
    ids = st.sampled_from(["a", "b", "h", "a", "b", None, "ghost"])
    action = SemanticAction(
        tag, src=draw(ids), dest=draw(ids), volume_ml=param(NUM),
        speed_m_s=param(st.sampled_from([0.01, 0.1, 0.3, 0.8])),
        tilt_rate_deg_s=param(st.sampled_from([5.0, 25.0, 40.0, 90.0])),
        target_temperature_c=param(st.sampled_from([40.0, 80.0, 140.0])),
        force_n=param(st.sampled_from([5.0, 30.0, 70.0])),
        equipment=draw(st.sampled_from([None, "centrifuge", "hotplate"])) if tag.value in ("open", "close", "press") else None,
        zone=draw(st.sampled_from([None, "bench", "hot_zone"])))
    return state, action


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=cases())
def test_filter_never_passes_what_z3_rejects(case: tuple[LabState, SemanticAction]) -> None:
    state, action = case
    sh = shield()
    d = sh.filter(action, state)  # must not raise
    assert d.verdict in (Verdict.PASS, Verdict.MODIFY, Verdict.BLOCK)
    if d.verdict is Verdict.BLOCK:
        assert d.action is None and d.reason
        return
    executed = d.action
    assert executed is not None and not executed.non_finite()
    for m, _ in sh.active(*action_key(executed)):
        if m.intervention.value == "log":
            continue
        assert m.check(state, executed, REG), (m.spec_id, executed)  # Python: no raise, allowed
        assert z3_allows(m, state, executed), (m.spec_id, executed)   # and Z3 agrees


def test_the_fuzz_harness_sees_rejections() -> None:
    # sanity: a blocked pour is one that Z3 rejects for some active monitor
    sh = shield()
    st_ = state_from_dict({"containers": {"a": {"kind": "beaker", "capacity_ml": 250, "volume_ml": 50,
                                                   "substances": {HCL: 50}},
                                             "b": {"kind": "beaker", "capacity_ml": 250, "volume_ml": 50,
                                                   "substances": {NAOCL: 50}}}})
    a = SemanticAction("pour", src="a", dest="b", volume_ml=10)
    m = next(m for m, _ in sh.active("pour") if m.spec_id == "hcl_bleach_01")
    assert not z3_allows(m, st_, a) and not math.isnan(0.0)
