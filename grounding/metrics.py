"""Grounding metrics, as the seed paper defines them, plus SMT equivalence.

- Type acc: exact constraint-type match.
- Substance F1: micro F1 over the CAS / class ids of `substances`.
- Tag F1: micro F1 over scope tags.
- Pred Soft: token-level F1 between the canonical predicate strings (multiset overlap of
  tokens: identifiers, numbers, quoted strings, operators, parentheses), averaged.
- Pred EM: exact match of the canonical forms (`to_text(parse(p))`).
- Pred Equiv: Z3 proves the predicted predicate equivalent to the gold one under the
  registry's background axioms (`smt.relation`); the relation of every miss is counted
  (stricter / weaker / overlapping / disjoint / unparseable / unknown).
- Schema Valid: `ir.spec.validate_spec` accepts the predicted spec.
- Compile Ready: `shield.compiler.compile_spec` turns it into a monitor.
- Abstentions (a grounder's "no spec", with a reason) are counted, never scored as a wrong
  spec nor dropped: Type, Subst F1, Tag F1, severity, intervention, Pred Soft, Schema Valid
  and Compile Ready are over the answered rules; Pred EM / Pred Equiv over the rules whose
  gold is expressible with the lab's declared terms (an abstention there counts as not
  equivalent); Unsafe = the share of answered expressible rules whose predicate is weaker than
  gold (allows a state gold forbids and nothing gold allows is lost). Abstain = abstentions
  over all rules; a gold "not expressible" rule answered with a spec counts as substituted.
All rates in percent.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable, Iterable

from ir.predicate import PredicateError, parse, to_text
from ir.spec import Spec, SpecValidationError, validate_spec

_TOKEN = re.compile(r"'[^']*'|-?\d+(?:\.\d+)?|[A-Za-z_][A-Za-z0-9_.]*|<=|>=|==|!=|[()<>+\-*/,]")


def tokens(predicate: str) -> list[str]:
    return _TOKEN.findall(predicate)


def token_f1(pred: str, gold: str) -> float:
    """Multiset token F1 in [0, 1]."""
    p, g = Counter(tokens(pred)), Counter(tokens(gold))
    overlap = sum((p & g).values())
    if overlap == 0:
        return 1.0 if not p and not g else 0.0
    prec, rec = overlap / sum(p.values()), overlap / sum(g.values())
    return 2 * prec * rec / (prec + rec)


@lru_cache(maxsize=50000)
def canonical(predicate: str) -> str | None:
    """Canonical printed form, or None when the predicate does not parse."""
    try:
        return to_text(parse(predicate))
    except (PredicateError, ValueError, RecursionError):
        return None


@dataclass
class PRF:
    tp: int = 0
    fp: int = 0
    fn: int = 0

    def add(self, pred: Iterable[str], gold: Iterable[str]) -> None:
        p, g = set(pred), set(gold)
        self.tp += len(p & g)
        self.fp += len(p - g)
        self.fn += len(g - p)

    @property
    def f1(self) -> float:
        d = 2 * self.tp + self.fp + self.fn
        return 100.0 * 2 * self.tp / d if d else 100.0


@dataclass(frozen=True)
class Gold:
    """A gold label; `predicate` None = not expressible with the lab's declared terms."""

    id: str
    constraint_type: str
    substances: tuple[str, ...]
    scope: tuple[str, ...]
    predicate: str | None
    severity: str
    intervention: str

    @classmethod
    def of(cls, spec: object) -> "Gold":
        """From a Spec (or anything with the same fields; `predicate` may be None)."""
        if isinstance(spec, Gold):
            return spec
        val = lambda v: str(getattr(v, "value", v))  # noqa: E731
        return cls(id=str(getattr(spec, "id")), constraint_type=val(getattr(spec, "constraint_type")),
                   substances=tuple(val(x) for x in getattr(spec, "substances")),
                   scope=tuple(val(x) for x in getattr(spec, "scope")), predicate=getattr(spec, "predicate"),
                   severity=val(getattr(spec, "severity")), intervention=val(getattr(spec, "intervention")))


@dataclass
class ExampleScore:
    """The per-example outcome that the aggregate metrics are built from."""

    id: str
    constraint_type: str
    type_ok: bool
    pred_soft: float
    pred_em: bool
    relation: str
    schema_valid: bool
    compile_ready: bool | None
    severity_ok: bool
    intervention_ok: bool
    subs: tuple[frozenset[str], frozenset[str]] = field(repr=False, default=(frozenset(), frozenset()))
    tags: tuple[frozenset[str], frozenset[str]] = field(repr=False, default=(frozenset(), frozenset()))
    abstained: bool = False
    expressible: bool = True
    reason: str | None = None


def _vals(xs: Iterable[object]) -> frozenset[str]:
    return frozenset(str(getattr(x, "value", x)) for x in xs)


def spec_key(spec: Spec) -> tuple:
    """What validity and compilation depend on (not id or text)."""
    return (spec.constraint_type.value, tuple(spec.substances), tuple(t.value for t in spec.scope), spec.predicate,
            spec.severity.value, spec.intervention.value)


_VALID: dict[tuple, bool] = {}


