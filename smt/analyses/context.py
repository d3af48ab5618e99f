"""The state the analyses share: the items, the report they fill, what earlier analyses found
(vacuous members, implying sets), and the guarded solver every query goes through."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Sequence

import z3

from ir.enums import ActionTag

from ..frame import Frame
from ..groups import GuardedSolver
from ..vocab import Vocabulary
from .findings import VerifyReport
from .items import MonitorItem

TAGS: tuple[str, ...] = tuple(t.value for t in ActionTag)
"""Every action tag, in the enum's order (the order findings are reported in)."""


@dataclass
class VerifyContext:
    """One verification run. `implied[i][tag]`: the members implying item i on `tag`
    (None: implied, but the minimal set was not found)."""

    items: list[MonitorItem]
    frame: Frame
    timeout_ms: int
    report: VerifyReport
    vacuous: set[int] = field(default_factory=set)
    implied: dict[int, dict[str, list[int] | None]] = field(default_factory=dict)

    @property
    def vocab(self) -> Vocabulary:
        return self.frame.vocab

    def solver(self, idx: Sequence[int], tag: str | None = None) -> GuardedSolver:
        """A guarded solver over items `idx` (their predicates, or their meanings on `tag`);
        member j of the solver is item idx[j]."""
        lows = [self.items[i].low if tag is None else self.items[i].at(tag) for i in idx]
        keys: frozenset[str] = frozenset().union(*(lw.keys for lw in lows))
        return GuardedSolver([self.items[i].id for i in idx], [lw.allowed for lw in lows],
                             self.vocab, keys, self.timeout_ms)

    def check(self, gs: GuardedSolver, members: Sequence[int],
              negated: int | None = None) -> z3.CheckSatResult:
        """`gs.check`, counted in the report's `n_queries`."""
        self.report.n_queries += 1
        return gs.check(members, negated)

    def ids(self, idx: Sequence[int]) -> list[str]:
        return [self.items[i].id for i in idx]

    @contextmanager
    def phase(self, name: str) -> Iterator[None]:
        """Time the enclosed analysis into `report.timings_s[name]` (seconds)."""
        t0 = time.perf_counter()
        yield
        self.report.timings_s[name] = time.perf_counter() - t0
