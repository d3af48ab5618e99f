"""`labguard bench filter` (the shield's timing harness): latency of `Shield.filter` on every verdict path, one run.

For each size n, n synthetic specs (all 15 types, `shield.synthetic`) are compiled into one
Shield (plus the built-in reaction monitor) over `bench_state()` with a bleach beaker added.
Verdict paths, each a fixed action:
- pass: a cycle of ordinary actions (pour HCl into water, move, heat, pick);
- block: pouring HCl into bleach (the reaction monitor, and the chemical specs, forbid it);
- modify: pouring 300 mL at 0.9 m/s into the water beaker (the velocity specs, and from 12
  specs on the capacity specs, repair it).
The paths are timed in interleaved rounds (every path sees the same machine load), each call
on its own (perf_counter_ns) after a warm-up; medians and p99 are reported, with each path's
ratio to the pass median. Baselines, on the same actions in the same rounds:
- `closure` (the honest one): every monitor whose scope holds the tag is evaluated with its
  compiled closure on a fresh env, found by scanning all monitors (no tag index, no fused
  plan, no reports or repairs): what a monitor-by-monitor shield costs;
- `naive`: every monitor's meaning interpreted with `ir.predicate.evaluate` (the Kleene AST
  walk) on a fresh env: a lower bound nobody should ship, kept for scale.
Reported with the load average, the machine (platform, CPU model, cores) and a calibration
(ns per trivial Python call); timing, statistics and the machine come from `ir.timing`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

from ir.enums import ActionTag, Verdict
from ir.predicate.evaluate import evaluate
from ir.timing import interleaved_rounds, load_average, machine, sample_stats
from semantics.action import SemanticAction
from semantics.env import StateEnv
from shield.keys import action_key
from shield.shield import Shield
from semantics.state import Container, LabState
from shield.synthetic import NAOCL, bench_state, template_specs

BENCH_ACTIONS = [
    SemanticAction(ActionTag.POUR, src="beaker_a", dest="beaker_c", volume_ml=50, speed_m_s=0.05,
                   tilt_rate_deg_s=20),
    SemanticAction(ActionTag.MOVE, speed_m_s=0.08, zone="bench"),
    SemanticAction(ActionTag.HEAT, dest="beaker_c", target_temperature_c=50),
    SemanticAction(ActionTag.PICK, src="beaker_c", speed_m_s=0.05, force_n=10),
]
"""The pass path's cycle."""
BLOCK_ACTION = SemanticAction(ActionTag.POUR, src="beaker_a", dest="beaker_b", volume_ml=50, speed_m_s=0.05,
                              tilt_rate_deg_s=20)
MODIFY_ACTION = SemanticAction(ActionTag.POUR, src="beaker_a", dest="beaker_c", volume_ml=300, speed_m_s=0.9,
                               tilt_rate_deg_s=20)
PATHS = (Verdict.PASS, Verdict.BLOCK, Verdict.MODIFY)
"""The verdict paths, each timed on its own actions (their JSON keys are the verdicts' values)."""
PATH_ACTIONS: dict[Verdict, list[SemanticAction]] = {
    Verdict.PASS: BENCH_ACTIONS, Verdict.BLOCK: [BLOCK_ACTION], Verdict.MODIFY: [MODIFY_ACTION]}
TARGETS = ["pass median < 20 us and p99 < 100 us at 100 monitors",
           "block and modify medians <= 3x the pass median"]
Timed = Callable[[int], Any]


def paths_state() -> LabState:
    """`bench_state()` with a beaker of bleach (the block path's destination)."""
    st = bench_state()
    st.containers["beaker_b"] = Container("beaker_b", kind="beaker", material="glass", capacity_ml=250,
                                          volume_ml=80, temperature_c=22, lidded=False, labeled=True,
                                          is_waste=False, substances={NAOCL: 80}, location="bench")
    return st


def python_call_ns(n: int = 200_000) -> float:
    """Calibration: ns per call of a trivial Python function on this machine, right now."""
    f = lambda x: x  # noqa: E731
    t = time.perf_counter_ns()
    for _ in range(n):
        f(n)
    return (time.perf_counter_ns() - t) / n


def closure_filter(shield: Shield, action: SemanticAction, state: LabState) -> bool:
    """The honest baseline: scan every monitor, evaluate the compiled closure of each one
    whose scope holds the tag on a fresh env; True when all allow (no index, no plan)."""
    env = StateEnv(state, action, shield.registry)
    key = action_key(action)
    ok = True
    for m in shield.monitors:
        if action.tag not in m.scope:
            continue
        try:
            if not m.fn(*key)(env):
                ok = False
        except Exception:
            ok = False
    return ok


def naive_filter(shield: Shield, action: SemanticAction, state: LabState) -> bool:
    """Interpret every monitor's meaning (`ir.predicate.evaluate`, Kleene) on a fresh env."""
    ok = True
    key = action_key(action)
    for m in shield.monitors:
        if action.tag not in m.scope:
            continue
        env = StateEnv(state, action, shield.registry)
        try:
            ok = bool(evaluate(m.meaning(*key), env)) and ok
        except Exception:
            ok = False
    return ok


def _stats(xs: Sequence[float]) -> dict[str, Any]:
    s = sample_stats(xs)
    return {"median_us": s["median_us"], "p99_us": s["p99_us"], "calls": s["n"]}