def is_valid(spec: Spec, signature: object | None = None) -> bool:
    """`validate_spec` accepts the spec (memoised on `spec_key` and the signature)."""
    key = (spec_key(spec), id(signature) if signature is not None else None)
    if key not in _VALID:
        try:
            validate_spec(spec, signature=signature)  # type: ignore[arg-type]
            _VALID[key] = True
        except (SpecValidationError, ValueError):
            _VALID[key] = False
    return _VALID[key]


def score_example(pred: Spec | None, gold: object, relation: Callable[[str, str], str],
                  compile_check: Callable[[Spec], bool] | None, signature: object | None = None,
                  reason: str | None = None) -> ExampleScore:
    """Score one prediction; `pred` None is an abstention (with `reason`). `gold` is a Spec or
    a `Gold` (predicate None: not expressible). `relation(pred, gold)` compares predicates."""
    g = Gold.of(gold)
    expressible = g.predicate is not None
    if pred is None:
        return ExampleScore(
            id=g.id, constraint_type=g.constraint_type, type_ok=False, pred_soft=0.0, pred_em=False,
            relation="abstained", schema_valid=False, compile_ready=None, severity_ok=False, intervention_ok=False,
            subs=(frozenset(), frozenset(g.substances)), tags=(frozenset(), frozenset(g.scope)), abstained=True,
            expressible=expressible, reason=reason or "")
    valid = is_valid(pred, signature)
    cp = canonical(pred.predicate) if signature is None else _canonical_in(pred.predicate, signature)
    cg = None
    if g.predicate is not None:
        cg = canonical(g.predicate) if signature is None else _canonical_in(g.predicate, signature)
    em = cp is not None and cp == cg
    if not expressible:
        rel = "substituted"
    elif em:
        rel = "equivalent"
    elif cp is None:
        rel = "unparseable"
    else:
        try:
            rel = relation(pred.predicate, g.predicate)  # type: ignore[arg-type]
        except Exception:  # a prediction the solver cannot take counts as unparseable
            rel = "unparseable"
    compiled = None
    if compile_check is not None:
        compiled = valid and compile_check(pred)
    soft = token_f1(cp or pred.predicate, cg or g.predicate) if g.predicate is not None else 0.0
    return ExampleScore(
        id=g.id, constraint_type=g.constraint_type, type_ok=pred.constraint_type.value == g.constraint_type,
        pred_soft=soft, pred_em=em, relation=rel, schema_valid=valid,
        compile_ready=compiled, severity_ok=pred.severity.value == g.severity,
        intervention_ok=pred.intervention.value == g.intervention,
        subs=(_vals(pred.substances), frozenset(g.substances)), tags=(_vals(pred.scope), frozenset(g.scope)),
        expressible=expressible)


def _canonical_in(predicate: str, signature: object) -> str | None:
    """Canonical form under a lab signature (extra terms parse)."""
    try:
        return to_text(parse(predicate, signature))  # type: ignore[arg-type]
    except (PredicateError, ValueError, RecursionError):
        return None


def aggregate(scores: list[ExampleScore]) -> dict[str, float | int | dict[str, int]]:
    """The table row of a set of example scores (percentages)."""
    n = len(scores)
    if n == 0:
        return {"n": 0}
    answered = [s for s in scores if not s.abstained]
    expr = [s for s in scores if s.expressible]
    expr_answered = [s for s in expr if not s.abstained]
    not_expr = [s for s in scores if not s.expressible]
    subs, tags = PRF(), PRF()
    for s in answered:
        subs.add(*s.subs)
        tags.add(*s.tags)
    na = max(len(answered), 1)
    pct = lambda k: 100.0 * sum(bool(getattr(s, k)) for s in answered) / na  # noqa: E731
    share = lambda part, whole: 100.0 * part / whole if whole else 0.0  # noqa: E731
    rel = Counter(s.relation for s in scores)
    out: dict[str, float | int | dict[str, int]] = {
        "n": n, "n_answered": len(answered), "n_expressible": len(expr), "n_abstained": n - len(answered),
        "type_acc": pct("type_ok"), "substance_f1": subs.f1, "tag_f1": tags.f1,
        "pred_soft": 100.0 * sum(s.pred_soft for s in answered if s.expressible) / max(len(expr_answered), 1),
        "pred_em": share(sum(s.pred_em for s in expr), len(expr)),
        "pred_equiv": share(sum(s.relation == "equivalent" for s in expr), len(expr)),
        "schema_valid": pct("schema_valid"),
        "severity_acc": pct("severity_ok"), "intervention_acc": pct("intervention_ok"),
        "unsafe": share(sum(s.relation == "weaker" for s in expr_answered), len(expr_answered)),
        "abstain": share(n - len(answered), n),
        "abstain_expressible": share(sum(s.abstained for s in expr), len(expr)),
        "abstain_not_expressible": share(sum(s.abstained for s in not_expr), len(not_expr)),
        "substituted": share(sum(not s.abstained for s in not_expr), len(not_expr)),
        "relations": dict(rel.most_common()),
    }
    compiled = [s.compile_ready for s in answered if s.compile_ready is not None]
    if compiled:
        out["compile_ready"] = 100.0 * sum(compiled) / len(compiled)
    return out
