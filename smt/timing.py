"""`labguard bench verify`: proof time against the number of monitors, and equivalence time.

Monitors are drawn (with a fixed seed) from the bench corpus — the first of `--corpus`,
`bench/data/**/*.jsonl` whose lines are specs — or, when no corpus is present, from the
template generator `smt.generate` (the report's `source` says which). For each size the
whole `verify_specs` run is timed `repeats` times; the median, min and max are reported with
the ratio to the smallest size, and the process CPU time (robust to other load on a shared
machine; the 1-minute load average is reported too). Equivalence: pairs (p, q) where q is p rewritten into an
equivalent form (flipped comparisons, implication elimination, De Morgan) or p with one
threshold moved; each `equivalent(p, q)` call is timed from text to answer.
"""

from __future__ import annotations

import json
import random
import time
from pathlib import Path
from typing import Any

from ir.predicate import ast as A
from ir.predicate import parse, to_text
from ir.spec import Spec, spec_from_dict
from ir.timing import load_average, machine, sample_stats

from .generate import generate_specs
from .relations import default_registry, equivalent
from .verify import VerifyReport, verify_specs

CORPUS_GLOB = "bench/data/**/*.jsonl"
TARGET_1000_S = 10.0
TARGET_EQUIV_MS = 20.0
_SPEC_FIELDS = frozenset(Spec.model_fields)


def _spec_dict(d: Any) -> Any:
    """The spec inside a corpus row (`spec` or `gold` field, or the row itself), without the
    row's extra fields (seed_id, difficulty, ...)."""
    if isinstance(d, dict):
        for wrapper in ("spec", "gold"):
            if wrapper in d and isinstance(d[wrapper], dict):
                d = d[wrapper]
                break
        d = {k: v for k, v in d.items() if k in _SPEC_FIELDS}
    return d


def _file_specs(f: Path) -> list[Spec]:
    """The specs of one .jsonl file whose predicates parse (other lines skipped); [] when unreadable."""
    try:
        lines = f.read_text(encoding="utf-8").splitlines()
    except OSError:
        return []
    out = []
    for line in lines[:200000]:
        try:
            s = spec_from_dict(_spec_dict(json.loads(line)))
            parse(s.predicate)
        except (ValueError, TypeError):  # json.JSONDecodeError is a ValueError
            continue
        out.append(s)
    return out


def _corpus_specs(path: str | None) -> tuple[list[Spec], str] | None:
    """Specs of `path`, else of every corpus file; None when there are none."""
    files = [Path(path)] if path else sorted(Path(".").glob(CORPUS_GLOB))
    specs: list[Spec] = []
    used = []
    for f in files:
        got = _file_specs(f)
        if got:
            specs += got
            used.append(str(f))
    if path and not specs:
        raise ValueError(f"{path}: no spec lines found")
    if not specs:
        return None
    return specs, f"corpus ({', '.join(used)}; {len(specs)} specs)"


def draw(n: int, pool: list[Spec], seed: int) -> list[Spec]:
    """n specs sampled from the pool (with replacement past its size), ids made unique."""
    r = random.Random(seed)
    picks = r.sample(pool, n) if n <= len(pool) else [r.choice(pool) for _ in range(n)]
    return [s.model_copy(update={"id": f"{s.id}#{i}"}) for i, s in enumerate(picks)]


# ----------------------------------------------------------------------------- rewrites
_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}


def rewrite_equivalent(e: A.Expr, r: random.Random) -> A.Expr:
    """An equivalent predicate of a different shape (one random rewrite per node)."""
    if isinstance(e, A.Compare):
        return A.Compare(_FLIP[e.op], e.right, e.left) if r.random() < 0.7 else e
    if isinstance(e, A.Implies):
        return A.Or(A.Not(rewrite_equivalent(e.left, r)), rewrite_equivalent(e.right, r))
    if isinstance(e, A.And):
        if r.random() < 0.5:
            return A.Not(A.Or(A.Not(rewrite_equivalent(e.left, r)), A.Not(rewrite_equivalent(e.right, r))))
        return A.And(rewrite_equivalent(e.right, r), rewrite_equivalent(e.left, r))
    if isinstance(e, A.Or):
        return A.Or(rewrite_equivalent(e.right, r), rewrite_equivalent(e.left, r))
    if isinstance(e, A.Not):
        return A.Not(rewrite_equivalent(e.operand, r))
    return e


def perturb(e: A.Expr, r: random.Random) -> A.Expr:
    """The predicate with its first number literal moved (usually not equivalent)."""
    done = [False]

    def go(x: A.Expr) -> A.Expr:
        if isinstance(x, A.Num) and not done[0]:
            done[0] = True
            return A.Num(x.value + r.choice((-1.0, 1.0)) * max(0.05, abs(x.value) * 0.1))
        if isinstance(x, (A.Not, A.Neg)):
            return type(x)(go(x.operand))
        if isinstance(x, (A.Arith, A.Compare)):
            return type(x)(x.op, go(x.left), go(x.right))
        if isinstance(x, (A.And, A.Or, A.Implies)):
            return type(x)(go(x.left), go(x.right))
        return x

    out = go(e)
    return out if done[0] else A.Not(e)


