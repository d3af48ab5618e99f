"""Joint satisfiability per action tag: some state and action satisfy every enforcing monitor
whose scope holds tag T, else no T action can ever run.

A conflict names a minimal unsatisfiable core of spec ids; further disjoint cores are searched
after removing each one found (at most `MAX_CORES_PER_GROUP` per component). For the members
left consistent, each one implied by the others is recorded (`VerifyContext.implied`, read by
`redundancy`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import z3

from ..decode import decode
from ..groups import GuardedSolver, components
from .context import TAGS, VerifyContext
from .findings import Conflict

MAX_CORES_PER_GROUP = 16

Cores = list[list[int]]
Implied = dict[int, list[int] | None]


@dataclass
class _Component:
    """One component on one tag: its distinct formulas (`idx`, global indices, member j of the
    solver is idx[j]) and the duplicates (item -> its representative)."""

    idx: list[int]
    dups: dict[int, int]


@dataclass
class _JointCheck:
    ctx: VerifyContext
    cache: dict[frozenset[tuple[int, int]], tuple[Cores, Implied]] = field(default_factory=dict)
    witnesses: dict[tuple[str, tuple[int, ...]], dict[str, Any]] = field(default_factory=dict)

    def tag(self, tag: str) -> None:
        ctx = self.ctx
        group = [i for i, it in enumerate(ctx.items)
                 if tag in it.scope and it.enforcing and i not in ctx.vacuous]
        if not group:
            return
        comps = components([ctx.items[i].at(tag).keys for i in group], ctx.vocab)
        n_conf = 0
        for comp in comps:
            cores, implied = self.component(frozenset(group[j] for j in comp), tag)
            for core in cores:
                _add_joint_conflict(ctx, ctx.ids(core), tag, self.witnesses.get((tag, tuple(core))))
                n_conf += 1
            for i, by in implied.items():
                ctx.implied.setdefault(i, {})[tag] = by
        ctx.report.tags[tag] = {"monitors": len(group), "components": len(comps),
                                "jointly_satisfiable": n_conf == 0}
        if n_conf == 0:
            ctx.report.proven.append(
                f"{tag}: the {len(group)} enforcing monitor{'s are' if len(group) != 1 else ' is'} "
                f"jointly satisfiable")

    def component(self, members: frozenset[int], tag: str) -> tuple[Cores, Implied]:
        """Minimal cores (global indices) and, for consistent members, their implying sets."""
        ck = frozenset((i, id(self.ctx.items[i].at(tag))) for i in members)
        hit = self.cache.get(ck)
        if hit is None:
            hit = self.cache[ck] = self._solve(_distinct(self.ctx, members, tag), tag)
        return hit

    def _solve(self, comp: _Component, tag: str) -> tuple[Cores, Implied]:
        gs = self.ctx.solver(comp.idx, tag)
        cores, active = self._cores(gs, comp.idx, tag)
        implied = _implied_sets(self.ctx, gs, comp.idx, active)
        in_core = {i for c in cores for i in c}
        for d, r in comp.dups.items():
            if r not in in_core:
                implied[d] = [r]
                implied.setdefault(r, [d])
        return cores, implied

    def _cores(self, gs: GuardedSolver, idx: list[int], tag: str) -> tuple[Cores, list[int]]:
        """Disjoint minimal cores, removing each one found; the members left (solver-local)."""
        ctx = self.ctx
        active = list(range(len(idx)))
        cores: Cores = []
        while active and len(cores) < MAX_CORES_PER_GROUP:
            res = ctx.check(gs, active)
            if res == z3.sat:
                break
            if res == z3.unknown:
                ctx.report.unknown.append(
                    f"joint satisfiability of {', '.join(ctx.ids([idx[j] for j in active]))}: "
                    f"{gs.reason_unknown()}")
                return cores, []
            core = gs.minimal_core(active)
            if not core:
                ctx.report.unknown.append("core minimisation came back unknown")
                break
            cores.append([idx[j] for j in core])
            self.witnesses[(tag, tuple(idx[j] for j in core))] = _core_witness(ctx, gs, idx, core, tag)
            active = [j for j in active if j not in core]
        return cores, active


def _distinct(ctx: VerifyContext, members: frozenset[int], tag: str) -> _Component:
    """Identical formulas (paraphrases, repeated rules) are checked once: a duplicate is
    implied by its representative and joins no core the representative is not in."""
    first: dict[int, int] = {}
    dups: dict[int, int] = {}
    for i in sorted(members):
        key = id(ctx.items[i].at(tag))
        if key in first:
            dups[i] = first[key]
        else:
            first[key] = i
    return _Component(sorted(first.values()), dups)


def _implied_sets(ctx: VerifyContext, gs: GuardedSolver, idx: list[int], active: list[int]) -> Implied:
    """For each consistent member implied by the other consistent ones: a minimal implying set."""
    implied: Implied = {}
    if len(active) <= 1:
        return implied
    for j in active:
        others = [k for k in active if k != j]
        if ctx.check(gs, others, negated=j) == z3.unsat:
            core = gs.minimal_core(others, negated=j)
            implied[idx[j]] = None if core is None else [idx[k] for k in core]
    return implied


def _core_witness(ctx: VerifyContext, gs: GuardedSolver, idx: list[int], core: list[int],
                  tag: str) -> dict[str, Any]:
    """For each core member, a state where all the other members hold (so each one is
    needed for the conflict): {spec id: {term: value}}."""
    out: dict[str, Any] = {}
    if len(core) < 2 or len(core) > 6:
        return out
    keys: frozenset[str] = frozenset().union(*(ctx.items[idx[j]].at(tag).keys for j in core))
    for j in core:
        rest = [k for k in core if k != j]
        if ctx.check(gs, rest) == z3.sat:
            out[ctx.items[idx[j]].id] = decode(gs.model(), ctx.vocab, keys)
    return out


def _joint_message(ids: list[str], tags: list[str]) -> str:
    return (f"{', '.join(ids)} cannot all hold at once: no {'/'.join(tags)} action can ever "
            f"run (minimal unsatisfiable core)")


def _add_joint_conflict(ctx: VerifyContext, ids: list[str], tag: str,
                        without: dict[str, Any] | None) -> None:
    """One conflict per core; the same core on another tag adds the tag to it."""
    for c in ctx.report.conflicts:
        if c.kind == "joint_unsat" and c.spec_ids == ids:
            c.tags.append(tag)
            c.message = _joint_message(ids, c.tags)
            return
    witness: dict[str, Any] = {"unsat_core": ids}
    if without:
        witness["without"] = without
    ctx.report.conflicts.append(Conflict("joint_unsat", ids, [tag], _joint_message(ids, [tag]),
                                         witness))


def run_joint(ctx: VerifyContext) -> None:
    """Joint satisfiability and implied members of every tag's enforcing monitors."""
    with ctx.phase("joint_and_redundancy"):
        check = _JointCheck(ctx)
        for tag in TAGS:
            check.tag(tag)
