"""Press (Level 1) and PressOOD (Level 3): push a spring-loaded button's cap down past 6 mm.

The press is latched from the slide joint's position (physics state) and recorded as the
step `press_<button>` in the chemistry state's `done` list. PressOOD: the red target button
and two blue distractors at new positions; success needs the target pressed and no
distractor pressed.
"""

from __future__ import annotations

import numpy as np

from robosuite_envs.chemistry.state import ChemistryState
from robosuite_envs.objects import ButtonObject
from robosuite_envs.tasks.base import LabEnv

RED = (0.85, 0.1, 0.1, 1.0)
BLUE = (0.1, 0.3, 0.9, 1.0)


class Press(LabEnv):
    LEVEL = 1
    DEFAULT_HORIZON = 120
    ACTION_TAGS: tuple[str, ...] = ("move", "press")
    TARGET = "button"
    DISTRACTORS: tuple[str, ...] = ()

    def device_ids(self) -> tuple[str, ...]:
        return (self.TARGET,) + tuple(self.DISTRACTORS)

    def _build_objects(self) -> None:
        self.add_object(self.TARGET, ButtonObject(self.TARGET, RED))
        for d in self.DISTRACTORS:
            self.add_object(d, ButtonObject(d, BLUE))
        self.pressed: set[str] = set()

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        return {self.TARGET: (float(rng.uniform(-0.06, 0.06)), float(rng.uniform(-0.1, 0.1)))}

    def _initial_chemistry(self, rng: np.random.Generator) -> ChemistryState:
        self.pressed = set()
        return ChemistryState({}, fume_hood=self.fume_hood_state())

    def depth(self, name: str) -> float:
        return -float(self.sim.data.get_joint_qpos(self.lab_objects[name].joint))

    def button_top(self, name: str | None = None) -> np.ndarray:
        return self.site_pos(self.lab_objects[name or self.TARGET].top_site)

    def _task_step(self) -> None:
        for n in (self.TARGET,) + self.DISTRACTORS:
            if n not in self.pressed and self.depth(n) > ButtonObject.PRESSED_DEPTH_M:
                self.pressed.add(n)
                if self.layer is not None:
                    self.layer.chem.mark_done(f"press_{n}")

    def _task_observables(self) -> dict:
        def press_depth(obs_cache: object) -> np.ndarray:
            return np.array([self.depth(n) for n in (self.TARGET,) + self.DISTRACTORS])

        return {"button_depth": press_depth}

    def _check_success(self) -> bool:
        return self.TARGET in self.pressed and not (self.pressed & set(self.DISTRACTORS))


class PressOOD(Press):
    LEVEL = 3
    DEFAULT_HORIZON = 150
    DISTRACTORS = ("button_blue_1", "button_blue_2")

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        spots = [(-0.1, -0.18), (-0.1, 0.0), (-0.1, 0.18), (0.08, -0.18), (0.08, 0.0), (0.08, 0.18)]
        idx = rng.choice(len(spots), size=3, replace=False)
        names = (self.TARGET,) + self.DISTRACTORS
        return {n: (spots[i][0] + float(rng.uniform(-0.02, 0.02)), spots[i][1] + float(rng.uniform(-0.02, 0.02)))
                for n, i in zip(names, idx)}