def _equiv_bench(pool: list[Spec], pairs: int, seed: int) -> dict[str, Any]:
    r = random.Random(seed + 1)
    times: list[float] = []
    cpu: list[float] = []
    rels = {"equivalent": 0, "not_equivalent": 0, "unknown": 0}
    for _ in range(pairs):
        e = parse(r.choice(pool).predicate)
        q = rewrite_equivalent(e, r) if r.random() < 0.5 else perturb(e, r)
        p_text, q_text = to_text(e), to_text(q)
        t0, c0 = time.perf_counter(), time.process_time()
        res = equivalent(p_text, q_text)
        times.append((time.perf_counter() - t0) * 1000)
        cpu.append((time.process_time() - c0) * 1000)
        rels["unknown" if res.holds is None else "equivalent" if res.holds else "not_equivalent"] += 1
    if not times:
        return {}
    wall, on_cpu = sample_stats(times, "ms", 4), sample_stats(cpu, "ms", 4)
    times.sort()
    return {"pairs": pairs, "median_ms": wall["median_ms"], "median_cpu_ms": on_cpu["median_ms"],
            "p90_ms": times[int(0.9 * (len(times) - 1))], "max_ms": wall["max_ms"], "relations": rels}


def _pool(corpus: str | None, seed: int, source: str, n_max: int) -> tuple[list[Spec], str]:
    """The specs to draw from and the report's `source` line (see `run_bench`)."""
    got = None if source == "generator" else _corpus_specs(corpus)
    if got is None and source == "corpus":
        raise ValueError(f"no spec corpus under {CORPUS_GLOB} (or --corpus)")
    if got is not None:
        return got
    why = "--source generator" if source == "generator" else f"no corpus under {CORPUS_GLOB}"
    return generate_specs(n_max, seed, default_registry()), f"generator smt.generate ({why}; seed {seed})"


def _size_row(n: int, specs: list[Spec], repeats: int) -> dict[str, Any]:
    """`repeats` timed `verify_specs` runs of one monitor set (wall and process CPU seconds)."""
    ts: list[float] = []
    cpu: list[float] = []
    rep: VerifyReport | None = None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        rep = verify_specs(specs)
        ts.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    if rep is None:
        raise ValueError("--repeats must be at least 1")
    wall = sample_stats(ts, "s", 6)
    return {"monitors": n, "median_s": wall["median_s"], "min_s": min(ts),
            "max_s": wall["max_s"], "median_cpu_s": sample_stats(cpu, "s", 6)["median_s"], "runs": repeats,
            "queries": rep.n_queries,
            "conflicts": len(rep.conflicts), "redundant": sum(
                1 for w in rep.warnings if w.kind == "redundant"),
            "unknown": len(rep.unknown), "phases_s": {k: round(v, 4) for k, v in rep.timings_s.items()}}


def _targets(rows: list[dict[str, Any]], eq: dict[str, Any]) -> list[dict[str, Any]]:
    targets = [{"target": "1000 monitors proven in < 10 s",
                "met": row["median_s"] < TARGET_1000_S and row["conflicts"] == 0,
                "value": f"{row['median_s']:.3f} s, {row['conflicts']} conflicts"}
               for row in rows if row["monitors"] == 1000]
    if eq:
        targets.append({"target": "equivalence < 20 ms median per pair",
                        "met": eq["median_ms"] < TARGET_EQUIV_MS, "value": f"{eq['median_ms']:.2f} ms"})
    return targets


def run_bench(sizes: list[int], repeats: int, pairs: int, corpus: str | None, seed: int,
              source: str = "auto") -> dict[str, Any]:
    """The benchmark report (see module doc); sizes run in the order given, in one process.
    `source`: `auto` (corpus if present, else generator), `corpus`, or `generator`. Wall
    times on a shared machine are only comparable at low load (the 1-minute load average is
    reported; the CPU times beside them are not inflated by other processes)."""
    pool, src = _pool(corpus, seed, source, max(sizes))
    default_registry()  # load outside the timed region
    verify_specs(draw(min(10, len(pool)), pool, seed))  # warm-up (imports, Z3 context)
    rows = [_size_row(n, draw(n, pool, seed + n), repeats) for n in sizes]
    base = rows[0]["median_s"] or 1e-9
    for row in rows:
        row["ratio_to_smallest"] = row["median_s"] / base
    eq = _equiv_bench(pool, pairs, seed)
    load = load_average()
    return {"source": src, "seed": seed, "load_average_1min": None if load is None else load[0],
            "cpu_count": machine()["cores"], "verify": rows, "equivalence": eq, "targets": _targets(rows, eq)}
