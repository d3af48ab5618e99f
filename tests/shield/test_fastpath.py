"""Precompiled closures have exactly `ir.predicate.evaluate`'s meaning: the same value, or the
same kind of error (missing term / evaluation error), on random predicates and states."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_effects import CAS, DY, cases

from ir.predicate import ast as A
from ir.predicate import evaluate
from ir.predicate.errors import EvaluationError, MissingTermError
from semantics.action import SemanticAction
from semantics.env import StateEnv
from shield.fastpath import compile_expr
from semantics.state import LabState

NUM_TERMS = ("dest.volume_ml", "src.volume_ml", "dest.fill_fraction", "dest.capacity_ml",
             "action.volume_ml", "action.force_n", "hotplate.setpoint_c", "ee.speed_m_s",
             "held.volume_ml")


def _num() -> st.SearchStrategy[A.Expr]:
    leaf = st.one_of(DY.map(A.Num), st.sampled_from(NUM_TERMS).map(A.Term),
                     st.sampled_from(CAS[:2]).map(A.AirPpm))
    return st.recursive(leaf, lambda inner: st.one_of(
        st.builds(A.Arith, st.sampled_from(["+", "-", "*", "/"]), inner, inner), inner.map(A.neg)),
        max_leaves=4)


def _bool() -> st.SearchStrategy[A.Expr]:
    leaf = st.one_of(
        st.builds(A.Compare, st.sampled_from(["<", "<=", ">", ">=", "==", "!="]), _num(), _num()),
        st.sampled_from(["hotplate.on", "dest.lidded", "ppe.gloves"]).map(A.Term),
        st.builds(A.Contains, st.sampled_from(["src", "dest", "held"]),
                  st.sampled_from(CAS + ("class:acid", "class:oxidizer"))),
        st.builds(lambda r, a, b: A.And(A.Contains(r, a), A.Contains("dest", b)),
                  st.sampled_from(["src", "dest"]), st.sampled_from(CAS), st.sampled_from(CAS)),
        st.builds(lambda op, v: A.Compare(op, A.Term("dest.kind"), A.Str(v)),
                  st.sampled_from(["==", "!="]), st.sampled_from(["beaker", "flask"])),
        st.sampled_from(["s1", "s2"]).map(A.Done), st.booleans().map(A.BoolLit),
        st.builds(A.InZone, st.sampled_from(["ee", "dest"]), st.sampled_from(["bench", "hood"])))
    return st.recursive(leaf, lambda inner: st.one_of(
        inner.map(A.Not), st.builds(A.And, inner, inner), st.builds(A.Or, inner, inner),
        st.builds(A.Implies, inner, inner)), max_leaves=5)


def _run(f: Any) -> Any:
    try:
        return f()
    except (MissingTermError, EvaluationError) as e:
        return type(e).__name__


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=_bool(), case=cases())
def test_closures_mean_what_evaluate_means(p: A.Expr, case: tuple[LabState, SemanticAction],
                                           registry: Any) -> None:
    state, action = case
    fn = compile_expr(p)
    want = _run(lambda: evaluate(p, StateEnv(state, action, registry)))
    got = _run(lambda: fn(StateEnv(state, action, registry)))
    assert got == want


class _CountingEnv:
    """An env whose every air reading is missing; counts the reads."""

    def __init__(self) -> None:
        self.reads = 0

    def air_ppm(self, cas: str) -> float:
        self.reads += 1
        raise MissingTermError(f"air_ppm('{cas}')")


def test_a_missing_term_deep_in_a_connective_chain_is_read_once_per_leaf() -> None:
    """Kleene evaluation with a missing term stays linear in the predicate's size: each leaf is
    evaluated once (re-evaluating both sides at every level is exponential in the depth)."""
    depth = 12
    leaf = A.Compare("<=", A.AirPpm("67-64-1"), A.Num(50.0))
    for node in (A.And, A.Or, A.Implies):
        e: A.Expr = leaf
        for _ in range(depth):
            e = node(leaf, e)
        env = _CountingEnv()
        with pytest.raises(MissingTermError):
            compile_expr(e)(env)
        assert env.reads == depth + 1, (node.__name__, env.reads)
