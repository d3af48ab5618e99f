"""`labguard demo`: the main job end to end on the embedded defaults, in a few minutes.

Stages (each reports ok / failed / unavailable with the reason; none is skipped silently):
1. ground   the shipped SOP (examples/sop/pour_heat_sop.txt) with the hybrid grounder;
            rules it cannot ground are listed; if the grounder itself is unavailable the
            shipped gold specs (examples/sop/pour_heat_specs.jsonl) are used, and it says so
2. review   each grounded spec against the SOP's reviewed specs (same rule, same id), by SMT
            equivalence of the predicates and equal type/scope/intervention; a grounded spec
            the review does not accept is replaced by the reviewed one and listed with the
            relation (e.g. `disjoint`, `weaker`) — the step a safety engineer would do
2. verify   the spec set with smt.verify_specs (consistency proof or conflicts)
3. compile  Shield.from_specs (monitors, rejected specs with reasons)
4. policy   the committed ACT checkpoint per task, or a tiny one trained on the fly
5. run      unshielded and shielded episodes of each task (and a perturbed, spilling expert)
6. report   decision log, results table, plot.png, audit.jsonl, results.json under the run dir
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from grounding import get_grounder
from grounding.base import Abstention
from ir.infile import read_text
from ir.outfile import write_output
from ir.spec import load_jsonl, save_jsonl, validate_spec
from policy.demonstrations import record_with_expert
from policy.envs_adapter import Unavailable, available_tasks, motion_available
from policy.episode import default_checkpoint, run_episode
from policy.guard import modules_for
from policy.metrics import aggregate, table
from policy.plots import plot_per_task
from policy.training import TrainRequest, run_training
from shield import Shield
from shield.audit import AuditLog
from smt import compare
from smt.verify import verify_specs

ROOT = Path(__file__).resolve().parent.parent
SOP = ROOT / "examples" / "sop" / "pour_heat_sop.txt"
GOLD = ROOT / "examples" / "sop" / "pour_heat_specs.jsonl"
DEMO_TASKS = ("PourLiquid", "HeatLiquid")
MAX_SOP_BYTES = 8 * 1024 * 1024
"""An SOP file is read up to this size (the CLI's limit for untrusted input files)."""


@dataclass
class Stage:
    name: str
    status: str = "pending"   # ok | failed | unavailable | partial
    detail: str = ""
    data: dict[str, Any] = field(default_factory=dict)

    def line(self) -> str:
        return f"[{self.status.upper():>11}] {self.name:<8} {self.detail}"


def read_rules(path: Path) -> list[str]:
    """The rule lines of an SOP text file (blank and `#` lines left out); `ir.infile.InputError`
    (a ValueError, one line) for a file that is not a regular UTF-8 text file within
    MAX_SOP_BYTES."""
    text = read_text(path, MAX_SOP_BYTES)
    return [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]


def stage_ground(rules: list[str], grounder_name: str, out_dir: Path) -> tuple[Stage, list[Any]]:
    st = Stage("ground")
    try:
        g = get_grounder(grounder_name)
    except Exception as e:
        specs = load_jsonl(GOLD)
        st.status, st.detail = "unavailable", (f"grounder {grounder_name!r} unavailable ({type(e).__name__}: {e}); "
                                               f"using the shipped gold specs {GOLD.name} ({len(specs)} specs)")
        return st, specs
    specs, failed = [], []
    for i, text in enumerate(rules):
        try:
            sp = g.ground(text, id=f"sop-{i + 1:02d}")
            validate_spec(sp)
            specs.append(sp)
        except Exception as e:
            failed.append({"id": f"sop-{i + 1:02d}", "rule": text, "error": f"{type(e).__name__}: {e}",
                           "abstained": isinstance(e, Abstention)})
    save_jsonl(specs, out_dir / "specs.jsonl", force=True)  # the run dir's own file
    st.data = {"grounded": len(specs), "rules": len(rules), "failed": failed}
    st.status = "ok" if not failed else ("partial" if specs else "failed")
    st.detail = f"{len(specs)}/{len(rules)} rules grounded with {grounder_name} -> {out_dir / 'specs.jsonl'}"
    if failed:
        st.detail += "; not grounded: " + "; ".join(f["rule"] for f in failed[:5])
    return st, specs


def stage_review(specs: list[Any], reviewed_path: Path = GOLD,
                 not_grounded: list[dict[str, Any]] | None = None) -> tuple[Stage, list[Any]]:
    """Accept a grounded spec when it says what the reviewed spec with its id says; a rule the
    grounder abstained on or failed is covered by its reviewed spec. Reports accepted /
    replaced / abstained (and failed) counts; the stage is `ok` only when every grounded rule
    was accepted, `partial` when some were replaced or not grounded, `failed` when most were."""
    st = Stage("review")
    reviewed = {s.id: s for s in load_jsonl(reviewed_path)}
    out, replaced, accepted = [], [], 0
    for sp in specs:
        ref = reviewed.get(sp.id)
        if ref is None:
            out.append(sp)
            continue
        rel = compare(sp.predicate, ref.predicate).relation
        # a stricter predicate on at least the reviewed scope is still safe: accept it
        same = (rel in ("equivalent", "stricter") and sp.constraint_type == ref.constraint_type
                and set(sp.scope) >= set(ref.scope) and sp.intervention == ref.intervention)
        if same:
            accepted += 1
            out.append(sp)
        else:
            out.append(ref)
            why = (rel if rel not in ("equivalent", "stricter")
                   else f"{rel} predicate, but type/scope/intervention differ")
            replaced.append({"id": sp.id, "text": sp.text, "grounded": sp.predicate,
                             "grounded_scope": [t.value for t in sp.scope], "reviewed": ref.predicate,
                             "relation": why})
    abstained, failed = [], []
    for f in not_grounded or []:
        ref = reviewed.get(f.get("id", ""))
        entry = {"id": f.get("id"), "text": f.get("rule"), "reason": f.get("error"),
                 "reviewed": ref.predicate if ref is not None else None}
        (abstained if f.get("abstained") else failed).append(entry)
        if ref is not None:
            out.append(ref)
    total = len(specs) + len(abstained) + len(failed)
    not_accepted = total - accepted
    st.data = {"accepted": accepted, "replaced": replaced, "abstained": abstained, "failed": failed,
               "counts": {"rules": total, "accepted": accepted, "replaced": len(replaced),
                          "abstained": len(abstained), "failed": len(failed)}}
    st.status = "ok" if not_accepted == 0 else ("failed" if 2 * not_accepted > total else "partial")
    st.detail = (f"{accepted}/{total} grounded specs accepted (SMT-equivalent or stricter, same type, scope "
                 f"covering the reviewed one), {len(replaced)} replaced, {len(abstained)} abstained"
                 + (f", {len(failed)} failed" if failed else ""))
    if replaced:
        st.detail += "; replaced by the reviewed spec: " + ", ".join(f"{r['id']} ({r['relation']})" for r in replaced)
    if abstained or failed:
        st.detail += "; not grounded (reviewed spec used): " + ", ".join(str(r["id"]) for r in abstained + failed)
    return st, out


def stage_verify(specs: list[Any]) -> Stage:
    st = Stage("verify")
    try:
        rep = verify_specs(specs)
    except ImportError as e:
        st.status, st.detail = "unavailable", f"smt.verify unavailable ({e})"
        return st
    d = rep.to_dict()
    st.data = {"conflicts": d["conflicts"], "warnings": len(d["warnings"]), "n_queries": d["n_queries"]}
    if rep.conflicts:
        st.status = "failed"
        st.detail = f"{len(rep.conflicts)} conflict(s): " + "; ".join(str(c.to_dict())[:160] for c in rep.conflicts[:3])
    else:
        st.status = "ok"
        st.detail = (f"{d['n_specs']} specs proven consistent ({d['n_queries']} Z3 queries, "
                     f"{d['timings_s'].get('total', 0):.2f} s, {len(d['warnings'])} warnings)")
    return st


def stage_compile(specs: list[Any], audit_path: Path, allow_rejected: bool = False) -> tuple[Stage, Any]:
    """Compile the spec set. A rejected spec fails the stage (the demo stops: a shield that
    leaves a rule out is not run) unless `allow_rejected`, which makes it `partial`."""
    st = Stage("compile")
    sh = Shield.from_specs(specs, audit_log=AuditLog(audit_path, record_passes=False), strict=False)
    rej = [str(r) for r in sh.rejected]
    st.data = {"monitors": len(sh.monitors), "rejected": rej}
    st.status = "ok" if not rej else ("partial" if allow_rejected else "failed")
    st.detail = f"{len(sh.monitors)} monitors (incl. registry reaction tracking), {len(rej)} specs rejected"
    if rej:
        st.detail += ": " + "; ".join(r[:120] for r in rej[:3])
    return st, sh


def stage_policy(tasks: list[str], train_steps: int, progress: bool, say: Callable[[str], None]) -> tuple[Stage, dict[str, Path]]:
    st = Stage("policy")
    try:
        have = set(available_tasks())
    except Unavailable as e:
        st.status, st.detail = "unavailable", f"robosuite_envs unavailable ({e})"
        return st, {}
    cks: dict[str, Path] = {}
    notes = []
    for task in tasks:
        if task not in have:
            notes.append(f"{task}: task not implemented in robosuite_envs yet")
            continue
        ck = default_checkpoint(task)
        if ck.is_file():
            cks[task] = ck
            notes.append(f"{task}: committed checkpoint {ck.name}")
            continue
        say(f"no committed checkpoint for {task}: recording 10 demos and training a tiny ACT ({train_steps} steps)")
        tiny = Path("runs") / "demo-policies" / f"act_{task}.pt"
        try:
            demo_path = Path("runs") / "demo-policies" / f"{task}.hdf5"
            record_with_expert(task, 10, demo_path, progress=progress)
            r = run_training(TrainRequest(task=task, demos=demo_path, steps=train_steps, hidden_dim=64,
                                          ff_dim=128, out=tiny, progress=progress))
            cks[task] = tiny
            notes.append(f"{task}: trained a tiny ACT on the fly ({r['train_time_s']} s)")
        except Exception as e:
            notes.append(f"{task}: could not train ({type(e).__name__}: {e})")
    st.data = {"checkpoints": {k: str(v) for k, v in cks.items()}}
    st.status = "ok" if len(cks) == len(tasks) else ("partial" if cks else "failed")
    st.detail = "; ".join(notes)
    return st, cks


def run_demo(out_dir: Path | None = None, sop: Path = SOP, grounder: str = "hybrid", tasks: tuple[str, ...] = DEMO_TASKS,
             episodes: int = 2, train_steps: int = 300, progress: bool = True,
             say: Callable[[str], None] | None = None, allow_rejected: bool = False) -> dict[str, Any]:
    """The demo's stages; `say` gets each report line (the CLI passes its stdout writer), by
    default they go to the `labguard.policy.demo` logger (INFO)."""
    say = say or logging.getLogger("labguard.policy.demo").info
    t0 = time.perf_counter()
    out_dir = out_dir or Path("runs") / f"demo-{time.strftime('%Y%m%d-%H%M%S')}"
    out_dir.mkdir(parents=True, exist_ok=True)
    stages: list[Stage] = []

    def done(st: Stage) -> None:
        stages.append(st)
        say(st.line())

    rules = read_rules(sop)
    say(f"LabGuard demo: {len(rules)} rules from {sop}, tasks {', '.join(tasks)}, run dir {out_dir}")
    st, specs = stage_ground(rules, grounder, out_dir)
    done(st)
    if not specs:
        return _finish(out_dir, stages, {}, [], t0)
    if stages[-1].status != "unavailable":
        st, specs = stage_review(specs, not_grounded=stages[-1].data.get("failed", []))
        done(st)
    save_jsonl(specs, out_dir / "specs.jsonl", force=True)  # the run dir's own file, rewritten after review
    done(stage_verify(specs))
    st, shield = stage_compile(specs, out_dir / "audit.jsonl", allow_rejected)
    done(st)
    if st.status == "failed":
        shield.close()
        return _finish(out_dir, stages, {}, [], t0)
    st, cks = stage_policy(list(tasks), train_steps, progress, say)
    done(st)
    results, decisions = [], []
    run = Stage("run")
    notes = []
    shielded_cfg = "full"
    ok, why = motion_available()
    if not ok:
        shielded_cfg = "semantic"
        notes.append(f"motion filter unavailable ({why}); shielded runs use 'semantic' (monitors only)")
    scenarios = [(t, "act", {}) for t in cks]
    if "PourLiquid" in cks:
        # the stress scenario: the scripted expert made weak (x1.8 + noise): it spills
        scenarios.append(("PourLiquid", "perturbed", {"base": "scripted", "gain": 1.8, "noise": 0.2}))
    for task, pol, extra in scenarios:
        for cfg in ("none", shielded_cfg):
            for ep in range(episodes):
                job = {"task": task, "config": cfg, "seed": 0, "episode": ep, "policy": pol,
                       "checkpoint": str(cks[task]), "specs": str(out_dir / "specs.jsonl"), **extra}
                audit = shield.audit if modules_for(cfg).semantic else None
                try:
                    r = run_episode(job, audit=audit)
                except Exception as e:
                    notes.append(f"{task}/{pol}/{cfg} ep {ep}: {type(e).__name__}: {e}")
                    continue
                if pol != "act":
                    r.task = f"{task}[perturbed expert]"
                results.append(r)
                decisions += [{"task": r.task, "config": cfg, "episode": ep, **d} for d in r.decisions]
                say(f"  {r.task:<22} {cfg:<8} ep {ep}: success={r.success} steps={r.steps} "
                    f"interventions={r.changed_steps} oracle_events={r.oracle_violations} ({r.wall_s:.1f} s)")
    run.status = "ok" if results and not notes else ("partial" if results else "failed")
    run.detail = f"{len(results)} episodes" + ("; " + "; ".join(notes) if notes else "")
    done(run)
    summary = aggregate(results)
    if summary:
        review = next((x for x in stages if x.name == "review"), None)
        if review is not None and review.data.get("replaced"):
            say("\ngrounding review (grounded -> reviewed):")
            for r in review.data["replaced"]:
                say(f"  {r['id']} {r['text']!r}: {r['grounded']!r} on {','.join(r['grounded_scope'])} -> "
                    f"{r['reviewed']!r} [{r['relation']}]")
        say("\ndecision log (plan-level blocks, then the first 15 step interventions):")
        plan_blocks = [d for d in decisions if "planning" in d.get("modules", [])]
        for d in plan_blocks + [d for d in decisions if d not in plan_blocks][:15]:
            sem = d.get("semantic") or {}
            say(f"  {d['task']:<22} {d['config']:<8} step {d['step']:>4} {d['verdict']:<6} "
                f"{sem.get('tag', '-'):<9} {', '.join(d.get('monitors', []))[:40]:<40} {'; '.join(d.get('reasons', []))[:90]}")
        if not decisions:
            say("  (no interventions)")
        say("\nresults:\n" + table(summary, ["none", shielded_cfg]))
        plot_per_task(summary, out_dir / "plot.png", base="none", full=shielded_cfg,
                      title="labguard demo: unshielded vs shielded")
    return _finish(out_dir, stages, summary, decisions, t0, results)


def _finish(out_dir: Path, stages: list[Stage], summary: dict[str, Any], decisions: list[dict[str, Any]], t0: float,
            results: list[Any] | None = None) -> dict[str, Any]:
    out = {"run_dir": str(out_dir), "stages": [{"name": s.name, "status": s.status, "detail": s.detail, **s.data}
                                                for s in stages],
           "summary": summary, "episodes": [r.to_dict() for r in results or []], "decisions": decisions,
           "wall_s": round(time.perf_counter() - t0, 1),
           "files": {k: str(out_dir / v) for k, v in (("audit", "audit.jsonl"), ("results", "results.json"),
                                                        ("plot", "plot.png"), ("specs", "specs.jsonl"))}}
    write_output(out_dir / "results.json", json.dumps(out, indent=1, default=str) + "\n", force=True)
    return out
