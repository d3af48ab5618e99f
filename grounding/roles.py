"""Container roles of a composed predicate: the substance a rule restricts to sits in the
container whose properties the rule reads.

"Keep nitric acid only in glass" reads `held.material`; its restriction is about the held
container (`contains(held, X) implies held.material == 'glass'`), not about a pouring source
(`contains(src, X)`), which would never bind while the bottle is stored. The rewrite applies
only where the body reads nothing but the held container's own attributes, and never to an
incompatibility (whose roles are the two containers of a transfer)."""

from __future__ import annotations

from dataclasses import replace

from ir.predicate import ast as A

# attributes of a container itself (what it is, how it is closed, what it holds and since when)
_INTRINSIC = frozenset({"material", "lidded", "labeled", "temperature_c", "kind", "is_waste", "vented",
                        "days_since_opened", "peroxide_ppm", "fill_fraction"})


def _held_only(e: A.Expr) -> bool:
    """The body reads at least one held-container attribute and no other state term or role."""
    names = A.terms(e)
    if any(isinstance(n, (A.Contains, A.AirPpm, A.Done)) or isinstance(n, A.InZone) and n.entity != "held"
           for n in A.walk(e)):
        return False
    zoned = any(isinstance(n, A.InZone) for n in A.walk(e))  # where the held container is kept
    return (bool(names) or zoned) and all(n.startswith("held.") and n.split(".", 1)[1] in _INTRINSIC for n in names)


def _restriction_roles(e: A.Expr) -> set[str] | None:
    """The containers of a restriction made only of `contains` atoms (and/or/not of them)."""
    if isinstance(e, A.Contains):
        return {e.container}
    if isinstance(e, (A.And, A.Or)):
        left, right = _restriction_roles(e.left), _restriction_roles(e.right)
        return None if left is None or right is None else left | right
    if isinstance(e, A.Not):
        return _restriction_roles(e.operand)
    return None


def _to_held(e: A.Expr) -> A.Expr:
    """Every `contains` of e (through and / or / not / implies) on the held container."""
    if isinstance(e, A.Contains):
        return replace(e, container="held")
    if isinstance(e, (A.And, A.Or, A.Implies)):
        return type(e)(_to_held(e.left), _to_held(e.right))
    if isinstance(e, A.Not):
        return A.Not(_to_held(e.operand))
    return e


def _ban_of_held(e: A.Expr) -> A.Expr | None:
    """`not (<held attributes> and contains(src|dest, X))` ("uncapped containers of ether are
    never carried") -> the same ban on the held container's substance; None where it is not one."""
    if not isinstance(e, A.Not) or not isinstance(e.operand, A.And):
        return None
    parts = A.conjuncts(e.operand)
    roles: set[str] = set()
    rest = []
    for p in parts:
        r = _restriction_roles(p)
        if r is None:
            rest.append(p)
        else:
            roles |= r
    if not roles or not rest or not roles <= {"src", "dest"} or not _held_only(A.conjoin(rest)):
        return None
    return A.Not(A.conjoin([p if p in rest else _to_held(p) for p in parts]))


def harmonise(e: A.Expr) -> A.Expr:
    """`contains(src|dest, X) implies <held attributes>` -> `contains(held, X) implies ...`,
    in every conjunct (nested implications and bans too)."""
    parts = A.conjuncts(e)
    if len(parts) > 1:
        return A.conjoin([harmonise(p) for p in parts])
    ban = _ban_of_held(e)
    if ban is not None:
        return ban
    if isinstance(e, A.Implies):
        right = harmonise(e.right)
        roles = {n.container for n in A.walk(e.left) if isinstance(n, A.Contains)}
        body_held = _held_only(right) or (isinstance(right, A.Implies) and _held_only(right.right))
        if roles and roles <= {"src", "dest"} and body_held:
            # other conditions ("outside the hood") stay as they are
            return A.Implies(_to_held(e.left), right)
        return A.Implies(e.left, right)
    return e
