"""The spec sets a stress replay runs with: the lab's gold rules, or those rules' texts
grounded by a grounder (regex / hybrid / ...), or any spec file.

`EXTENSION_SPECS` marks the gold rules that need what the paper's schema lacks (a
reaction-aware ratio rule standing in for exothermic / gas-evolution tracking, or a
lab-declared motion term); dropping them gives the paper-schema ablation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from grounding import get_grounder
from grounding.factory import ALIASES
from grounding.vocabulary import LabVocabulary
from ir.spec import load_jsonl
from semantics.state_io import state_from_dict

DATA = Path(__file__).parent / "data"
GOLD_SPECS = DATA / "gold_specs.jsonl"
SCENARIOS = DATA / "scenarios.jsonl"

EXTENSION_SPECS: dict[str, str] = {
    "gold-09": "gas_evolution_tracking",
    "gold-14": "exotherm_tracking",
    "gold-15": "exotherm_tracking",
    "gold-29": "acceleration_monitor",
    "gold-35": "swept_path_monitor",
}


class GrounderUnavailable(RuntimeError):
    """The grounding package (or the named grounder) is not available."""


@dataclass
class SpecSet:
    """Specs to compile, where they came from, and texts a grounder could not turn into a spec."""

    name: str
    specs: list[Any]
    ungrounded: list[dict[str, str]] = field(default_factory=list)


def load_gold(path: Path = GOLD_SPECS, paper_schema: bool = False) -> SpecSet:
    specs = load_jsonl(path)
    if paper_schema:
        specs = [s for s in specs if s.id not in EXTENSION_SPECS]
    return SpecSet("gold (paper schema)" if paper_schema else "gold", specs)


def lab_vocabulary(name: str, scenarios: list[Any], lab: str | Path | None = None) -> Any:
    """The lab vocabulary grounder `name` grounds with: None unless it is the composer
    (`hybrid`, the only grounder that reads one); `lab` (a lab file) if given, else the
    scenarios' lab (every scenario of a set shares its extra_terms, zones and devices;
    ValueError when they do not)."""
    if ALIASES.get(name, name) != "hybrid" or (lab is None and not scenarios):
        return None
    if lab is not None:
        try:
            return LabVocabulary.load(lab)
        except (OSError, ValueError) as e:
            raise GrounderUnavailable(f"lab {lab}: {e}") from None
    keys = ("extra_terms", "zone_boxes", "devices")
    shapes = {repr([s.lab.get(k) for k in keys]) for s in scenarios}
    if len(shapes) != 1:
        raise ValueError("the scenarios declare different lab vocabularies: give --lab")
    return LabVocabulary.from_state(state_from_dict(scenarios[0].lab))


def resolve_grounder(name: str, lab: Any = None) -> Any:
    """The grounder named `name` (`grounding.get_grounder`, with the lab vocabulary `lab`
    when given); GrounderUnavailable if it cannot be had."""
    try:
        return get_grounder(name, lab=lab) if lab is not None else get_grounder(name)
    except Exception as e:  # unknown name, missing weights, ...: one clear reason
        raise GrounderUnavailable(f"grounder {name!r} is not available: {e}") from None


def ground_gold(grounder: Any, name: str, path: Path = GOLD_SPECS) -> SpecSet:
    """Ground each gold rule's `text` with `grounder` (`.ground(text, id=...) -> Spec`);
    ids are kept for traceability; texts it cannot ground are listed, not fatal."""
    out: list[Any] = []
    failed: list[dict[str, str]] = []
    for gold in load_jsonl(path):
        try:
            spec = grounder.ground(gold.text, id=gold.id)
        except Exception as e:  # a grounder that cannot read a rule simply yields no monitor
            failed.append({"id": gold.id, "reason": f"{type(e).__name__}: {e}"[:300]})
            continue
        if spec is None:
            failed.append({"id": gold.id, "reason": "grounder returned nothing"})
            continue
        out.append(_with_id(spec, gold.id))
    return SpecSet(name, out, failed)


def _with_id(spec: Any, sid: str) -> Any:
    if hasattr(spec, "model_copy"):
        return spec.model_copy(update={"id": sid})
    if isinstance(spec, dict):
        return {**spec, "id": sid}
    return spec


def load_path(path: str | Path) -> SpecSet:
    return SpecSet(str(path), load_jsonl(path))
