"""Violation reports: the values a monitor read, by readers compiled once per meaning.

`compile_readers(meaning)` lists the meaning's atoms in pre-order (terms, `contains`,
`done`, `in_zone`, `air_ppm`), each once, with the env call that reads it; `read(readers,
env)` gathers {atom: value} from them (`"<missing>"` for one that raises, under the term's
name or the atom as written), at most `MAX_VALUES` entries, non-finite floats as strings.
This is what walking the AST on every violation gave, without the walk.
"""

from __future__ import annotations

import math
from typing import Any, Callable

from ir.predicate import ast as A
from semantics.env import StateEnv, getter_for

MAX_VALUES = 24
Reader = tuple[bool, str, str, Callable[[StateEnv], Any]]
"""(is a term, key, key when it raises, read)."""


def _reader(node: A.Expr) -> Reader | None:
    if isinstance(node, A.Term):
        return True, node.name, node.name, getter_for(node.name)
    if isinstance(node, A.Contains):
        role, sub = node.container, node.substance
        key = f"contains({role}, '{sub}')"
        return False, key, key, lambda env: env.contains(role, sub)
    if isinstance(node, A.Done):
        step = node.step
        key = f"done('{step}')"
        return False, key, key, lambda env: env.done(step)
    if isinstance(node, A.InZone):
        ent, zone = node.entity, node.zone
        key = f"in_zone({ent}, '{zone}')"
        return False, key, key, lambda env: env.in_zone(ent, zone)
    if isinstance(node, A.AirPpm):
        cas = node.substance
        key = f"air_ppm('{cas}')"
        return False, key, key, lambda env: env.air_ppm(cas)
    return None


def compile_readers(meaning: A.Expr) -> tuple[Reader, ...]:
    """The readers of a meaning's atoms, in pre-order, each atom once."""
    out: list[Reader] = []
    seen: set[A.Expr] = set()
    for node in A.walk(meaning):
        if node in seen:
            continue
        r = _reader(node)
        if r is not None:
            seen.add(node)
            out.append(r)
    return tuple(out)


def read(readers: tuple[Reader, ...], env: StateEnv) -> dict[str, Any]:
    """{atom: the value it has on env} (see module doc)."""
    out: dict[str, Any] = {}
    odd = False
    for is_term, key, fail, get in readers:
        if is_term and key in out:
            continue
        try:
            v = out[key] = get(env)
            if isinstance(v, float) and not -math.inf < v < math.inf:
                odd = True
        except Exception:
            out.setdefault(fail, "<missing>")
        if len(out) >= MAX_VALUES:
            break
    if odd:
        return {k: (v if not isinstance(v, float) or math.isfinite(v) else str(v)) for k, v in out.items()}
    return out
