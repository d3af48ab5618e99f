"""Sequence cycles: enforcing monitor P on tag T *requires* step x when P implies done(x), and
*forbids* x when P implies not done(x).

Step x is produced by the tag it is named after (`open_fume_hood` is produced by `open`: the
step equals a tag or starts with `TAG_`), or, with a plan, by the plan actions that name it.
Requiring x puts x's producers before T; forbidding it puts T before them. A cycle in this
"must come before" graph between tags is a conflict: none of its actions can run first."""

from __future__ import annotations

import networkx as nx
import z3

from ir.predicate import ast as A

from .context import TAGS, VerifyContext
from .findings import Conflict
from .items import MonitorItem

Edges = dict[tuple[str, str], set[str]]
"""(before, after) -> the spec ids that impose it."""


def _producers(step: str, step_producers: dict[str, set[str]] | None) -> list[str]:
    if step_producers is not None and step in step_producers:
        return sorted(step_producers[step])
    return [t for t in TAGS if step == t or step.startswith(t + "_")]


def _item_edges(ctx: VerifyContext, it: MonitorItem, step_producers: dict[str, set[str]] | None,
                edges: Edges) -> None:
    """The ordering edges one monitor's `done(step)` atoms impose (two queries per step)."""
    steps = sorted({n.step for n in A.walk(it.expr) if isinstance(n, A.Done)})
    if not steps:
        return
    s = z3.Solver()
    s.set("timeout", int(ctx.timeout_ms))
    s.add(ctx.vocab.axioms_for(it.low.keys))
    s.add(it.low.allowed)
    for step in steps:
        d = ctx.frame.done(step)
        producers = _producers(step, step_producers)
        ctx.report.n_queries += 2
        if s.check(z3.Not(d)) == z3.unsat:  # requires step before the scope's tags
            for p in producers:
                for t in it.scope:
                    edges.setdefault((p, t), set()).add(it.id)
        elif s.check(d) == z3.unsat:  # forbids step: the scope's tags come first
            for p in producers:
                for t in it.scope:
                    if p != t:
                        edges.setdefault((t, p), set()).add(it.id)


def _cycle_through(g: nx.DiGraph, start: str) -> list[str]:
    """A shortest cycle through `start` (BFS over sorted successors; `g` one strongly connected
    component, so some vertex reached has an edge back to start)."""
    prev: dict[str, str] = {}
    order = [start]
    for v, w in nx.bfs_edges(g, start, sort_neighbors=sorted):
        prev[w] = v
        order.append(w)
    for v in order:
        if g.has_edge(v, start):
            path = [v]
            while path[-1] != start:
                path.append(prev[path[-1]])
            return path[::-1]
    return [start]


def cycles(edges: Edges) -> list[list[str]]:
    """One simple cycle per strongly connected component that has one, each starting at its
    least vertex; components in the order of a depth-first search from the sorted vertices."""
    g = nx.DiGraph()
    g.add_nodes_from(sorted({v for e in edges for v in e}))
    g.add_edges_from(sorted(edges))  # successors in sorted order
    out = []
    for comp in nx.strongly_connected_components(g):
        start = min(comp)
        if len(comp) == 1 and not g.has_edge(start, start):
            continue
        out.append(_cycle_through(g.subgraph(comp), start))
    return out


def run_sequences(ctx: VerifyContext, step_producers: dict[str, set[str]] | None) -> None:
    """Ordering edges of every enforcing, non-vacuous monitor; each cycle is a conflict."""
    with ctx.phase("sequences"):
        edges: Edges = {}
        for i, it in enumerate(ctx.items):
            if it.enforcing and i not in ctx.vacuous:
                _item_edges(ctx, it, step_producers, edges)
        found = cycles(edges)
        for cycle in found:
            ids = sorted({sid for a, b in zip(cycle, cycle[1:] + cycle[:1], strict=True) for sid in edges[(a, b)]})
            path = " -> ".join(cycle + cycle[:1])
            ctx.report.conflicts.append(Conflict(
                "sequence_cycle", ids, cycle,
                f"sequence constraints form a cycle {path}: none of these actions can run first",
                {"cycle": cycle}))
        if not found:
            ctx.report.proven.append(f"sequence constraints are acyclic ({len(edges)} ordering edges)")
