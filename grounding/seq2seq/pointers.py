"""What the pointer tokens SUB_k and NUM_k of one rule text refer to.

- SUB_k: the k-th distinct substance id the registry finds in the text
  (`grounding.substances.find_substances`, order of first mention), kept only when the
  registry resolves it to itself; at most `MAX_SUBS`.
- NUM_k: the k-th number, leftmost first: numbers with a unit converted to the unit of the
  term names (`grounding.units.find_quantities`: degF -> degC, L -> mL, cm/s -> m/s, ...),
  and bare numbers not claimed by a unit, as written; at most `MAX_NUMS`. Each carries the
  comparison phrase the slot extractor reads before it (`grounding.slots.comparison`), a hint
  the decoder attends to.
"""

from __future__ import annotations

from dataclasses import dataclass

from grounding.seq2seq.vocab import MAX_NUMS, MAX_SUBS
from grounding.slots import comparison
from grounding.substances import find_substances
from grounding.units import Quantity, bare_numbers, find_quantities
from ir.registry import UnknownSubstanceError, default_registry


@dataclass(frozen=True)
class NumberSlot:
    value: float  # in the canonical unit of `quantity` (as written for quantity "bare")
    quantity: str
    op: str  # comparison phrase before it: < <= > >=
    start: int
    end: int


@dataclass(frozen=True)
class SubstanceSlot:
    id: str  # CAS or class:NAME
    spans: tuple[tuple[int, int], ...]


@dataclass(frozen=True)
class Pointers:
    substances: tuple[SubstanceSlot, ...]
    numbers: tuple[NumberSlot, ...]

    @property
    def sub_ids(self) -> tuple[str, ...]:
        return tuple(s.id for s in self.substances)

    def sub_index(self, sid: str) -> int | None:
        for k, s in enumerate(self.substances):
            if s.id == sid:
                return k
        return None

    def num_index(self, value: float) -> int | None:
        """The first NUM_k whose value equals `value` (relative tolerance 1e-6)."""
        for k, n in enumerate(self.numbers):
            if abs(n.value - value) <= 1e-6 * max(1.0, abs(value)):
                return k
        return None


def _valid_id(sid: str) -> bool:
    try:
        return default_registry().resolve_id(sid) == sid
    except UnknownSubstanceError:
        return False


def find_pointers(text: str) -> Pointers:
    """The SUB_k and NUM_k referents of `text`."""
    spans: dict[str, list[tuple[int, int]]] = {}
    for m in find_substances(text):
        if m.id in spans or _valid_id(m.id):
            spans.setdefault(m.id, []).append((m.start, m.end))
    subs = tuple(SubstanceSlot(sid, tuple(sp)) for sid, sp in list(spans.items())[:MAX_SUBS])
    nums: list[NumberSlot] = []
    quantities = find_quantities(text)
    for q in quantities:
        nums.append(NumberSlot(q.value, q.quantity, comparison(text, q), q.start, q.end))
    claimed = [(q.start, q.end) for q in quantities]
    for value, start in bare_numbers(text):
        if any(a <= start < b for a, b in claimed):
            continue
        q = Quantity(value, "bare", start, start + 1, str(value))
        nums.append(NumberSlot(value, "bare", comparison(text, q), start, start + 1))
    nums.sort(key=lambda n: n.start)
    return Pointers(subs, tuple(nums[:MAX_NUMS]))
