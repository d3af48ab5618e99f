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

from ir.enums import ConstraintType
from semantics.effects import TRANSFER_TAGS
from semantics.env import StateEnv
from semantics.meaning import contact, mixture_pairs
from shield.fastpath import compile_expr
from shield.monitors.base import Monitor


class MaterialCompatibilityCheck(Monitor):
    """The meaning (P and the mixture conditions) is `semantics.meaning.monitor_meaning`."""

    CONSTRAINT_TYPE = ConstraintType.CHEMICAL_INCOMPATIBILITY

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
