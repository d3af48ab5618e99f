"""`labguard compile`, `labguard check`, `labguard bench filter`: the runtime shield."""

from __future__ import annotations

import json
from typing import Any

import typer

from labguard_cli.apps import app, bench_app
from labguard_cli.common import JSON_OPTION, SPECS_ARGUMENT, BadInput, emit, guarded
from labguard_cli.inputs import lab_signature, load_action, load_specs, load_state, open_audit_log, rejected_or_fail
from ir.enums import Verdict

ALLOW_REJECTED_OPTION = typer.Option(
    False, "--allow-rejected",
    help="run even when some specs do not compile (they are NOT enforced); default: exit 2")


def _compile_human(o: dict[str, Any]) -> str:
    lines = [f"compiled {o['compiled']} monitor(s), rejected {o['rejected']}"]
    for t, n in o["by_type"].items():
        lines.append(f"  {t:<26} {n}")
    for r in o["rejections"]:
        lines.append(f"rejected {r['spec_id']}: {r['reason']}")
    return "\n".join(lines)


def _check_human(d: dict[str, Any]) -> str:
    lines = [f"verdict: {d['verdict'].upper()}" + (f"  ({d['reason']})" if d["reason"] else "")]
    if d["verdict"] == "modify" and d["action"] is not None:
        lines.append("execute: " + json.dumps({k: v for k, v in d["action"].items() if v is not None}))
    for v in d["violations"]:
        lines.append(f"  [{v['severity']}/{v['intervention']}] {v['message']}")
        vals = ", ".join(f"{k}={v2}" for k, v2 in v["values"].items())
        if vals:
            lines.append(f"      values: {vals}")
        if v.get("repair"):
            lines.append(f"      repair: {v['repair']}")
    lines.append(f"monitors checked: {d['monitors_checked']}, time: {d['elapsed_us']:.1f} us")
    return "\n".join(lines)


@app.command("compile")
@guarded
def compile_cmd(
    specs: str = SPECS_ARGUMENT,
    state: str = typer.Option(None, "--state", help="lab config whose extra_terms extend the signature"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Compile specs into monitors: a summary per type and every rejection with its reason
    (exit 1 when any spec is rejected)."""
    from shield.compiler import compile_specs  # lazy: the numpy/pydantic stack

    signature = lab_signature(state) if state else None
    report = compile_specs(load_specs(specs), signature=signature)
    out = report.summary()
    if as_json:
        out["monitors"] = [m.to_dict() for m in report.monitors]
    emit(out, as_json, _compile_human)
    return 1 if report.rejected else 0


@app.command("check")
@guarded
def check_cmd(
    specs: str = SPECS_ARGUMENT,
    state: str = typer.Option(..., "--state", help="lab state (YAML or JSON)"),
    action: str = typer.Option(..., "--action", help="proposed action (JSON)"),
    audit_log: str = typer.Option(None, "--audit-log", help="append the decision to this JSONL audit log"),
    no_reaction: bool = typer.Option(False, "--no-reaction-tracking",
                                     help="leave out the registry-driven reaction-hazard monitor"),
    allow_rejected: bool = ALLOW_REJECTED_OPTION,
    as_json: bool = JSON_OPTION,
) -> int:
    """One decision on one proposed action: exit 0 pass/modify, 1 block, 2 bad input
    (a spec that does not compile is bad input unless --allow-rejected)."""
    from shield.shield import Shield  # lazy: the numpy/pydantic stack

    lab = load_state(state)
    act = load_action(action)
    spec_list = load_specs(specs)
    try:
        signature = lab.signature()
    except ValueError as e:
        raise BadInput(f"{state}: {e}") from None
    shield = Shield.from_specs(spec_list, signature=signature, strict=False,
                               reaction_tracking=not no_reaction)
    rejected = rejected_or_fail(shield.rejected, specs, allow_rejected, as_json)
    if audit_log:
        shield.audit = open_audit_log(audit_log)
    try:
        d = shield.filter(act, lab)
    finally:
        shield.close()
    out = d.to_dict()
    if rejected:
        out["rejected_specs"] = rejected
    emit(out, as_json, _check_human)
    if rejected and not as_json:
        typer.echo(f"warning: {len(rejected)} spec(s) rejected and not enforced "
                   f"(--allow-rejected; run labguard compile {specs})", err=True)
    return 1 if d.verdict is Verdict.BLOCK else 0


@app.command("effects")
@guarded
def effects_cmd(as_json: bool = JSON_OPTION) -> int:
    """The effect model: each tag's (and device's) update rules, target := expression over
    the pre-state (docs/effects.md)."""
    from semantics.effects import EFFECTS, EQUIPMENT_EFFECTS, describe  # lazy: the numpy/pydantic stack

    out = {"effects": {t.value: describe(u) for t, u in EFFECTS.items()},
           "equipment_effects": {f"{t.value}:{eq}": describe(u) for (t, eq), u in EQUIPMENT_EFFECTS.items()}}

    def human(o: dict[str, Any]) -> str:
        lines = []
        for group in ("effects", "equipment_effects"):
            for name, ups in o[group].items():
                body = "; ".join(f"{u['target']} := {u['expr']}" + ("" if u["required"] else " (optional)")
                                 for u in ups) or "(no term changes)"
                lines.append(f"{name:<22} {body}")
        return "\n".join(lines)

    emit(out, as_json, human)
    return 0


@bench_app.command("filter")
@guarded
def bench_filter_cmd(
    calls: int = typer.Option(4000, "--calls", min=100, max=1_000_000, help="timed calls per size"),
    sizes: str = typer.Option("10,100,1000", "--sizes", help="monitor counts, comma-separated"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Latency of Shield.filter at 10/100/1000 monitors (median, p99) beside the naive
    evaluate-everything baseline, measured in one run."""
    from shield.timing import bench_filter, format_table  # lazy: the numpy/pydantic stack

    try:
        ns = tuple(int(s) for s in sizes.split(",") if s.strip())
    except ValueError:
        raise BadInput(f"--sizes must be integers separated by commas, got {sizes!r}") from None
    if not ns or any(n < 1 or n > 20000 for n in ns):
        raise BadInput("--sizes must be between 1 and 20000")
    res = bench_filter(ns, calls)
    emit(res, as_json, format_table)
    return 0
