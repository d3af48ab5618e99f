"""Consistency proofs of a monitor set (`labguard verify SPECS.jsonl`).

Enforcing monitors are those with intervention `block` or `modify` (a `log` monitor never
stops an action). Per action tag T, with E_T the enforcing monitors whose scope holds T, the
analyses (one module each under `smt.analyses`, run in this order) are:
- `joint`: some state and action satisfy every predicate of E_T (else no T action can ever
  run); a conflict names a minimal unsatisfiable core of spec ids;
- `vacuity`: a predicate no state satisfies (for a `log` monitor a warning);
- `redundancy` (a warning): a predicate implied, on every tag of its scope, by the other
  enforcing monitors of that tag;
- `repairs`: modify monitors of T that can each be repaired alone in some state but not
  together;
- `sequences`: a cycle in the "must come before" order that `done(step)` atoms impose.
All queries run on small components (smt.groups) with a per-query timeout; an `unknown`
answer is reported as such, never as a proof.
"""

from __future__ import annotations

import time
from typing import Any, Sequence

from ir.predicate import Signature

from .analyses.context import VerifyContext
from .analyses.findings import Conflict, VerifyReport, VerifyWarning
from .analyses.items import build_items
from .analyses.joint import run_joint
from .analyses.redundancy import run_redundancy
from .analyses.repairs import run_repairs
from .analyses.sequences import run_sequences
from .analyses.vacuity import run_vacuity, suspects
from .frame import Frame
from .plan import Plan, check_plan
from .relations import default_registry

DEFAULT_TIMEOUT_MS = 2000


def verify_specs(specs: Sequence[Any], plan: Plan | None = None, signature: Signature | None = None,
                 registry: Any = None, timeout_ms: int = DEFAULT_TIMEOUT_MS,
                 semantics: str = "monitor") -> VerifyReport:
    """Prove a monitor set consistent, or report each conflict with spec ids and a witness.

    `specs`: `ir.spec.Spec` or `ValidatedSpec` objects. `plan`: an `smt.plan.Plan` to check
    for admissibility as well (its report lands in `.plan`). `semantics`: `monitor` (default)
    checks, per tag, what the compiled shield monitor evaluates (`Monitor.meaning(tag)`);
    `predicate` checks the specs' bare predicates. Vacuity is always about the predicate.
    """
    if semantics not in ("monitor", "predicate"):
        raise ValueError(f"semantics must be 'monitor' or 'predicate', not {semantics!r}")
    t0 = time.perf_counter()
    reg = default_registry() if registry is None else registry
    frame = Frame.fresh(signature, reg)
    warnings: list[VerifyWarning] = []
    items = build_items(specs, frame, semantics, warnings)
    report = VerifyReport(len(items), sum(1 for it in items if it.enforcing), semantics=semantics)
    report.warnings.extend(warnings)
    ctx = VerifyContext(items, frame, timeout_ms, report)
    report.timings_s["lowering"] = time.perf_counter() - t0
    run_joint(ctx)
    run_vacuity(ctx, suspects(ctx))
    run_redundancy(ctx)
    run_repairs(ctx)
    run_sequences(ctx, None if plan is None else plan.step_producers())
    if plan is not None:
        with ctx.phase("plan"):
            report.plan = check_plan(specs, plan, signature=signature, registry=reg,
                                     timeout_ms=timeout_ms, semantics=semantics)
    report.timings_s["total"] = time.perf_counter() - t0
    return report


__all__ = ["Conflict", "VerifyWarning", "VerifyReport", "verify_specs"]
