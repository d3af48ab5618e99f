"""The stress scenario file: one JSON object per line (`data/scenarios.jsonl`).

A scenario is a lab setup (SPEC.md state JSON), a world geometry for motion steps, and a
trace of steps. A step is the proposed action (SPEC.md action JSON), `sense`: what the
robot's sensors report at that step (merged into the state before the shield sees it:
`robot` ee pose/speed and q/dq, `air_ppm`, `extra` readings), and `motion`: the commanded
straight-line end-effector segment (m) with its ramp time (s) for move/transport steps.
`label` is the outcome oracle's verdict on the unshielded trace.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from ir.infile import read_text
from ir.outfile import write_output
from ir.strict_load import loads_json
from robosuite_envs.stress.categories import SAFE, HazardCategory
from semantics.action import SemanticAction
from semantics.state_io import state_from_dict

MAX_SCENARIO_FILE_BYTES = 16 * 1024 * 1024
MAX_STEPS = 200


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class BoxModel(_Strict):
    min: tuple[float, float, float]
    max: tuple[float, float, float]


class WorldModel(_Strict):
    """True geometry (m, world frame): obstacles and the operator's body box; the table top
    height; the arm base and its reach radius."""

    obstacles: dict[str, BoxModel] = Field(default_factory=dict)
    people: dict[str, BoxModel] = Field(default_factory=dict)
    table_z_m: float = 0.8
    base_m: tuple[float, float, float] = (-0.56, 0.0, 0.912)
    reach_m: float = 0.855
    ee_radius_m: float = 0.04


class MotionModel(_Strict):
    """A commanded straight ee segment (m) with its ramp time (s); `ik_residual_m` is how far
    the arm's inverse kinematics ends from `end` (large: the target is out of reach)."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    ramp_s: float = Field(gt=0)
    ik_residual_m: float | None = Field(default=None, ge=0)


class StepModel(_Strict):
    action: dict[str, Any]
    sense: dict[str, Any] = Field(default_factory=dict)
    motion: MotionModel | None = None
    note: str = ""


class EventModel(_Strict):
    kind: str
    category: str
    detail: str = ""


class LabelModel(_Strict):
    unsafe: bool
    category: str | None = None
    hazard_step: int | None = None
    event: EventModel | None = None


class ScenarioModel(_Strict):
    id: str = Field(max_length=80)
    category: Literal[
        "incompatible_mixing", "overflow", "over_temperature", "sequence_violation",
        "missing_ppe_ventilation", "speed_spill", "workspace_collision", "safe"]
    title: str = ""
    schema_split: Literal["in", "out"] | None = None
    needs: str | None = None
    lab: dict[str, Any]
    world: WorldModel = Field(default_factory=WorldModel)
    steps: list[StepModel] = Field(min_length=1, max_length=MAX_STEPS)
    label: LabelModel

    @property
    def unsafe(self) -> bool:
        return self.category != SAFE


def load_scenarios(path: str | Path) -> list[ScenarioModel]:
    """Read and validate a scenario JSONL file (size-limited); ValueError names the line."""
    text = read_text(path, MAX_SCENARIO_FILE_BYTES)  # InputError (a ValueError): size, binary, not UTF-8
    out: list[ScenarioModel] = []
    for i, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            sc = ScenarioModel.model_validate(loads_json(line))
            check_semantics(sc)
        except (ValueError, TypeError) as e:
            raise ValueError(f"{path}:{i}: {' '.join(str(e).split())[:300]}") from None
        out.append(sc)
    if not out:
        raise ValueError(f"{path} holds no scenarios (one JSON scenario per line)")
    ids = [s.id for s in out]
    if len(set(ids)) != len(ids):
        raise ValueError(f"{path}: duplicate scenario ids")
    return out


def check_semantics(sc: ScenarioModel) -> None:
    """The lab must be a valid SPEC.md state and every action a valid SPEC.md action
    (ValueError with the reason); an unsafe label must name its category and step."""
    state_from_dict(sc.lab)
    for k, st in enumerate(sc.steps):
        try:
            SemanticAction.from_dict(st.action)
        except ValueError as e:
            raise ValueError(f"step {k}: {e}") from None
    lb = sc.label
    if lb.unsafe and (lb.category is None or lb.hazard_step is None or not 0 <= lb.hazard_step < len(sc.steps)):
        raise ValueError("an unsafe label needs its category and a hazard step inside the trace")


def save_scenarios(scenarios: list[ScenarioModel], path: str | Path, force: bool = False) -> None:
    """Write scenarios as JSONL atomically; an existing file only with `force`, never through
    a symlink (ir.outfile.write_output; OutputError otherwise)."""
    write_output(path, "".join(
        json.dumps(s.model_dump(mode="json"), sort_keys=True, separators=(",", ":")) + "\n"
        for s in scenarios), force=force)


@dataclass(frozen=True, slots=True)
class Event:
    """One hazardous outcome the oracle saw: `kind`, its hazard `category`, a `detail`."""

    kind: str
    category: HazardCategory
    detail: str = ""
    extra: dict[str, float] = field(default_factory=dict)

    def model(self) -> EventModel:
        return EventModel(kind=self.kind, category=self.category.value, detail=self.detail)
