"""Precompiled one-bound repairs: the modify path of a monitor that fails alone (`Shield`).

Built with a key's plan (`Shield.plan`), for each active monitor m that
- is a modify monitor that verifies its repairs (`Monitor.repair_verifies`),
- is decided by its own plan entries (`Shield._plan_decided`: its check is its meaning's
  closure, each of its entries is exact and read by m alone), and
- has a one-field repair plan whose field has a bound kernel (`FieldRepair.kernel`),
a `SoloRepair`: which field, which kernel, and which plan entries a repair of that field
moves. Indexed by m's entries that read the field: when every failed entry of a proposal
is a real False of such an entry of the same m, m alone is violated (no other monitor reads
a failed entry, `fused_checks` covers) and `Shield._solo_modify` repairs it with the steps
of `Shield._bound_repair`, without the attribution scan, the per-call cache keys or the
kernel's lookups, and with m's check on the repair read from m's moved entries (for a
decided monitor they are its check: `Shield._solo_modify`). The decision is the one the
general path takes; anything else goes there.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ir.enums import Intervention
from shield.fastpath import Fn
from shield.keys import ActionKey
from shield.monitors.base import Monitor
from shield.kernels import Kernel
from shield.repair import RepairPlan

Pairs = list[tuple[Monitor, Fn]]


@dataclass(frozen=True, slots=True, eq=False)
class SoloRepair:
    """The precompiled modify path of `monitor` (position `position` in `pairs`) for one key.

    `plan`: the monitor's repair plan it was built from, `kernel` its one field's kernel
    (`field`, `reduce`: its mode). `moved`: every plan entry that reads `field` (the
    monitor's own and other monitors'), evaluated on the repaired action. `pairs` and `plan`
    are the objects it was built from:
    when the shield's pairs or the monitor's repair plan have been replaced since, it does
    not apply (the general path reads the current ones)."""

    pairs: Pairs
    position: int
    monitor: Monitor
    plan: RepairPlan
    field: str
    kernel: Kernel
    reduce: bool
    moved: tuple[int, ...]
    label: tuple[str, str]
    """The monitor's (check name, constraint type), as its violation names them."""


def solo_repairs(pairs: Pairs, covers: Sequence[frozenset[int]], entry_reads: Sequence[frozenset[str]],
                 decided: Sequence[bool], key: ActionKey) -> dict[int, SoloRepair]:
    """Per plan entry: the `SoloRepair` of the one monitor whose repairable field it reads,
    where that monitor qualifies (module doc); entries without one are absent."""
    out: dict[int, SoloRepair] = {}
    for k, (m, _) in enumerate(pairs):
        if k >= len(decided) or not decided[k] or m.intervention is not Intervention.MODIFY \
                or not m.repair_verifies:
            continue
        plan = m.repair_plan(key)
        fr = plan.fields[0] if len(plan.fields) == 1 else None
        if fr is None or fr.kernel is None:
            continue
        moved = tuple(i for i, r in enumerate(entry_reads) if fr.field in r)
        q = SoloRepair(pairs, k, m, plan, fr.field, fr.kernel, plan.mode == "reduce", moved, m.label)
        for i in covers[k]:
            if fr.field in entry_reads[i]:
                out[i] = q
    return out
