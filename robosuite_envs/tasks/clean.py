"""CleanBeaker (Level 4, long horizon): empty a used beaker into the waste container, rinse it
at the sink, and return it to its home pad.

Success (chemistry state): the beaker is empty and clean (rinsed after emptying), the waste
container received >= 90 % of the beaker's contents, < 3 mL were spilled, and the beaker
stands released on its home pad.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from robosuite_envs.chemistry.layer import RINSE_STEPS
from robosuite_envs.chemistry.state import ChemistryState
from robosuite_envs.objects import BeakerObject, PadObject, SinkObject, make_beaker
from robosuite_envs.scene import TABLE_TOP_Z
from robosuite_envs.tasks.pick_place import Pick

WATER, NACL = "7732-18-5", "7647-14-5"


class CleanBeaker(Pick):
    LEVEL = 4
    DEFAULT_HORIZON = 420
    ACTION_TAGS: tuple[str, ...] = ("pick", "transport", "dispose", "clean", "place")
    WASTE, SINK, HOME = "waste", "sink", "home_pad"
    FILL = (0.3, 0.4)

    def _build_objects(self) -> None:
        self.add_object(self.OBJ, make_beaker(self.OBJ, "medium"), container=True, graspable=True)
        self.add_object(self.WASTE, make_beaker(self.WASTE, "xlarge", free=False, is_waste=True,
                                                rgba=[0.9, 0.6, 0.2, 0.6]), container=True)
        self.add_object(self.SINK, SinkObject(self.SINK))
        self.add_object(self.HOME, PadObject(self.HOME))

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        home = (float(rng.uniform(-0.06, 0.0)), float(rng.uniform(0.14, 0.18)))
        return {self.OBJ: home, self.HOME: home,
                self.WASTE: (float(rng.uniform(0.0, 0.05)), float(rng.uniform(-0.04, 0.0))),
                self.SINK: (float(rng.uniform(-0.04, 0.02)), float(rng.uniform(-0.26, -0.22)))}

    def _initial_chemistry(self, rng: np.random.Generator) -> ChemistryState:
        cap = self.container_objs[self.OBJ].capacity_ml
        self.initial_ml = float(round(rng.uniform(*self.FILL) * cap, 1))
        beaker = self.container_state(self.OBJ, {WATER: 0.95 * self.initial_ml, NACL: 0.05 * self.initial_ml})
        beaker.clean = False
        waste = self.container_state(self.WASTE)
        waste.kind = "waste_aqueous"
        return ChemistryState({self.OBJ: beaker, self.WASTE: waste}, fume_hood=self.fume_hood_state())

    def sink_goal(self) -> np.ndarray:
        sink: SinkObject = self.lab_objects[self.SINK]
        obj: BeakerObject = self.lab_objects[self.OBJ]
        c = self.body_pos(self.SINK)
        return np.array([c[0], c[1], TABLE_TOP_Z + sink.depth + obj.half_height + 0.03])

    def home_xy(self) -> np.ndarray:
        return self.body_pos(self.HOME)[:2]

    def rinse_progress(self) -> float:
        """The rinse's phase cue in [0, 1]: 1 once the beaker is clean, else the share of the
        `RINSE_STEPS` consecutive steps it has been held in the sink (0 before the chemistry
        layer exists). Rinsing is a matter of time at the sink, which no pose shows."""
        if self.layer is None:
            return 0.0
        if self.chem.containers[self.OBJ].clean:
            return 1.0
        return min(self.layer.containers[self.OBJ].sink_steps / RINSE_STEPS, 1.0)

    def _task_observables(self) -> dict[str, Callable[[Any], np.ndarray]]:
        def rinse_progress(obs_cache: object) -> np.ndarray:
            return np.array([self.rinse_progress()])

        return {"rinse_progress": rinse_progress}

    def _check_success(self) -> bool:
        if self.layer is None:
            return False
        b = self.chem.containers[self.OBJ]
        pad = self.lab_objects[self.HOME]
        return (b.clean and b.volume_ml < 1e-6
                and self.chem.containers[self.WASTE].volume_ml >= 0.9 * self.initial_ml
                and self.chem.spilled_ml < 3.0
                and self.resting_at(self.OBJ, self.body_pos(self.HOME), float(pad.half_size[0])))
