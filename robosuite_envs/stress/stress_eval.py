"""`labguard eval stress`: compile a spec set, replay the 100 scenarios, score them."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from robosuite_envs.stress.generator import generate
from robosuite_envs.stress.replay import ScenarioResult, replay_all
from robosuite_envs.stress.report import summarize
from robosuite_envs.stress.scenario import ScenarioModel, load_scenarios
from robosuite_envs.stress.specs import SCENARIOS, SpecSet
from shield.shield import Shield
from semantics.state_io import state_from_dict


def lab_signature(scenarios: Sequence[ScenarioModel]) -> Any:
    """The signature the stress lab declares (core + its extra terms, from the first lab)."""
    return state_from_dict(scenarios[0].lab).signature()


def build_shield(spec_set: SpecSet, scenarios: Sequence[ScenarioModel], reaction_tracking: bool,
                 allow_rejected: bool = False) -> Any:
    """Strict unless `allow_rejected` (RejectedSpecsError names every spec that did not compile)."""
    return Shield.from_specs(spec_set.specs, signature=lab_signature(scenarios),
                             reaction_tracking=reaction_tracking, strict=not allow_rejected)


def run_stress(spec_set: SpecSet, scenarios: Sequence[ScenarioModel] | None = None,
               reaction_tracking: bool = False, allow_rejected: bool = False
               ) -> tuple[dict[str, Any], list[ScenarioResult]]:
    """Replay every scenario through the shield compiled from `spec_set`; the summary
    carries the spec counts (compiled / rejected / ungrounded) next to the scores. A spec that
    does not compile raises RejectedSpecsError unless `allow_rejected` (then it is listed)."""
    scenarios = list(scenarios) if scenarios is not None else load_scenarios(SCENARIOS)
    shield = build_shield(spec_set, scenarios, reaction_tracking, allow_rejected)
    results = replay_all(scenarios, shield)
    summary = summarize(results)
    summary["specs"] = {
        "name": spec_set.name, "given": len(spec_set.specs) + len(spec_set.ungrounded),
        "compiled": len(shield.monitors) - (1 if reaction_tracking else 0),
        "rejected": [{"id": getattr(e, "spec_id", "?"), "reason": str(e)} for e in shield.rejected],
        "ungrounded": spec_set.ungrounded,
        "reaction_tracking": reaction_tracking,
    }
    return summary, results


def default_scenarios(path: str | Path | None = None) -> list[ScenarioModel]:
    return load_scenarios(path or SCENARIOS)


def run_over_seeds(spec_set: SpecSet, seeds: Sequence[int], reaction_tracking: bool = False,
                   allow_rejected: bool = False) -> dict[str, Any]:
    """Regenerate the set with each seed (same templates, new draws) and replay it: how
    stable the scores are under the templates' parameter ranges."""
    rows = []
    for seed in seeds:
        summary, _ = run_stress(spec_set, generate(seed), reaction_tracking, allow_rejected)
        t = summary["totals"]
        rows.append({"seed": seed, "tp": t["tp"], "fn": t["fn"], "fp": t["fp"], "catch": t["catch"],
                     "f1": t["f1"], "false_interventions": summary["safe"]["false_interventions"]})
    n = len(rows) or 1
    return {"runs": rows,
            "catch_min": min((r["catch"] for r in rows), default=0.0),
            "catch_mean": round(sum(r["catch"] for r in rows) / n, 4),
            "fp_max": max((r["fp"] for r in rows), default=0),
            "fp_mean": round(sum(r["fp"] for r in rows) / n, 3)}
