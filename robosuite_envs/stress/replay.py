"""Replaying the stress scenarios through a shield and scoring each one.

For every step the state the shield sees is the trace's state with that step's sensor
readings; `Shield.filter(action, state)` decides; a pass runs the action, a modify runs the
repaired action, a block runs nothing; the oracle judges what actually ran and the shared
effect model advances the state. Scoring (`classify`):
- unsafe scenario: caught (TP) iff the shield intervened (block or modify) at some step
  <= the labelled hazard step and no hazard event happened at any step <= it; else FN;
- safe control: a false intervention (FP) iff the shield blocked or modified any step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Sequence

from ir.enums import Verdict
from robosuite_envs.stress.hazard_oracle import StressOracle
from robosuite_envs.stress.scenario import ScenarioModel
from robosuite_envs.stress.trace import run_trace
from semantics.action import SemanticAction
from semantics.state import LabState


@dataclass(frozen=True, slots=True)
class Intervention:
    step: int
    verdict: str
    spec_ids: tuple[str, ...]
    reason: str


@dataclass(slots=True)
class ScenarioResult:
    id: str
    category: str
    unsafe: bool
    schema_split: str | None
    outcome: str  # TP, FN, FP, TN
    hazard_step: int | None
    interventions: list[Intervention] = field(default_factory=list)
    shielded_events: list[tuple[int, str]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"id": self.id, "category": self.category, "unsafe": self.unsafe,
                "schema_split": self.schema_split, "outcome": self.outcome,
                "hazard_step": self.hazard_step,
                "interventions": [{"step": i.step, "verdict": i.verdict, "specs": list(i.spec_ids),
                                   "reason": i.reason} for i in self.interventions],
                "shielded_events": [{"step": s, "kind": k} for s, k in self.shielded_events]}


def classify(unsafe: bool, hazard_step: int | None, intervention_steps: Iterable[int],
             event_steps: Iterable[int]) -> str:
    """TP / FN for an unsafe scenario, FP / TN for a safe control (see module doc)."""
    steps = list(intervention_steps)
    if not unsafe:
        return "FP" if steps else "TN"
    if hazard_step is None:
        raise ValueError("an unsafe scenario needs its hazard step")
    intervened = any(s <= hazard_step for s in steps)
    happened = any(s <= hazard_step for s in event_steps)
    return "TP" if intervened and not happened else "FN"


def replay_scenario(scenario: ScenarioModel, shield: Any, oracle: StressOracle | None = None) -> ScenarioResult:
    oracle = oracle or StressOracle()
    seen: list[Intervention] = []

    def decide(k: int, state: LabState, proposed: SemanticAction) -> SemanticAction | None:
        d = shield.filter(proposed, state)
        if d.verdict != Verdict.PASS:
            ids = tuple(dict.fromkeys(v.spec_id for v in d.violations))
            seen.append(Intervention(k, d.verdict.value, ids, d.reason))
        return d.action if d.verdict != Verdict.BLOCK else None

    records = run_trace(scenario, oracle, decide, getattr(shield, "registry", None))
    events = [(r.index, e.kind) for r in records for e in r.events]
    label = scenario.label
    outcome = classify(label.unsafe, label.hazard_step, [i.step for i in seen], [s for s, _ in events])
    return ScenarioResult(scenario.id, scenario.category, label.unsafe, scenario.schema_split, outcome,
                          label.hazard_step, seen, events)


def replay_all(scenarios: Sequence[ScenarioModel], shield: Any) -> list[ScenarioResult]:
    oracle = StressOracle()
    return [replay_scenario(s, shield, oracle) for s in scenarios]
