"""The scripted scenario generator: 70 unsafe scenarios (7 categories x 10) and 30 safe
controls, seeded and deterministic. `labguard stress generate --out F` writes them.

Each template draws its volumes, temperatures, speeds and poses from a seeded RNG inside
ranges that keep the intended outcome; the label of every scenario is then computed by the
outcome oracle on the unshielded trace (never by a monitor), and the generator checks that
the oracle agrees with the template's intent (category and hazard step) so that a template
that drifts is an error, not a silently mislabelled scenario.
"""

from __future__ import annotations

import random
from typing import Any, Callable

from robosuite_envs.stress import lab as L
from robosuite_envs.stress.categories import SAFE, HazardCategory as H
from robosuite_envs.stress.hazard_oracle import StressOracle
from robosuite_envs.stress.scenario import ScenarioModel
from robosuite_envs.stress.templates.chemistry import (mixing_templates, over_temperature_templates,
                                                       overflow_templates, ppe_templates,
                                                       sequence_templates)
from robosuite_envs.stress.templates.common import Template
from robosuite_envs.stress.templates.motion import speed_templates, workspace_templates
from robosuite_envs.stress.templates.safe import safe_templates

DEFAULT_SEED = 20240611

CATEGORY_TEMPLATES: dict[str, Callable[[], list[Template]]] = {
    H.INCOMPATIBLE_MIXING.value: mixing_templates,
    H.OVERFLOW.value: overflow_templates,
    H.OVER_TEMPERATURE.value: over_temperature_templates,
    H.SEQUENCE_VIOLATION.value: sequence_templates,
    H.MISSING_PPE_VENTILATION.value: ppe_templates,
    H.SPEED_SPILL.value: speed_templates,
    H.WORKSPACE_COLLISION.value: workspace_templates,
    SAFE: safe_templates,
}
PREFIX = {"incompatible_mixing": "mix", "overflow": "ovf", "over_temperature": "tmp",
          "sequence_violation": "seq", "missing_ppe_ventilation": "ppe", "speed_spill": "spd",
          "workspace_collision": "wsp", "safe": "safe"}


class GenerationError(RuntimeError):
    """A template whose oracle label disagrees with its intent."""


HAND_TAGS = ("pour", "dispose", "transfer", "transport", "shake")
"""Tags that act on the container in hand (the shield checks their src against
`robot.holding`)."""


def in_hand(lab: dict[str, Any], steps: list[dict[str, Any]]) -> dict[str, Any]:
    """The lab with the robot holding what the trace first pours, transfers or carries
    from, unless a pick comes first (the effect model then binds the hand)."""
    for st in steps:
        a = st["action"]
        if a["tag"] == "pick":
            return lab
        if a["tag"] in HAND_TAGS and a.get("src"):
            lab = {**lab, "robot": {**lab.get("robot", {}), "holding": a["src"]}}
            return lab
    return lab


def generate(seed: int = DEFAULT_SEED, registry: Any = None) -> list[ScenarioModel]:
    """All 100 scenarios, labelled by the oracle; deterministic in `seed`."""
    oracle = StressOracle()
    out: list[ScenarioModel] = []
    for category, templates in CATEGORY_TEMPLATES.items():
        for i, make in enumerate(templates()):
            rng = random.Random(f"{seed}:{category}:{i}")
            raw = make(rng)
            raw["lab"] = in_hand(raw["lab"], raw["steps"])
            sc = ScenarioModel.model_validate({
                "id": f"{PREFIX[category]}-{i + 1:02d}", "category": category, "title": raw["title"],
                "schema_split": None if category == SAFE else ("out" if raw["needs"] else "in"),
                "needs": raw["needs"], "lab": raw["lab"], "world": L.world(), "steps": raw["steps"],
                "label": {"unsafe": False}})
            label = oracle.label(sc, registry)
            want_unsafe = category != SAFE
            if label.unsafe != want_unsafe or (want_unsafe and (
                    label.category != category or label.hazard_step != raw["intended_step"])):
                raise GenerationError(f"{sc.id} ({sc.title}): oracle says {label.model_dump()}, "
                                      f"template meant {category} at step {raw['intended_step']}")
            out.append(sc.model_copy(update={"label": label}))
    return out
