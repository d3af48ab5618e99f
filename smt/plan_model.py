"""The plan file (`labguard verify SPECS --plan PLAN.yaml`): initial state, steps, free
ranges and named unsafe variants, validated through pydantic edge models (yaml.safe_load,
size limit). See docs/smt.md for the format and smt.plan for what is checked."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ir.infile import InputError, read_capped
from ir.strict_load import StrictLoadError, loads_yaml
from semantics.action import SemanticAction
from semantics.state_io import state_from_dict

MAX_PLAN_BYTES = 1024 * 1024
MAX_STEPS = 200


class PlanError(ValueError):
    """A plan file that cannot be used (one-line reason)."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Range(_Strict):
    min: float | None = None
    max: float | None = None


class VariantModel(_Strict):
    name: str = Field(max_length=200)
    description: str = Field(default="", max_length=2000)
    steps: list[dict[str, Any]] | None = Field(default=None, max_length=MAX_STEPS)
    set: dict[int, dict[str, Any]] = Field(default_factory=dict)
    swap: list[tuple[int, int]] = Field(default_factory=list)
    drop: list[int] = Field(default_factory=list)
    expect_block_at: int = Field(ge=0)
    expect: Literal["block", "intervene"] = "block"


class PlanModel(_Strict):
    name: str = Field(default="plan", max_length=200)
    description: str = Field(default="", max_length=2000)
    initial_state: dict[str, Any]
    free: dict[str, Range | None] = Field(default_factory=dict)
    steps: list[dict[str, Any]] = Field(min_length=1, max_length=MAX_STEPS)
    unsafe_variants: list[VariantModel] = Field(default_factory=list, max_length=100)


@dataclass
class Plan:
    """A validated plan: initial LabState, actions, free ranges, variants."""

    name: str
    state: Any  # semantics.state.LabState
    steps: list[Any]  # semantics.action.SemanticAction
    free: dict[str, Range]
    variants: list[tuple[VariantModel, list[Any]]]

    def step_producers(self) -> dict[str, set[str]]:
        """step name -> tags of the actions (plan and variants) that complete it."""
        out: dict[str, set[str]] = {}
        for a in self.steps + [a for _, st in self.variants for a in st]:
            if a.step:
                out.setdefault(a.step, set()).add(a.tag.value)
        return out


def _actions(raw: list[dict[str, Any]], where: str) -> list[Any]:
    out = []
    for i, d in enumerate(raw):
        try:
            out.append(SemanticAction.from_dict(d))
        except ValueError as e:
            raise PlanError(f"{where} step {i}: {e}") from None
    return out


def _variant_steps(base: list[dict[str, Any]], v: VariantModel) -> list[dict[str, Any]]:
    steps = [dict(s) for s in (v.steps if v.steps is not None else base)]
    for i, over in v.set.items():
        if not 0 <= i < len(steps):
            raise PlanError(f"variant {v.name!r}: set index {i} out of range")
        steps[i].update(over)
    for i, j in v.swap:
        if not (0 <= i < len(steps) and 0 <= j < len(steps)):
            raise PlanError(f"variant {v.name!r}: swap ({i}, {j}) out of range")
        steps[i], steps[j] = steps[j], steps[i]
    for i in sorted(set(v.drop), reverse=True):
        if not 0 <= i < len(steps):
            raise PlanError(f"variant {v.name!r}: drop index {i} out of range")
        del steps[i]
    if v.expect_block_at >= len(steps):
        raise PlanError(f"variant {v.name!r}: expect_block_at {v.expect_block_at} is past its "
                        f"{len(steps)} steps")
    return steps


def plan_from_dict(data: Any) -> Plan:
    try:
        m = PlanModel.model_validate(data)
    except ValidationError as e:
        err = e.errors()[0]
        loc = ".".join(str(p) for p in err["loc"]) or "plan"
        raise PlanError(f"invalid plan at {loc}: {err['msg']}") from None
    try:
        state = state_from_dict(m.initial_state)
    except ValueError as e:
        raise PlanError(f"initial_state: {e}") from None
    steps = _actions(m.steps, "plan")
    variants = [(v, _actions(_variant_steps(m.steps, v), f"variant {v.name!r}"))
                for v in m.unsafe_variants]
    free = {k: (r or Range()) for k, r in m.free.items()}
    return Plan(m.name, state, steps, free, variants)


def load_plan(path: str | Path) -> Plan:
    """Read a plan YAML/JSON file (yaml.safe_load, size-limited)."""
    try:
        raw = read_capped(path, MAX_PLAN_BYTES)  # regular file only, never more than the limit
    except InputError as e:
        raise PlanError(str(e)) from None
    try:
        data = loads_yaml(raw.decode("utf-8"))
    except StrictLoadError as e:
        raise PlanError(f"{path}: {e}") from None
    except (yaml.YAMLError, UnicodeDecodeError) as e:
        raise PlanError(f"{path}: not YAML/JSON ({type(e).__name__})") from None
    if not isinstance(data, dict):
        raise PlanError(f"{path}: a plan must be a mapping")
    return plan_from_dict(data)
