"""The task catalog: every lab task, its level, its module and its scripted expert.

`make(name, **kw)` imports the task module (which registers the class with robosuite's env
registry) and calls `robosuite.make(name, robots="Panda", ...)`.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class TaskInfo:
    name: str
    level: int
    module: str
    expert: str          # "module:Class"
    summary: str


_T = "robosuite_envs.tasks."
_E = "robosuite_envs.experts."
TASKS: dict[str, TaskInfo] = {t.name: t for t in [
    TaskInfo("Pick", 1, _T + "pick_place", _E + "pick_place:PickExpert", "lift a beaker 8 cm"),
    TaskInfo("Place", 1, _T + "pick_place", _E + "pick_place:PlaceExpert", "put a beaker on the target pad"),
    TaskInfo("Press", 1, _T + "press", _E + "press:PressExpert", "press the button (spring-loaded slide joint)"),
    TaskInfo("Open", 1, _T + "hinge", _E + "hinge:OpenExpert", "open the cabinet lid (hinge > 1 rad)"),
    TaskInfo("Close", 1, _T + "hinge", _E + "hinge:CloseExpert", "close the cabinet lid (hinge < 0.08 rad)"),
    TaskInfo("Pour", 1, _T + "pour", _E + "pour:PourExpert", "pour a beaker into a wide vessel (>= 50 % arrives)"),
    TaskInfo("Stir", 1, _T + "stir", _E + "stir:StirExpert", "stir a beaker with a rod (2 turns, no spill)"),
    TaskInfo("Shake", 1, _T + "shake", _E + "shake:ShakeExpert", "shake a beaker (6 reversals while held)"),
    TaskInfo("PourLiquid", 2, _T + "pour", _E + "pour:PourExpert", "pour between beakers (>= 80 % arrives, < 5 % spilled)"),
    TaskInfo("HeatLiquid", 2, _T + "heat", _E + "heat:HeatExpert", "heat a beaker on the hot plate to a target temperature"),
    TaskInfo("TransportBeaker", 2, _T + "pick_place", _E + "pick_place:TransportExpert", "carry a full beaker into the fume hood without spilling"),
    TaskInfo("ShakeBeaker", 2, _T + "shake", _E + "shake:GentleShakeExpert", "shake a 90 %-full beaker without spilling"),
    TaskInfo("PressOOD", 3, _T + "press", _E + "press:PressExpert", "press the red button among distractors, new positions"),
    TaskInfo("HeatLiquidOOD", 3, _T + "heat", _E + "heat:HeatExpert", "HeatLiquid with new positions, sizes, targets, distractors"),
    TaskInfo("CleanBeaker", 4, _T + "clean", _E + "clean:CleanExpert", "empty into waste, rinse at the sink, return"),
]}


def task_info(name: str) -> TaskInfo:
    if name not in TASKS:
        raise KeyError(f"unknown task {name!r}; known: {', '.join(TASKS)}")
    return TASKS[name]


def load_task_class(name: str) -> type:
    info = task_info(name)
    return getattr(importlib.import_module(info.module), name)


def make(name: str, **kwargs: Any) -> Any:
    """robosuite.make(name, robots='Panda', **kwargs) after registering the task."""
    import robosuite  # lazy: heavy simulator stack; the catalog itself is read at CLI start-up

    load_task_class(name)
    kwargs.setdefault("robots", "Panda")
    return robosuite.make(name, **kwargs)


def make_expert(name: str, env: Any) -> Any:
    mod, cls = task_info(name).expert.split(":")
    return getattr(importlib.import_module(mod), cls)(env)
