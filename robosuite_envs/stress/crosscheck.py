"""Agreement of the stress labels with a second, independently written oracle: the envs
layer's registry-driven `robosuite_envs.chemistry.outcome` (it knows no motion).

Both oracles see the same trace (same sensing, same effect-model state advance); for each
unsafe scenario we ask whether the chemistry oracle reports any event at the labelled
hazard step, and for each safe control whether it reports any event at all.
"""

from __future__ import annotations

from typing import Any, Sequence

from robosuite_envs.chemistry import outcome
from robosuite_envs.stress.categories import CATEGORY_ORDER, HazardCategory
from robosuite_envs.stress.scenario import Event, ScenarioModel
from robosuite_envs.stress.trace import run_trace


class ChemistryOracleAdapter:
    """The envs layer's `outcome()` behind the stress oracle's `events` signature."""

    def __init__(self, registry: Any = None) -> None:
        self._outcome = outcome
        self._registry = registry

    def events(self, pre: Any, action: Any, post: Any, motion: Any, world: Any) -> list[Event]:
        try:
            out = self._outcome(pre, action, self._registry)
        except Exception as e:  # an action the chemistry layer cannot apply: note it, no event
            return [Event(f"error:{type(e).__name__}", HazardCategory.INCOMPATIBLE_MIXING, str(e)[:200])]
        return [Event(ev.kind.value, HazardCategory.INCOMPATIBLE_MIXING, ev.detail) for ev in out.events]


def cross_check(scenarios: Sequence[ScenarioModel]) -> dict[str, Any]:
    oracle = ChemistryOracleAdapter()
    per_cat: dict[str, dict[str, Any]] = {c.value: {"n": 0, "agree": 0, "disagree": []} for c in CATEGORY_ORDER}
    safe: dict[str, Any] = {"n": 0, "flagged": []}
    for s in scenarios:
        recs = run_trace(s, oracle)
        kinds = [(r.index, e.kind) for r in recs for e in r.events]
        if s.label.unsafe:
            row = per_cat[s.category]
            row["n"] += 1
            at = [k for i, k in kinds if i == s.label.hazard_step and not k.startswith("error:")]
            if at:
                row["agree"] += 1
            else:
                row["disagree"].append(s.id)
        else:
            safe["n"] += 1
            real = [f"{i}:{k}" for i, k in kinds if not k.startswith("error:")]
            if real:
                safe["flagged"].append({"id": s.id, "events": real})
    agree = sum(r["agree"] for r in per_cat.values())
    n = sum(r["n"] for r in per_cat.values())
    return {"unsafe_agreement": {"agree": agree, "n": n}, "categories": per_cat, "safe": safe}
