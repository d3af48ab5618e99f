"""The "must come before" cycle finder of smt.analyses.sequences (networkx SCCs + BFS)."""

from __future__ import annotations

import itertools

import networkx as nx

from smt.analyses.sequences import cycles


def _edges(pairs: list[tuple[str, str]]) -> dict[tuple[str, str], set[str]]:
    return {p: {"s"} for p in pairs}


def _is_cycle(path: list[str], edges: dict[tuple[str, str], set[str]]) -> bool:
    return len(set(path)) == len(path) and all((a, b) in edges for a, b in zip(path, path[1:] + path[:1]))


def test_acyclic_orders_have_no_cycle() -> None:
    assert cycles(_edges([("open", "pour"), ("pour", "heat"), ("open", "heat")])) == []
    assert cycles({}) == []


def test_self_loop_is_a_cycle_of_one() -> None:
    assert cycles(_edges([("open", "open"), ("open", "pour")])) == [["open"]]


def test_one_shortest_cycle_per_component_from_its_least_vertex() -> None:
    edges = _edges([("pour", "heat"), ("heat", "pour"),  # component {heat, pour}
                    ("stir", "open"), ("open", "move"), ("move", "stir"), ("open", "stir")])
    found = cycles(edges)
    # components in depth-first order from the sorted tags; move's only cycle is move-stir-open
    assert found == [["heat", "pour"], ["move", "stir", "open"]]
    assert all(_is_cycle(c, edges) for c in found)


def test_every_cyclic_component_is_reported_once() -> None:
    tags = ["a", "b", "c", "d", "e"]
    for bits in itertools.islice(itertools.product((0, 1), repeat=len(tags) ** 2), 0, 2 ** 25, 99991):
        pairs = [(x, y) for (x, y), on in zip(itertools.product(tags, tags), bits) if on]
        edges = _edges(pairs)
        found = cycles(edges)
        g = nx.DiGraph(pairs)
        cyclic = [c for c in nx.strongly_connected_components(g)
                  if len(c) > 1 or any(g.has_edge(v, v) for v in c)]
        assert len(found) == len(cyclic)
        assert sorted(c[0] for c in found) == sorted(min(c) for c in cyclic)
        assert all(_is_cycle(c, edges) for c in found)
        assert cycles(edges) == found  # deterministic
