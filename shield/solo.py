"""Precompiled one-bound repairs: the modify path of a monitor that fails alone (`Shield`).

Built with a key's plan (`Shield.plan`), for each active monitor m that
- is a modify monitor that verifies its repairs (`Monitor.repair_verifies`),
- has a check that is its meaning's closure, each of its plan entries exact (`fused_checks`:
  a fused bound or a distinct conjunct, whose holding implies every conjunct folded into it),
- has a one-field repair plan whose field has a bound kernel (`FieldRepair.kernel`),
a `SoloRepair`: which field, which kernel, and which plan entries a repair of that field
moves, and the other monitors that read those entries. Indexed by m's entries that read the
field: when every failed entry of a proposal is a real False of such an entry of the same m,
only m and those readers can be violated (`fused_checks` covers); m is (decided by its
entries when it alone reads them, else its check returns a real False) and every reader
allows the action (a real True), then m alone is violated and `Shield._solo_modify` repairs
it with the steps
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
    decided: bool
    """The monitor is decided by its entries (`Shield._plan_decided`: each read by it alone)."""
    others: dict[int, tuple[int, ...]]
    """Per entry of the table: the positions of the other monitors that read it (a fused
    bound shared with them: `action.target_temperature_c <= 80` of a modify spec folded with
    `<= 150` of a block one); empty when `decided`."""


def solo_repairs(pairs: Pairs, covers: Sequence[frozenset[int]], entry_reads: Sequence[frozenset[str]],
                 exact: Sequence[bool], readers: Sequence[tuple[int, ...]], decided: Sequence[bool],
                 key: ActionKey) -> dict[int, SoloRepair]:
    """Per plan entry: the `SoloRepair` of a monitor whose repairable field it reads, where
    that monitor qualifies (module doc); entries without one are absent (an entry that two
    qualifying monitors read keeps the later one: the other is then checked as a reader)."""
    out: dict[int, SoloRepair] = {}
    for k, (m, _) in enumerate(pairs):
        cover = covers[k] if k < len(covers) else frozenset()
        plan = m.repair_plan(key) if _qualifies(m, cover, exact) else None
        fr = plan.fields[0] if plan is not None and len(plan.fields) == 1 else None
        if plan is None or fr is None or fr.kernel is None:
            continue
        table = [i for i in cover if fr.field in entry_reads[i]]
        q = _solo_of(pairs, k, plan, fr.field, fr.kernel, entry_reads, table, readers, k < len(decided) and decided[k])
        for i in table:
            out[i] = q
    return out


def _solo_of(pairs: Pairs, k: int, plan: RepairPlan, field: str, kernel: Kernel,
             entry_reads: Sequence[frozenset[str]], table: list[int], readers: Sequence[tuple[int, ...]],
             decided: bool) -> SoloRepair:
    """The `SoloRepair` of the monitor at position k, its table's entries `table`."""
    m = pairs[k][0]
    moved = tuple(i for i, r in enumerate(entry_reads) if field in r)
    others = {i: tuple(j for j in readers[i] if j != k) for i in table}
    return SoloRepair(pairs, k, m, plan, field, kernel, plan.mode == "reduce", moved, m.label, decided, others)


def _qualifies(m: Monitor, cover: frozenset[int], exact: Sequence[bool]) -> bool:
    """A modify monitor that verifies its repairs, whose check is its meaning's closure and
    whose plan entries are all exact."""
    return (m.intervention is Intervention.MODIFY and m.repair_verifies and m.reads_only_meaning()
            and bool(cover) and all(i < len(exact) and exact[i] for i in cover))
