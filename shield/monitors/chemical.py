"""chemical_incompatibility: substances that must not meet.

The spec's predicate P is checked as written (pre-state). For the mixing tags (pour,
transfer, mix, dispose) the monitor adds the mixture condition on the *resulting* contents of
dest, for every pair {a, b} of the spec's substances (CAS or class ids):

    not ((contains(src, a) and contains(dest, b)) or (contains(src, b) and contains(dest, a)))

i.e. the action must not bring a and b into contact, whichever container holds which (the
paper's P names one direction only; pouring HCl into bleach and bleach into HCl both make
chlorine). No repair: a violation blocks.
"""

from __future__ import annotations

from itertools import combinations

from ir.enums import ActionTag, ConstraintType
from ir.predicate import ast as A
from semantics.effects import TRANSFER_TAGS
from semantics.env import StateEnv
from shield.fastpath import compile_expr
from shield.monitors.base import Monitor

MAX_PAIR_SUBSTANCES = 12


def contact(a: str, b: str) -> A.Expr:
    """The action brings a and b together (one in src, the other in dest)."""
    return A.Or(A.And(A.Contains("src", a), A.Contains("dest", b)),
                A.And(A.Contains("src", b), A.Contains("dest", a)))


def mixture_pairs(substances: tuple[str, ...]) -> list[tuple[str, str]]:
    subs = list(dict.fromkeys(substances))[:MAX_PAIR_SUBSTANCES]
    return list(combinations(subs, 2))


def _one_direction_pair(e: A.Expr) -> frozenset[str] | None:
    """{a, b} when e is `not (contains(R1, a) and contains(R2, b))` with {R1, R2} = {src, dest}."""
    if (isinstance(e, A.Not) and isinstance(e.operand, A.And)
            and isinstance(e.operand.left, A.Contains) and isinstance(e.operand.right, A.Contains)
            and {e.operand.left.container, e.operand.right.container} == {"src", "dest"}):
        return frozenset({e.operand.left.substance, e.operand.right.substance})
    return None


class MaterialCompatibilityCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.CHEMICAL_INCOMPATIBILITY
    POST_STATE = False
    REPAIR_FIELDS = ()

    def extra_conditions(self, tag: ActionTag) -> list[A.Expr]:
        if tag not in TRANSFER_TAGS:
            return []
        return [A.Not(contact(a, b)) for a, b in mixture_pairs(self.substances)]

    def meaning(self, tag: ActionTag | str, equipment: str | None = None,
                zone: str | None = None) -> A.Expr:
        """P and the mixture conditions; for the mixing tags a P of the paper's one-direction
        form `not (contains(dest, a) and contains(src, b))` is left out, since the mixture
        condition of {a, b} implies it and reads the same atoms (so nothing changes, not
        even which missing term blocks)."""
        tag = ActionTag(tag)
        if tag in TRANSFER_TAGS and _one_direction_pair(self.expr) in {
                frozenset(p) for p in mixture_pairs(self.substances)}:
            return A.conjoin(self.extra_conditions(tag))
        return super().meaning(tag, equipment, zone)

    def explain(self, env: StateEnv) -> str | None:
        """Name the pair the action brings together, with the registry's reason if any."""
        if env.action.tag not in TRANSFER_TAGS:
            return None
        contacts = self.__dict__.get("_contacts")
        if contacts is None:  # compiled on the first violation
            contacts = self._contacts = [(a, b, compile_expr(contact(a, b)))
                                         for a, b in mixture_pairs(self.substances)]
        for a, b, touch in contacts:
            try:
                hit = touch(env)
            except Exception:
                continue
            if hit:
                names = self.params.get("substances", {})
                why = ""
                try:
                    inc = env.registry.incompatibility(a, b) if env.registry is not None else None
                    if inc is not None:
                        why = f" ({', '.join(sorted(inc.hazards))}: {inc.reason})"
                except Exception:
                    pass
                return (f"{self.spec_id}: the {env.action.tag.value} brings {names.get(a, a)} and "
                        f"{names.get(b, b)} together{why}")
        return None
