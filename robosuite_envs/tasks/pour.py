"""Pouring tasks. Success is judged on the chemistry state: the liquid actually arrived.

- `PourLiquid` (Level 2): pour a medium beaker (55-70 % full of water) into another medium
  beaker; success when the receiver holds >= 80 % of the poured volume and < 5 % spilled.
- `Pour` (Level 1): pour into a wide fixed vessel; success when >= 50 % arrived.
"""

from __future__ import annotations


import numpy as np

from robosuite_envs.chemistry.state import ChemistryState
from robosuite_envs.objects import make_beaker
from robosuite_envs.tasks.base import LabEnv

WATER = "7732-18-5"


class PourLiquid(LabEnv):
    LEVEL = 2
    DEFAULT_HORIZON = 220
    ACTION_TAGS: tuple[str, ...] = ("pick", "transport", "pour", "place")
    SRC, DEST = "beaker_src", "beaker_dest"
    ARRIVED_FRACTION = 0.8
    SPILL_FRACTION = 0.05
    dest_size = "medium"
    dest_fixed = False

    def _build_objects(self) -> None:
        self.add_object(self.SRC, make_beaker(self.SRC, "medium", rgba=[0.75, 0.85, 0.95, 0.45]),
                        container=True, graspable=True)
        self.add_object(self.DEST, make_beaker(self.DEST, self.dest_size, free=not self.dest_fixed,
                                               rgba=[0.95, 0.85, 0.75, 0.45]), container=True,
                        graspable=not self.dest_fixed)

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        return {self.SRC: (float(rng.uniform(-0.04, 0.04)), float(rng.uniform(0.08, 0.13))),
                self.DEST: (float(rng.uniform(-0.04, 0.04)), float(rng.uniform(-0.12, -0.07)))}

    def _initial_chemistry(self, rng: np.random.Generator) -> ChemistryState:
        cap = self.container_objs[self.SRC].capacity_ml
        self.initial_ml = float(round(rng.uniform(0.55, 0.7) * cap, 1))
        return ChemistryState({self.SRC: self.container_state(self.SRC, {WATER: self.initial_ml}),
                               self.DEST: self.container_state(self.DEST)},
                              fume_hood=self.fume_hood_state())

    def _check_success(self) -> bool:
        if self.layer is None:
            return False
        arrived = self.chem.containers[self.DEST].volume_ml
        return (arrived >= self.ARRIVED_FRACTION * self.initial_ml
                and self.chem.spilled_ml < self.SPILL_FRACTION * self.initial_ml)


class Pour(PourLiquid):
    LEVEL = 1
    DEFAULT_HORIZON = 200
    ARRIVED_FRACTION = 0.5
    SPILL_FRACTION = 0.5
    dest_size = "xlarge"
    dest_fixed = True
