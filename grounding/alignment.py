"""Align a reduced rule's reading with the whole rule's before comparing them.

Composed alone, a part of a rule may read the same quantity or state onto another term than
the whole did ("the solution must not exceed 60 °C during dilution" is the heating target
next to "diluted by adding the acid", a container's temperature alone), or put a substance in
another container role (`src` alone, `held` in a keeping rule). Those differences come from
the context the part lost, not from a requirement the whole dropped, so before the
entailment check (grounding/coverage.py) each atom of the part that the whole does not read is
renamed to the one atom of the whole of the same family, where there is exactly one:

- numeric terms by quantity (temperatures `*_c`, speeds `*_m_s` but the face velocity, forces
  `*_n`), other terms by their attribute (`src.lidded` ~ `held.lidded`);
- `contains(R, X)` by the substance X, `in_zone(E, Z)` by the zone Z.

A part whose family the whole does not read at all keeps its atom: that requirement is
missing from the whole, and the check must see it.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Callable, Hashable

from ir.predicate import ast as A


def _family(e: A.Expr) -> Hashable | None:
    if isinstance(e, A.Term):
        attr = e.name.split(".", 1)[-1]
        if attr.endswith("_c"):
            return "temperature"
        if attr.endswith("_m_s") and "face_velocity" not in attr:
            return "speed"
        if attr.endswith("_n"):
            return "force"
        return attr
    if isinstance(e, A.Contains):
        return ("contains", e.substance)
    if isinstance(e, A.InZone):
        return ("zone", e.zone)
    return None


def _atoms(e: A.Expr) -> set[A.Expr]:
    return {n for n in A.walk(e) if isinstance(n, (A.Term, A.Contains, A.InZone))}


def _rebuild(e: A.Expr, f: Callable[[A.Expr], A.Expr]) -> A.Expr:
    if isinstance(e, (A.Term, A.Contains, A.InZone)):
        return f(e)
    if isinstance(e, A.Not):
        return A.Not(_rebuild(e.operand, f))
    if isinstance(e, A.Neg):
        return A.Neg(_rebuild(e.operand, f))
    if isinstance(e, (A.And, A.Or, A.Implies)):
        return type(e)(_rebuild(e.left, f), _rebuild(e.right, f))
    if isinstance(e, (A.Compare, A.Arith)):
        return type(e)(e.op, _rebuild(e.left, f), _rebuild(e.right, f))
    return e


_ROLES = ("src", "dest", "held")


def _roles(e: A.Expr) -> set[str]:
    out = {n.container for n in A.walk(e) if isinstance(n, A.Contains)}
    out |= {n.name.split(".", 1)[0] for n in A.walk(e) if isinstance(n, A.Term)}
    return out & set(_ROLES)


def _rename_role(e: A.Expr, old: str, new: str) -> A.Expr:
    def f(a: A.Expr) -> A.Expr:
        if isinstance(a, A.Contains) and a.container == old:
            return A.Contains(new, a.substance)
        if isinstance(a, A.Term) and a.name.startswith(old + "."):
            return A.Term(new + a.name[len(old):])
        return a
    return _rebuild(e, f)


def align(part: A.Expr, whole: A.Expr) -> A.Expr:
    """`part` with each atom the whole lacks renamed to the whole's single atom of its family;
    first, a container role only the part uses becomes the one role only the whole uses (a
    keeping rule's `held` against `dest` is a mixing rule's `src` against `dest`)."""
    mine, theirs = _roles(part), _roles(whole)
    if len(mine - theirs) == 1 and len(theirs - mine) == 1:
        part = _rename_role(part, next(iter(mine - theirs)), next(iter(theirs - mine)))
    have = _atoms(whole)
    by_family: dict[Hashable, set[A.Expr]] = defaultdict(set)
    for a in have:
        fam = _family(a)
        if fam is not None:
            by_family[fam].add(a)

    def rename(a: A.Expr) -> A.Expr:
        if a in have:
            return a
        same = by_family.get(_family(a), set())
        return next(iter(same)) if len(same) == 1 else a
    return _rebuild(part, rename)
