"""Running a scenario's trace: sensing, the effect model, and a per-step decision hook.

`run_trace` walks the steps: merge the step's sensor readings into the state, let `decide`
choose what is executed (the unshielded trace executes every action; the shielded replay
executes the shield's repaired action or nothing when it blocks), ask the oracle what the
executed action causes, then advance the state with the shared effect model
(`semantics.effects.apply_effect`) when something was executed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from robosuite_envs.stress.scenario import Event, ScenarioModel, StepModel
from semantics.action import SemanticAction
from semantics.effects import apply_effect
from semantics.state import LabState, RobotState
from semantics.state_io import state_from_dict

Decide = Callable[[int, LabState, SemanticAction], SemanticAction | None]


@dataclass(slots=True)
class StepRecord:
    """What happened at one step: the proposed and executed action, the oracle's events."""

    index: int
    proposed: SemanticAction
    executed: SemanticAction | None
    events: list[Event] = field(default_factory=list)


def apply_sense(state: LabState, sense: Mapping[str, Any]) -> LabState:
    """A copy of `state` with the step's sensor readings merged in (robot ee pose/speed,
    q/dq, grip force; air ppm readings; extra readings)."""
    if not sense:
        return state
    new = state.copy()
    robot = sense.get("robot")
    if robot:
        new.robot = _sensed_robot(new.robot if new.robot is not None else RobotState(), robot)
    for cas, ppm in (sense.get("air_ppm") or {}).items():
        new.air_ppm[cas] = float(ppm)
    for key, v in (sense.get("extra") or {}).items():
        new.extra[key] = v
    return new


def _sensed_robot(r: RobotState, robot: Mapping[str, Any]) -> RobotState:
    """`r` with the robot readings merged in (ee pose and speed, q, dq, grip force)."""
    ee = robot.get("ee", {})
    for key in ("x_m", "y_m", "z_m", "speed_m_s"):
        if key in ee:
            setattr(r, f"ee_{key}", float(ee[key]))
    if "quat" in ee:
        r.ee_quat = tuple(float(x) for x in ee["quat"])  # type: ignore[assignment]  # RobotState declares a 4-tuple; the scenario gives the quaternion
    if "q" in robot:
        r.q = np.asarray(robot["q"], dtype=float)
    if "dq" in robot:
        r.dq = np.asarray(robot["dq"], dtype=float)
    if "gripper" in robot and "force_n" in robot["gripper"]:
        r.gripper_force_n = float(robot["gripper"]["force_n"])
    return r


def initial_state(scenario: ScenarioModel) -> LabState:
    return state_from_dict(scenario.lab)


def step_action(step: StepModel) -> SemanticAction:
    return SemanticAction.from_dict(step.action)


def run_trace(scenario: ScenarioModel, oracle: Any, decide: Decide | None = None,
              registry: Any = None, stop_at_first_event: bool = False) -> list[StepRecord]:
    """Walk the trace; `decide` None executes every proposed action (the unshielded trace)."""
    state = initial_state(scenario)
    records: list[StepRecord] = []
    for k, step in enumerate(scenario.steps):
        state = apply_sense(state, step.sense)
        proposed = step_action(step)
        executed = proposed if decide is None else decide(k, state, proposed)
        rec = StepRecord(k, proposed, executed)
        if executed is not None:
            post = apply_effect(state, executed, registry)
            rec.events = oracle.events(state, executed, post, step.motion, scenario.world)
            state = post
        records.append(rec)
        if stop_at_first_event and rec.events:
            break
    return records
