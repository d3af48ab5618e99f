"""Vacuity: a predicate no state satisfies (alone, under the background theory) is a conflict
of its own for an enforcing monitor (every action of its scope would be stopped), a warning
for a `log` monitor (it would log on every action).

Run after `joint`: a monitor in a satisfiable joint check is satisfiable, and its meaning
implies its predicate, so only the members of singleton cores and the log monitors (in no
joint check) need a check of their own (`suspects`)."""

from __future__ import annotations

import z3

from ..groups import components
from .context import VerifyContext
from .findings import Conflict, VerifyWarning


def suspects(ctx: VerifyContext) -> set[int]:
    """Members of singleton cores, and the log monitors."""
    ids = {c.spec_ids[0] for c in ctx.report.conflicts if c.kind == "joint_unsat"
           and len(c.spec_ids) == 1}
    return {i for i, it in enumerate(ctx.items) if it.id in ids or not it.enforcing}


def _report_vacuous(ctx: VerifyContext, i: int) -> None:
    it = ctx.items[i]
    ctx.vacuous.add(i)
    if not it.enforcing:
        ctx.report.warnings.append(VerifyWarning(
            "vacuous_log", it.id, "no state satisfies this log monitor's predicate: "
            "it would log on every action of its scope"))
        return
    ctx.report.conflicts.append(Conflict(
        "vacuous", [it.id], list(it.scope),
        f"no state satisfies {it.id}: every {'/'.join(it.scope)} action "
        f"would be {'blocked' if it.intervention == 'block' else 'unrepairable'}"))


def run_vacuity(ctx: VerifyContext, only: set[int] | None = None) -> None:
    """Check the bare predicates of `only` (all when None) for satisfiability; a vacuous
    member's singleton joint conflict is replaced by its vacuity finding."""
    with ctx.phase("vacuity"):
        idx = sorted(range(len(ctx.items)) if only is None else only)
        comps = components([ctx.items[i].low.keys for i in idx], ctx.vocab)
        for comp in ([idx[j] for j in c] for c in comps):
            gs = ctx.solver(comp)
            for local, i in enumerate(comp):
                res = ctx.check(gs, [local])
                if res == z3.unsat:
                    _report_vacuous(ctx, i)
                elif res == z3.unknown:
                    ctx.report.unknown.append(f"satisfiability of {ctx.items[i].id}: {gs.reason_unknown()}")
        dropped = {ctx.items[i].id for i in ctx.vacuous}
        ctx.report.conflicts = [c for c in ctx.report.conflicts
                                if not (c.kind == "joint_unsat" and len(c.spec_ids) == 1
                                        and c.spec_ids[0] in dropped)]
