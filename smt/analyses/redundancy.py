"""Redundancy (a warning): an enforcing monitor implied, on every tag of its scope, by the
other enforcing monitors of that tag (found by `joint`); the warning names a minimal set of
implying spec ids per tag."""

from __future__ import annotations

from .context import VerifyContext
from .findings import VerifyWarning


def run_redundancy(ctx: VerifyContext) -> None:
    for i, it in enumerate(ctx.items):
        if not it.enforcing or i in ctx.vacuous:
            continue
        per_tag = ctx.implied.get(i, {})
        if not it.scope or any(t not in per_tag for t in it.scope):
            continue
        implied_by = {t: ctx.ids(per_tag[t] or []) for t in it.scope}
        ctx.report.warnings.append(VerifyWarning(
            "redundant", it.id, f"{it.id} is implied by other monitors on every tag of its scope",
            implied_by))
