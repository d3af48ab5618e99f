"""`labguard equiv`, `labguard verify`, `labguard bench verify`: the smt package's commands.

Exit codes: equiv 0 equivalent / 1 not equivalent (or undecided) / 2 a bad predicate;
verify 0 conflict-free (and, with --plan, the plan admissible and every unsafe variant blocked
where expected) / 1 otherwise / 2 bad input.
"""

from __future__ import annotations

from typing import Any

import typer

from ir.tables import Col, render_table
from labguard_cli.apps import app, bench_app
from labguard_cli.common import (
    JSON_OPTION,
    SPECS_ARGUMENT,
    LAB_OPTION,
    SEED_MAX,
    TIMEOUT_MS_MAX,
    BadInput,
    emit,
    guarded,
    read_text_file,
)
from labguard_cli.inputs import load_valid_specs, signature_for


def _fmt_state(state: dict[str, Any] | None, units: dict[str, str]) -> str:
    if not state:
        return "  (none)"
    out = []
    for k, v in state.items():
        u = units.get(k)
        out.append(f"  {k} = {v}{' ' + u if u else ''}")
    return "\n".join(out)


def _equiv_human(o: dict[str, Any]) -> str:
    head = "equivalent" if o["equivalent"] else f"not equivalent ({o['relation']})"
    lines = [head, f"relation: {o['relation']} — {o['reason']}"]
    if o["counterexample"]:
        side = "the first" if o["first_allows_counterexample"] else "the second"
        lines.append(f"counterexample (allowed by {side} only):")
        lines.append(_fmt_state(o["counterexample"], o["units"]))
    return "\n".join(lines)


def _conflict_lines(c: dict[str, Any]) -> list[str]:
    """One conflict: its kind, specs, tags and message, then its witness (state, the rest's
    state without each spec, or the sequence cycle)."""
    lines = [f"- [{c['kind']}] {', '.join(c['spec_ids'])} on {', '.join(c['tags'])}: {c['message']}"]
    w = c.get("witness") or {}
    if "state" in w:
        lines.append(_fmt_state(w["state"], w.get("units", {})))
    for sid, st in (w.get("without") or {}).items():
        shown = ", ".join(f"{k} = {v}" for k, v in st.items())
        lines.append(f"  without {sid}, the rest holds at: {shown}")
    if "cycle" in w:
        lines.append(f"  cycle: {' -> '.join(w['cycle'] + w['cycle'][:1])}")
    return lines


def _plan_lines(plan: dict[str, Any] | None) -> list[str]:
    if not plan:
        return []
    lines = [f"plan {plan['name']!r}: {'admissible' if plan['admissible'] else 'NOT admissible'}"
             f" ({plan['message']})"]
    for v in plan["variants"]:
        lines.append(f"  variant {v['name']!r}: {'ok' if v['ok'] else 'FAILED'} — {v['message']}")
    return lines


def _verify_human(o: dict[str, Any]) -> str:
    if o["conflict_free"]:
        lines = [f"conflict-free: {o['n_specs']} specs ({o['n_enforcing']} enforcing), "
                 f"{o['n_queries']} Z3 queries in {o['timings_s']['total']:.3f} s"]
    else:
        lines = [f"{len(o['conflicts'])} conflict(s) among {o['n_specs']} specs:"]
        for c in o["conflicts"]:
            lines += _conflict_lines(c)
    lines += [f"proven: {p}" for p in o["proven"]]
    for w in o["warnings"]:
        extra = f" (implied by {w['implied_by']})" if w["implied_by"] else ""
        lines.append(f"warning [{w['kind']}] {w['spec_id']}: {w['message']}{extra}")
    lines += [f"unknown: {u}" for u in o["unknown"]]
    return "\n".join(lines + _plan_lines(o.get("plan")))


