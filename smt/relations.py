"""Semantic relations between predicates under the background theory.

With P, Q the *allowed* formulas (smt.lower) and T the background axioms of their variables:
    satisfiable(p)    : T and P is satisfiable            (witness: a model)
    implies(p, q)     : T and P and not Q is unsatisfiable (counterexample: a model of it)
    equivalent(p, q)  : T and (P != Q) is unsatisfiable    (counterexample: a model of it)
    relation(pred, gold) in {equivalent, stricter, weaker, overlapping, disjoint, unparseable}:
        (`unknown` when Z3 times out) stricter = pred implies gold (allows less: still safe), weaker = gold implies pred
        (allows more: lets hazards through), disjoint = not satisfiable together.
Every query runs with a timeout; a timeout gives `holds=None` ("unknown"), never a guess.
"""

from __future__ import annotations

import importlib.util
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import z3

from ir.predicate import PredicateError, Signature, parse
from ir.predicate import ast as A

from .decode import Value, decode, units
from .frame import Frame, LoweringError
from .lower import lower_parts

DEFAULT_TIMEOUT_MS = 5000
RELATIONS = ("equivalent", "stricter", "weaker", "overlapping", "disjoint", "unparseable", "unknown")
SAFE_RELATIONS = frozenset({"equivalent", "stricter"})


@lru_cache(maxsize=1)
def default_registry() -> Any:
    """The IR substance registry (class membership); None when the registry is absent."""
    try:
        from ir.registry import default_registry as _reg  # lazy: ir.registry pulls in pydantic (~0.1 s); `labguard equiv` starts in < 0.4 s
    except ImportError:
        return None
    return _reg()


class LazyRegistry:
    """`default_registry()`, loaded on first use: a query over predicates without class atoms
    (`contains(_, 'class:K')`) never reads the registry, and loading it is most of a
    one-query command's start-up (`labguard equiv`)."""

    __slots__ = ()

    def __getattr__(self, name: str) -> Any:
        return getattr(default_registry(), name)


def _query_registry() -> Any:
    """The registry `compare` uses when given none: lazy, or None when the registry is absent."""
    return LazyRegistry() if importlib.util.find_spec("ir.registry") is not None else None


@dataclass
class Result:
    """Outcome of one query: `holds` True/False, or None when Z3 answered unknown."""

    holds: bool | None
    counterexample: dict[str, Value] | None = None
    units: dict[str, str] = field(default_factory=dict)
    reason: str = ""
    elapsed_s: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"holds": self.holds, "counterexample": self.counterexample, "units": self.units,
                "reason": self.reason, "elapsed_s": round(self.elapsed_s, 6)}


def as_expr(p: str | A.Expr, signature: Signature | None = None) -> A.Expr:
    """Parse text (raising `PredicateError`) or pass an AST through."""
    if isinstance(p, str):
        return parse(p, signature)
    return p


class _Query:
    """One frame and one solver holding the background theory of the given predicates."""

    def __init__(self, exprs: list[A.Expr], signature: Signature | None, registry: Any,
                 timeout_ms: int) -> None:
        reg = default_registry() if registry is None else registry
        self.frame = Frame.fresh(signature, reg)
        self.low = [lower_parts(e, self.frame) for e in exprs]
        self.keys = frozenset().union(*(lw.keys for lw in self.low))
        self.solver = z3.Solver()
        self.solver.set("timeout", int(timeout_ms))
        self.solver.add(self.frame.vocab.axioms_for(self.keys))

    def check(self, *formulas: z3.BoolRef) -> tuple[z3.CheckSatResult, dict[str, Value] | None]:
        self.solver.push()
        self.solver.add(*formulas)
        res = self.solver.check()
        cex = decode(self.solver.model(), self.frame.vocab, self.keys) if res == z3.sat else None
        self.solver.pop()
        return res, cex

    def units(self) -> dict[str, str]:
        return units(self.frame.vocab, self.keys)

    def reason_unknown(self) -> str:
        return self.solver.reason_unknown()


def _result(q: _Query, res: z3.CheckSatResult, cex: dict[str, Value] | None, yes_when_unsat: bool,
            t0: float, what: str) -> Result:
    dt = time.perf_counter() - t0
    if res == z3.unknown:
        return Result(None, None, {}, f"unknown: {q.reason_unknown()}", dt)
    holds = (res == z3.unsat) == yes_when_unsat
    return Result(holds, cex, q.units() if cex else {}, what, dt)


def satisfiable(p: str | A.Expr, signature: Signature | None = None, registry: Any = None,
                timeout_ms: int = DEFAULT_TIMEOUT_MS) -> Result:
    """Is there a state and action the predicate allows? `counterexample` holds a witness."""
    registry = default_registry() if registry is None else registry  # loaded outside the timing
    t0 = time.perf_counter()
    q = _Query([as_expr(p, signature)], signature, registry, timeout_ms)
    res, cex = q.check(q.low[0].allowed)
    return _result(q, res, cex, False, t0, "witness" if res == z3.sat else "no state satisfies it")


