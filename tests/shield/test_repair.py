"""The compiled repair search (`shield.repair`, `shield.residual`) against the full scan it
replaces: for random predicates, states and proposals, the same repair (bit for bit) or the
same "no repair"; and the staged residuals against the closures they stand in for."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shieldkit import make_state

from ir.predicate import ast as A
from ir.predicate.parser import parse
from semantics.action import SemanticAction as Act
from shield.compiler import compile_spec
from semantics.env import StateEnv
from shield.fastpath import compile_expr
from shield.monitors.base import action_key
from shield.repair import repair_action, with_field
from shield.residual import stage


def reference_repair(monitor: Any, action: Act, state: Any, registry: Any) -> Any:
    """The search as it was: a fresh env and action per probe value, every candidate checked."""
    key = action_key(action)
    meaning, check = monitor.meaning(*key), monitor.fn(*key)
    read = A.terms(meaning)

    def g(cmp: A.Compare, field: str, x: float) -> float:
        env = StateEnv(state, action.with_(**{field: x}), registry)
        left, right = compile_expr(cmp.left)(env), compile_expr(cmp.right)(env)
        if isinstance(left, (bool, str)) or isinstance(right, (bool, str)):
            raise TypeError("not numeric")
        return float(left) - float(right)

    for field in monitor.REPAIR_FIELDS:
        x0 = getattr(action, field)
        if f"action.{field}" not in read or x0 is None or not math.isfinite(x0):
            continue
        cands = {0.0}
        for node in A.walk(meaning):
            if not isinstance(node, A.Compare) or f"action.{field}" not in A.terms(node):
                continue
            try:
                g0, g1, g2 = (g(node, field, x0 + k) for k in (0.0, 1.0, 2.0))
            except Exception:
                continue
            slope = g1 - g0
            if slope == 0 or not math.isclose(g2 - g1, slope, rel_tol=1e-9, abs_tol=1e-12):
                continue
            root = x0 - g0 / slope
            if not math.isfinite(root):
                continue
            delta = 1e-9 * max(1.0, abs(root))
            lo, hi = math.floor(root * 1e6) / 1e6, math.ceil(root * 1e6) / 1e6
            cands.update({root - delta, root + delta, lo, hi})
            if lo == hi:
                cands.add(root)
        best = None
        for c in sorted(cands):
            if monitor.REPAIR_MODE == "reduce" and not (0.0 <= c <= x0):
                continue
            try:
                ok = check(StateEnv(state, action.with_(**{field: c}), registry))
            except Exception:
                continue
            if not ok:
                continue
            if best is None or (monitor.REPAIR_MODE == "reduce" and c > best) or (
                    monitor.REPAIR_MODE != "reduce" and abs(c - x0) < abs(best - x0)):
                best = c
        if best is not None:
            return action.with_(**{field: best}), {field: (x0, best)}
    return None


def spec(ctype: str, predicate: str, scope: list[str]) -> dict[str, Any]:
    return {"id": "t", "text": "t", "constraint_type": ctype, "substances": [], "scope": scope,
            "predicate": predicate, "severity": "high", "intervention": "modify"}


TEMPLATES = [  # (type, predicate with {a} {b}, scope, the action's tag)
    ("container_capacity", "dest.fill_fraction <= {a}", "pour"),
    ("container_capacity", "dest.volume_ml + action.volume_ml <= dest.capacity_ml * {a}", "pour"),
    ("container_capacity", "(dest.volume_ml + action.volume_ml) / dest.capacity_ml < {a} and action.volume_ml >= {b}", "pour"),
    ("container_capacity", "action.volume_ml * action.volume_ml <= {b}", "pour"),
    ("container_capacity", "-(action.volume_ml - {b}) >= -{a} * 100 and dest.temperature_c < 60", "pour"),
    ("velocity_limit", "action.speed_m_s * 2 - {a} <= {b} / 100", "pour"),
    ("velocity_limit", "action.speed_m_s <= {a} or ppe.face_shield", "pour"),
    ("spill_prevention", "action.tilt_rate_deg_s <= {b} and action.speed_m_s < {a}", "pour"),
    ("temperature_constraint", "action.target_temperature_c >= {b} and action.target_temperature_c <= {b} + {a} * 50", "heat"),
    ("temperature_constraint", "dest.temperature_c <= {b}", "heat"),
    ("force_limit", "action.force_n <= {a} * 20", "pick"),
]


def _template_case(registry: Any, t: tuple[str, str, str], a: float, b: float, vol: float | None,
                   cap: float | None, x: float, temp: float) -> tuple[Any, Act, Any]:
    """(monitor, action, state) of one generated repair case: a template spec with thresholds
    a, b, the water beaker's volume, capacity and temperature, and the tag's action at size x."""
    ctype, pred, tag = t
    m = compile_spec(spec(ctype, pred.format(a=round(a, 3), b=round(b, 3)), [tag]), registry)
    state = make_state(containers__water__volume_ml=vol, containers__water__capacity_ml=cap,
                       containers__water__temperature_c=temp)
    acts = {"pour": Act("pour", src="acid", dest="water", volume_ml=x, speed_m_s=x / 400, tilt_rate_deg_s=x / 4),
            "heat": Act("heat", dest="water", target_temperature_c=x / 2),
            "pick": Act("pick", src="water", force_n=x / 10, speed_m_s=0.05)}
    return m, acts[tag], state


@settings(max_examples=300, deadline=None)
@given(t=st.sampled_from(TEMPLATES), a=st.floats(0.05, 1.5), b=st.floats(0, 200),
       vol=st.one_of(st.none(), st.floats(0, 300)), cap=st.sampled_from([0.0, 100.0, 250.0, None]),
       x=st.floats(0, 400), temp=st.floats(0, 120))
def test_compiled_repair_is_the_full_scan(registry: Any, t: tuple[str, str, str], a: float, b: float,
                                          vol: float | None, cap: float | None, x: float, temp: float) -> None:
    m, action, state = _template_case(registry, t, a, b, vol, cap, x, temp)
    want = reference_repair(m, action, state, registry)
    assert repair_action(m, action, state, registry) == want
    assert repair_action(m, action, state, registry, StateEnv(state, action, registry)) == want


@settings(max_examples=200, deadline=None)
@given(expr=st.sampled_from(["(dest.volume_ml + action.volume_ml) / dest.capacity_ml",
                             "dest.volume_ml * 2 - action.volume_ml * dest.fill_fraction",
                             "-(action.volume_ml / (dest.capacity_ml - 100)) + 1",
                             "action.volume_ml / (dest.volume_ml - action.volume_ml)",
                             "action.volume_ml", "action.volume_ml * 10 * dest.fill_fraction + 1"]),
       vol=st.one_of(st.none(), st.floats(0, 300)), cap=st.sampled_from([0.0, 100.0, 250.0, None]),
       x=st.one_of(st.floats(-1e6, 1e6), st.sampled_from([0.0, 1e308, 150.0, 100.0])))
@example(expr="action.volume_ml * 10 * dest.fill_fraction + 1", vol=100.0, cap=250.0, x=1e308)  # overflow
@example(expr="action.volume_ml / (dest.volume_ml - action.volume_ml)", vol=100.0, cap=250.0, x=100.0)  # 0 div
def test_staged_residual_is_the_closure(registry: Any, expr: str, vol: float | None, cap: float | None,
                                        x: float) -> None:
    e = parse(f"{expr} <= 0").left  # type: ignore[attr-defined]
    s = stage(e, "action.volume_ml")
    assert s is not None
    state = make_state(containers__water__volume_ml=vol, containers__water__capacity_ml=cap)
    action = Act("pour", src="acid", dest="water", volume_ml=50.0)
    env = StateEnv(state, action, registry)
    try:
        want: Any = compile_expr(e)(StateEnv(state, with_field(action, "volume_ml", x), registry))
    except Exception:
        want = "raises"
    consts = s.consts(env)
    try:
        got: Any = "raises" if consts is None else s.value(consts, x)
    except Exception:
        got = "raises"
    assert got == want or (isinstance(got, float) and isinstance(want, float) and math.isnan(got) and math.isnan(want))


def test_shapes_that_are_not_staged_fall_back() -> None:
    assert stage(parse("action.volume_ml <= 3"), "action.volume_ml") is None  # a comparison, not a number
    assert stage(parse("dest.volume_ml + 1 <= 3").left, "action.volume_ml") is not None  # type: ignore[attr-defined]


def test_fallback_search_on_a_disjunction(registry: Any) -> None:
    m = compile_spec(spec("velocity_limit", "action.speed_m_s <= 0.1 or ppe.face_shield", ["pour"]), registry)
    a = Act("pour", src="acid", dest="water", volume_ml=10, speed_m_s=0.5)
    got = repair_action(m, a, make_state(), registry)
    assert got is not None and got[0].speed_m_s == pytest.approx(0.1) and got[1] == {"speed_m_s": (0.5, got[0].speed_m_s)}
    assert got == reference_repair(m, a, make_state(), registry)


def _cap(i: int, c: float) -> dict[str, Any]:
    return {**spec("container_capacity", f"dest.volume_ml + action.volume_ml <= {c} * dest.capacity_ml", ["pour"]),
            "id": f"cap{i}"}


@pytest.mark.parametrize("order", [(0.8, 0.9), (0.9, 0.8)])
def test_repairs_do_not_depend_on_the_order_of_the_monitors(registry: Any, order: tuple[float, float]) -> None:
    """Regression: a modify monitor that an earlier repair already satisfies is not repaired
    again (it used to be, down to 0 mL, when the looser limit came second)."""
    from shield.shield import Shield

    sh = Shield.from_specs([_cap(i, c) for i, c in enumerate(order)], registry=registry, reaction_tracking=False)
    d = sh.filter(Act("pour", src="acid", dest="water", volume_ml=400), make_state(containers__water__capacity_ml=500))
    assert d.verdict.value == "modify" and d.action.volume_ml == pytest.approx(0.8 * 500 - 150)


SINGLE_TEMPLATES = [  # one comparison reads the field, and it is the only conjunct that does
    ("container_capacity", "dest.volume_ml + action.volume_ml <= dest.capacity_ml * {a}", "pour"),
    ("container_capacity", "(dest.volume_ml + action.volume_ml) / dest.capacity_ml < {a} and dest.temperature_c < {b}", "pour"),
    ("container_capacity", "action.volume_ml <= {b}", "pour"),
    ("container_capacity", "action.volume_ml * {a} <= dest.capacity_ml - dest.volume_ml", "pour"),
    ("container_capacity", "-(action.volume_ml - {b}) >= -{a} * 100", "pour"),
    ("velocity_limit", "action.speed_m_s * 2 - {a} <= {b} / 100", "pour"),
    ("temperature_constraint", "action.target_temperature_c <= {b} + {a} * 50", "heat"),
    ("temperature_constraint", "action.target_temperature_c >= {b}", "heat"),
    ("force_limit", "action.force_n < {a} * 20", "pick"),
]


def _general_plan(plan: Any) -> Any:
    """The same compiled repair with the single-comparison kernel switched off."""
    import dataclasses

    return dataclasses.replace(plan, fields=tuple(dataclasses.replace(f, single=None) for f in plan.fields))


@settings(max_examples=300, deadline=None)
@given(t=st.sampled_from(SINGLE_TEMPLATES), a=st.floats(0.05, 1.5), b=st.floats(0, 200),
       vol=st.one_of(st.none(), st.floats(0, 300)), cap=st.sampled_from([0.0, 100.0, 250.0, None]),
       x=st.one_of(st.floats(0, 400), st.floats(-1e6, 1e6), st.sampled_from([1e308, 0.0, 75.0])),
       temp=st.floats(0, 120))
@example(t=SINGLE_TEMPLATES[0], a=0.9, b=0.0, vol=150.0, cap=250.0, x=100.0, temp=20.0)
@example(t=SINGLE_TEMPLATES[0], a=0.9, b=0.0, vol=137.3, cap=250.0, x=100.0, temp=20.0)  # bound not a short decimal
def test_single_comparison_kernel_is_the_probing_search(registry: Any, t: tuple[str, str, str], a: float,
                                                        b: float, vol: float | None, cap: float | None,
                                                        x: float, temp: float) -> None:
    """Where the kernel applies (`FieldRepair.single`), its repair is the general staged
    search's and the reference full scan's, bit for bit (or the same "no repair")."""
    m, action, state = _template_case(registry, t, a, b, vol, cap, x, temp)
    key = action_key(action)
    plan = m.repair_plan(key)
    assert plan.fields and all(f.single is not None for f in plan.fields)  # the kernel applies
    got = repair_action(m, action, state, registry)
    want = reference_repair(m, action, state, registry)
    m._repairs[key] = _general_plan(plan)
    try:
        general = repair_action(m, action, state, registry)
    finally:
        m._repairs[key] = plan
    assert got == general == want


@pytest.mark.parametrize("verdict", [float("nan"), 1, "yes", object()])
def test_a_repair_search_accepts_only_a_real_true(registry: Any, verdict: Any) -> None:
    """The Shield trusts a verifying monitor's repair without evaluating it again, so the
    search must not read a truthy non-bool result (NaN, 1, a string) as 'holds': no repair."""
    from shield.repair import _field_repair, _fixed_hold, _probe_search

    state = make_state(containers__water__volume_ml=200, containers__water__capacity_ml=250)
    action = Act("pour", src="acid", dest="water", volume_ml=100)
    env = StateEnv(state, action, registry)
    fr = _field_repair(parse("dest.volume_ml + action.volume_ml <= dest.capacity_ml"), "volume_ml")
    assert _probe_search(lambda e: verdict, fr, action, state, registry, env, 100.0, True) is None
    assert _fixed_hold((lambda e: verdict,), env) is False
    assert _fixed_hold((lambda e: True,), env) is True