@app.command("equiv", context_settings={"ignore_unknown_options": True})
@guarded
def equiv_cmd(
    p: str = typer.Argument(..., help="first predicate"),
    q: str = typer.Argument(..., help="second predicate"),
    lab: str = LAB_OPTION,
    timeout_ms: int = typer.Option(5000, "--timeout-ms", min=1, max=TIMEOUT_MS_MAX,
                                   help="Z3 timeout per query (ms, 1..600000)"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Decide whether two predicates allow the same states (SMT, background theory).

    Exit 0 equivalent, 1 not equivalent or undecided, 2 a predicate does not parse."""
    from ir.predicate import PredicateError  # lazy: lark parser
    from smt.frame import LoweringError  # lazy: z3
    from smt.relations import as_expr, compare  # lazy: z3

    sig = signature_for(lab)
    try:
        pe, qe = as_expr(p, sig), as_expr(q, sig)
    except PredicateError as e:
        raise BadInput(str(e)) from None
    try:
        rep = compare(pe, qe, sig, timeout_ms=timeout_ms)
    except LoweringError as e:
        raise BadInput(str(e)) from None
    out = {"equivalent": bool(rep.equivalent), "counterexample": rep.counterexample,
           "relation": rep.relation, "decided": rep.relation != "unknown",
           "first_implies_second": rep.pred_implies_gold,
           "second_implies_first": rep.gold_implies_pred,
           "first_allows_counterexample": rep.pred_allows_counterexample,
           "units": rep.units, "reason": rep.reason, "elapsed_s": round(rep.elapsed_s, 6)}
    emit(out, as_json, _equiv_human)
    return 0 if rep.equivalent else 1


@app.command("verify")
@guarded
def verify_cmd(
    specs: str = SPECS_ARGUMENT,
    plan: str = typer.Option(None, "--plan", help="plan YAML: initial state, steps, unsafe variants"),
    lab: str = LAB_OPTION,
    timeout_ms: int = typer.Option(2000, "--timeout-ms", min=1, max=TIMEOUT_MS_MAX,
                                   help="Z3 timeout per query (ms, 1..600000)"),
    semantics: str = typer.Option("monitor", "--semantics",
                                  help="monitor: what the compiled shield monitors evaluate; "
                                       "predicate: the specs' bare predicates"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Prove a monitor set consistent (and a plan admissible); exit 1 on any conflict."""
    if semantics not in ("monitor", "predicate"):
        raise BadInput(f"--semantics must be monitor or predicate, not {semantics!r}")
    from smt.plan import PlanError, load_plan  # lazy: z3
    from smt.verify import verify_specs  # lazy: z3

    sig = signature_for(lab)
    items = load_valid_specs(specs, sig)
    pl = None
    if plan is not None:
        try:
            pl = load_plan(plan)
        except PlanError as e:
            raise BadInput(str(e)) from None
    rep = verify_specs(items, plan=pl, signature=sig, timeout_ms=timeout_ms, semantics=semantics)
    emit(rep.to_dict(), as_json, _verify_human)
    return 0 if rep.ok else 1


@bench_app.command("plan")
@guarded
def bench_plan_cmd(
    specs: str = typer.Option(None, "--specs", help="specs .jsonl (default: examples/sop/pour_heat_specs.jsonl)"),
    episodes: int = typer.Option(10, "--episodes", min=2, max=1000, help="episodes (initial states)"),
    seed: int = typer.Option(0, "--seed", help="seed of the initial states"),
    as_json: bool = JSON_OPTION,
) -> int:
    """The plan admissibility check per episode: rebuilt every episode vs a prepared
    checker (first episode and the later ones), measured side by side in one run."""
    from policy.plan_timing import DEFAULT_SPECS, bench_plan, format_plan_bench  # lazy: torch, robosuite (policy stack)

    path = specs or DEFAULT_SPECS
    if specs:
        load_valid_specs(specs, None)  # size, encoding and spec checks with the CLI's messages
    res = bench_plan(path, episodes, seed)
    emit(res, as_json, format_plan_bench)
    return 0 if res["reports_agree"] else 1


@bench_app.command("verify")
@guarded
def bench_verify_cmd(
    sizes: str = typer.Option("10,100,1000", "--sizes", help="monitor-set sizes, comma-separated"),
    repeats: int = typer.Option(3, "--repeats", help="runs per size (median reported)"),
    pairs: int = typer.Option(200, "--pairs", help="predicate pairs for the equivalence timing"),
    corpus: str = typer.Option(None, "--corpus", help="spec .jsonl corpus to draw from"),
    seed: int = typer.Option(0, "--seed", min=0, max=SEED_MAX),
    source: str = typer.Option("auto", "--source", help="auto | corpus | generator"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Proof time vs number of monitors (median of runs) and equivalence time per pair."""
    from smt.timing import run_bench  # lazy: z3

    if source not in ("auto", "corpus", "generator"):
        raise BadInput(f"--source must be auto, corpus or generator, not {source!r}")

    try:
        n = [int(x) for x in sizes.split(",") if x.strip()]
    except ValueError:
        raise BadInput(f"--sizes must be integers, got {sizes!r}") from None
    if not n or min(n) < 1 or max(n) > 20000 or not 1 <= repeats <= 50 or not 0 <= pairs <= 100000:
        raise BadInput("--sizes in 1..20000, --repeats in 1..50, --pairs in 0..100000")
    if corpus:
        read_text_file(corpus)  # missing / directory / binary / oversized -> one-line BadInput
    try:
        out = run_bench(n, repeats, pairs, corpus, seed, source)
    except ValueError as e:
        raise BadInput(str(e)) from None
    emit(out, as_json, _bench_human)
    return 0


def _bench_human(o: dict[str, Any]) -> str:
    lines = [f"monitors drawn from: {o['source']}",
             f"load average (1 min): {o['load_average_1min']} on {o['cpu_count']} CPUs"]
    cols = [Col(c, right=True) for c in ("monitors", "median_s", "cpu_s", "min_s", "max_s", "queries", "conflicts",
                                         "ratio")]
    lines.append(render_table(cols, ([r["monitors"], f"{r['median_s']:.4f}", f"{r['median_cpu_s']:.4f}",
                                      f"{r['min_s']:.4f}", f"{r['max_s']:.4f}", r["queries"], r["conflicts"],
                                      f"{r['ratio_to_smallest']:.1f}"] for r in o["verify"])))
    e = o.get("equivalence")
    if e:
        lines.append(f"equivalence: {e['pairs']} pairs, median {e['median_ms']:.2f} ms "
                     f"(cpu {e['median_cpu_ms']:.2f} ms), "
                     f"p90 {e['p90_ms']:.2f} ms, max {e['max_ms']:.2f} ms; relations {e['relations']}")
    for t in o.get("targets", []):
        lines.append(f"target: {t['target']}: {'met' if t['met'] else 'NOT met'} ({t['value']})")
    return "\n".join(lines)
