"""Hypothesis strategies for well-typed predicate ASTs (for property tests; needs hypothesis).

`predicates(signature)` draws boolean predicates over the signature's terms, built only
with canonical constructors (`ast.neg`), so `parse(to_text(p)) == p` must hold for all of them.
"""

from __future__ import annotations

from hypothesis import strategies as st

from ir.predicate import ast as A
from ir.predicate.signature import CONTAINER_ROLES, ZONE_ENTITIES, Signature, TermKind

SAMPLE_CAS = ("7647-01-0", "7681-52-9", "7732-18-5", "67-64-1", "64-17-5", "1310-73-2", "7664-93-9")
SAMPLE_CLASSES = ("class:acid", "class:base", "class:oxidizer", "class:flammable")
SAMPLE_STEPS = ("open_fume_hood", "don_gloves", "label_waste", "step_1")
SAMPLE_ZONES = ("bench", "fume_hood", "hotplate_area", "storage")

numbers = st.one_of(
    st.integers(min_value=-1000, max_value=1000).map(float),
    st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False, width=32).map(float),
).map(A.Num)


def _names(sig: Signature, kind: TermKind) -> list[str]:
    return [n for n in sig.names() if sig.decls[n].kind is kind]


def numeric_exprs(sig: Signature, substances: tuple[str, ...] = SAMPLE_CAS) -> st.SearchStrategy[A.Expr]:
    leaves = st.one_of(numbers, st.sampled_from(_names(sig, TermKind.NUMBER)).map(A.Term),
                       st.sampled_from(substances).map(A.AirPpm))
    return st.recursive(
        leaves,
        lambda inner: st.one_of(
            inner.map(A.neg),
            st.builds(A.Arith, st.sampled_from(A.ARITH_OPS), inner, inner),
        ),
        max_leaves=4,
    )


def _enum_compare(sig: Signature) -> st.SearchStrategy[A.Expr]:
    enums = [(n, values) for n in _names(sig, TermKind.ENUM) if (values := sig.decls[n].values)]
    return st.sampled_from(enums).flatmap(
        lambda d: st.builds(A.Compare, st.sampled_from(("==", "!=")), st.just(A.Term(d[0])),
                            st.sampled_from(d[1]).map(A.Str)))


def atoms(sig: Signature, substances: tuple[str, ...] = SAMPLE_CAS + SAMPLE_CLASSES) -> st.SearchStrategy[A.Expr]:
    nums = numeric_exprs(sig, tuple(s for s in substances if not s.startswith("class:")) or SAMPLE_CAS)
    return st.one_of(
        st.builds(A.Compare, st.sampled_from(A.COMPARE_OPS), nums, nums),
        st.sampled_from(_names(sig, TermKind.BOOL)).map(A.Term),
        st.builds(A.Contains, st.sampled_from(CONTAINER_ROLES), st.sampled_from(substances)),
        st.sampled_from(SAMPLE_STEPS).map(A.Done),
        st.builds(A.InZone, st.sampled_from(ZONE_ENTITIES), st.sampled_from(SAMPLE_ZONES)),
        _enum_compare(sig),
        st.booleans().map(A.BoolLit),
    )


def predicates(sig: Signature | None = None, max_leaves: int = 6) -> st.SearchStrategy[A.Expr]:
    """Well-typed boolean predicate ASTs."""
    sig = sig or Signature.core()
    return st.recursive(
        atoms(sig),
        lambda inner: st.one_of(
            inner.map(A.Not),
            st.builds(A.And, inner, inner),
            st.builds(A.Or, inner, inner),
            st.builds(A.Implies, inner, inner),
        ),
        max_leaves=max_leaves,
    )