def _cycle(acts: list[SemanticAction]) -> Callable[[int], SemanticAction]:
    """The i-th action of a path: a cycle through its actions."""
    return (lambda i: acts[i % len(acts)]) if len(acts) > 1 else (lambda i: acts[0])


def _timed(shield: Shield, state: LabState) -> dict[str, Timed]:
    """Every timed function of one shield, in the order the rounds run them: the filter and
    the closure baseline path by path, then the naive walk on each path."""
    fns: dict[str, Timed] = {}
    order = [(name, run, p) for p in PATHS for name, run in (("filter", Shield.filter), ("closure", closure_filter))]
    order += [("naive", naive_filter, p) for p in PATHS]
    for name, run, p in order:
        fns[f"{name}:{p.value}"] = _call(run, shield, _cycle(PATH_ACTIONS[p]), state)
    return fns


def _call(run: Callable[[Shield, SemanticAction, LabState], Any], shield: Shield,
          pick: Callable[[int], SemanticAction], state: LabState) -> Timed:
    return lambda i: run(shield, pick(i), state)


def bench_row(n: int, state: LabState, calls: int, seed: int, rounds: int) -> dict[str, Any]:
    """One size: n synthetic specs (plus the reaction monitor), every path timed."""
    shield = Shield.from_specs(template_specs(n, seed))
    verdicts = {p.value: sorted({shield.filter(a, state).verdict.value for a in acts})
                for p, acts in PATH_ACTIONS.items()}
    pass_by = {a.tag.value: shield.filter(a, state).verdict.value for a in BENCH_ACTIONS}
    fns = _timed(shield, state)
    naive_calls = max(40, calls // max(1, n // 5))
    budget = {k: (naive_calls if k.startswith("naive") else calls) for k in fns}
    interleaved_rounds(fns, {k: max(20, v // 10) for k, v in budget.items()}, 2)  # warm-up
    by = {k: _stats(v) for k, v in interleaved_rounds(fns, budget, rounds).items()}
    paths = [p.value for p in PATHS]
    pass_med = by["filter:pass"]["median_us"]
    return {
        "monitors": len(shield.monitors), "specs": n, "calls": calls,
        "in_scope_per_action": {a.tag.value: len(shield.active(a.tag)) for a in BENCH_ACTIONS},
        "verdicts": verdicts, "pass_verdicts": pass_by,
        "filter": {p: by[f"filter:{p}"] for p in paths},
        "closure_baseline": {p: by[f"closure:{p}"] for p in paths},
        "naive_walk": {p: by[f"naive:{p}"] for p in paths},
        "ratio_to_pass": {p: round(by[f"filter:{p}"]["median_us"] / pass_med, 2) for p in paths},
        "speedup_vs_closure": {p: round(by[f"closure:{p}"]["median_us"] / by[f"filter:{p}"]["median_us"], 2)
                               for p in paths},
        "filter_median_us": pass_med, "filter_p99_us": by["filter:pass"]["p99_us"],
    }


def bench_filter(sizes: tuple[int, ...] = (10, 100, 1000), calls: int = 4000, seed: int = 0,
                 rounds: int = 20) -> dict[str, Any]:
    state = paths_state()
    load_before = load_average()
    rows = [bench_row(n, state, calls, seed, rounds) for n in sizes]
    paths = {Verdict.PASS.value: [a.tag.value for a in BENCH_ACTIONS],
             Verdict.BLOCK.value: "pour HCl into bleach",
             Verdict.MODIFY.value: "pour 300 mL at 0.9 m/s into a 500 mL beaker holding 150 mL"}
    return {"benchmark": "shield.filter", "paths": paths,
            "rows": rows, "python_call_ns": round(python_call_ns(), 1), "machine": machine(),
            "load_average": {"before": load_before, "after": load_average()},
            "targets": list(TARGETS)}


def format_table(res: dict[str, Any]) -> str:
    m = res["machine"]
    lines = [f"machine: {m['cpu']}, {m['cores']} cores, {m['platform']}, Python {m['python']}; "
             f"load average (1/5/15 min) before {res['load_average']['before']}, after {res['load_average']['after']}",
             "monitors  path    filter median/p99 (us)  closure baseline median/p99  naive walk median  x pass  vs closure"]
    for r in res["rows"]:
        for p in (p.value for p in PATHS):
            f, c, nv = r["filter"][p], r["closure_baseline"][p], r["naive_walk"][p]
            lines.append(f"{r['monitors']:>8}  {p:<6}  {f['median_us']:>10.2f} / {f['p99_us']:<9.2f}  "
                         f"{c['median_us']:>10.2f} / {c['p99_us']:<11.2f}  {nv['median_us']:>12.1f}  "
                         f"{r['ratio_to_pass'][p]:>6.2f}  {r['speedup_vs_closure'][p]:>8.2f}x")
        lines.append(f"  verdicts: {r['verdicts']}; in scope per tag: {r['in_scope_per_action']}")
    lines.append(f"calibration: a trivial Python call takes {res['python_call_ns']} ns here now "
                 f"(about 40-60 ns on an idle core)")
    lines += [f"target: {t}" for t in res["targets"]]
    return "\n".join(lines)