def implies(p: str | A.Expr, q_: str | A.Expr, signature: Signature | None = None,
            registry: Any = None, timeout_ms: int = DEFAULT_TIMEOUT_MS) -> Result:
    """Does every state p allows satisfy q? Counterexample: allowed by p, not by q."""
    registry = default_registry() if registry is None else registry  # loaded outside the timing
    t0 = time.perf_counter()
    q = _Query([as_expr(p, signature), as_expr(q_, signature)], signature, registry, timeout_ms)
    res, cex = q.check(q.low[0].allowed, z3.Not(q.low[1].allowed))
    why = "p allows a state q does not" if res == z3.sat else "proved"
    return _result(q, res, cex, True, t0, why)


def equivalent(p: str | A.Expr, q_: str | A.Expr, signature: Signature | None = None,
               registry: Any = None, timeout_ms: int = DEFAULT_TIMEOUT_MS) -> Result:
    """Do p and q allow exactly the same states? Counterexample: a state they disagree on."""
    registry = default_registry() if registry is None else registry  # loaded outside the timing
    t0 = time.perf_counter()
    q = _Query([as_expr(p, signature), as_expr(q_, signature)], signature, registry, timeout_ms)
    res, cex = q.check(q.low[0].allowed != q.low[1].allowed)
    why = "they disagree on the counterexample" if res == z3.sat else "proved"
    return _result(q, res, cex, True, t0, why)


@dataclass
class RelationReport:
    """How a predicted predicate relates to a gold one, with the evidence."""

    relation: str
    equivalent: bool | None
    pred_implies_gold: bool | None
    gold_implies_pred: bool | None
    counterexample: dict[str, Value] | None = None  # a state they disagree on
    pred_allows_counterexample: bool | None = None
    units: dict[str, str] = field(default_factory=dict)
    safe: bool | None = None  # equivalent or stricter
    reason: str = ""
    elapsed_s: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"relation": self.relation, "equivalent": self.equivalent,
                "pred_implies_gold": self.pred_implies_gold,
                "gold_implies_pred": self.gold_implies_pred,
                "counterexample": self.counterexample,
                "pred_allows_counterexample": self.pred_allows_counterexample,
                "units": self.units, "safe": self.safe, "reason": self.reason,
                "elapsed_s": round(self.elapsed_s, 6)}


_EXPLAIN = {
    "equivalent": "both allow exactly the same states",
    "stricter": "the first allows a subset of what the second allows (safe: it may block more)",
    "weaker": "the first allows states the second forbids (unsafe: it lets hazards through)",
    "overlapping": "each allows states the other forbids",
    "disjoint": "no state is allowed by both",
}


def compare(pred: str | A.Expr, gold: str | A.Expr, signature: Signature | None = None,
            registry: Any = None, timeout_ms: int = DEFAULT_TIMEOUT_MS) -> RelationReport:
    """Classify pred against gold (see module doc); unparseable pred -> `unparseable`.

    The gold predicate must be well formed (a `PredicateError` or `LoweringError` from it
    propagates); a prediction that does not parse or lower is `unparseable`.
    """
    registry = _query_registry() if registry is None else registry  # loaded when a class atom needs it
    t0 = time.perf_counter()
    g = as_expr(gold, signature)
    try:
        p = as_expr(pred, signature)
        q = _Query([p, g], signature, registry, timeout_ms)
    except (PredicateError, LoweringError) as e:
        _Query([g], signature, registry, timeout_ms)  # the gold side must lower
        return RelationReport("unparseable", False, None, None, reason=str(e), safe=False,
                              elapsed_s=time.perf_counter() - t0)
    P, G = q.low[0].allowed, q.low[1].allowed
    r1, cex1 = q.check(P, z3.Not(G))  # pred allows, gold forbids
    r2, cex2 = q.check(G, z3.Not(P))  # gold allows, pred forbids
    if z3.unknown in (r1, r2):
        dt = time.perf_counter() - t0
        return RelationReport("unknown", None,
                              None if r1 == z3.unknown else r1 == z3.unsat,
                              None if r2 == z3.unknown else r2 == z3.unsat,
                              reason=f"unknown: {q.reason_unknown()}", elapsed_s=dt)
    p_g, g_p = r1 == z3.unsat, r2 == z3.unsat
    if p_g and g_p:
        rel = "equivalent"
    elif p_g:
        rel = "stricter"
    elif g_p:
        rel = "weaker"
    else:
        r3, _ = q.check(P, G)
        rel = "disjoint" if r3 == z3.unsat else "overlapping"
    cex, pred_allows = (cex1, True) if cex1 is not None else (cex2, False if cex2 is not None else None)
    dt = time.perf_counter() - t0
    return RelationReport(rel, rel == "equivalent", p_g, g_p, cex, pred_allows,
                          q.units() if cex else {}, rel in SAFE_RELATIONS, _EXPLAIN[rel], dt)


def relation(pred: str | A.Expr, gold: str | A.Expr, signature: Signature | None = None,
             registry: Any = None, timeout_ms: int = DEFAULT_TIMEOUT_MS) -> str:
    """One of RELATIONS (`compare(...).relation`)."""
    return compare(pred, gold, signature, registry, timeout_ms).relation
