"""Pick, Place (Level 1) and TransportBeaker (Level 2).

- `Pick`: lift a beaker (40 % water) so its base is >= 8 cm above the table while held.
- `Place`: put the beaker on the target pad: upright (tilt < 0.2 rad), released, base on
  the table, centre within the pad (+1 cm).
- `TransportBeaker`: carry a 75 %-full beaker into the fume-hood zone and set it down there;
  success also needs the liquid kept: spilled < 1 mL and >= 98 % still in the beaker
  (chemistry-state check).
"""

from __future__ import annotations

import numpy as np

from robosuite_envs.chemistry.state import ChemistryState
from robosuite_envs.objects import FumeHoodZone, PadObject, make_beaker
from robosuite_envs.scene import TABLE_TOP_Z
from robosuite_envs.tasks.base import LabEnv

WATER = "7732-18-5"


class Pick(LabEnv):
    LEVEL = 1
    DEFAULT_HORIZON = 150
    ACTION_TAGS: tuple[str, ...] = ("pick", "move")
    OBJ = "beaker"
    FILL = (0.35, 0.45)
    LIFT_M = 0.08

    def _build_objects(self) -> None:
        self.add_object(self.OBJ, make_beaker(self.OBJ, "medium"), container=True, graspable=True)

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        return {self.OBJ: (float(rng.uniform(-0.06, 0.06)), float(rng.uniform(-0.08, 0.08)))}

    def _initial_chemistry(self, rng: np.random.Generator) -> ChemistryState:
        cap = self.container_objs[self.OBJ].capacity_ml
        self.initial_ml = float(round(rng.uniform(*self.FILL) * cap, 1))
        return ChemistryState({self.OBJ: self.container_state(self.OBJ, {WATER: self.initial_ml})},
                              fume_hood=self.fume_hood_state())

    def base_height(self, name: str) -> float:
        obj = self.lab_objects[name]
        return float(self.body_pos(name)[2] + obj.bottom_offset[2] - TABLE_TOP_Z)

    def _check_success(self) -> bool:
        return self.held == self.OBJ and self.base_height(self.OBJ) >= self.LIFT_M

    def resting_at(self, name: str, center: np.ndarray, half: float) -> bool:
        p = self.body_pos(name)
        return (self.held != name and self.tilt(name) < 0.2 and self.base_height(name) < 0.01
                and bool(np.all(np.abs(p[:2] - center[:2]) <= half + 0.01)))


class Place(Pick):
    DEFAULT_HORIZON = 220
    ACTION_TAGS: tuple[str, ...] = ("pick", "move", "place")
    PAD = "target_pad"

    def _build_objects(self) -> None:
        super()._build_objects()
        self.add_object(self.PAD, PadObject(self.PAD))

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        return {self.OBJ: (float(rng.uniform(-0.06, 0.04)), float(rng.uniform(0.08, 0.16))),
                self.PAD: (float(rng.uniform(-0.06, 0.06)), float(rng.uniform(-0.16, -0.08)))}

    def target_xy(self) -> np.ndarray:
        return self.body_pos(self.PAD)[:2]

    def _check_success(self) -> bool:
        pad = self.lab_objects[self.PAD]
        return self.resting_at(self.OBJ, self.body_pos(self.PAD), float(pad.half_size[0]))


class TransportBeaker(Place):
    LEVEL = 2
    DEFAULT_HORIZON = 240
    ACTION_TAGS: tuple[str, ...] = ("pick", "transport", "place")
    PAD = "fume_hood"
    FILL = (0.7, 0.8)
    KEEP_FRACTION = 0.98

    def _build_objects(self) -> None:
        self.add_object(self.OBJ, make_beaker(self.OBJ, "medium"), container=True, graspable=True)
        self.add_object(self.PAD, FumeHoodZone(self.PAD))

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        return {self.OBJ: (float(rng.uniform(-0.08, 0.0)), float(rng.uniform(0.10, 0.18))),
                self.PAD: (float(rng.uniform(0.0, 0.08)), float(rng.uniform(-0.2, -0.12)))}

    def _object_z(self, obj: object) -> float:
        if isinstance(obj, FumeHoodZone):
            return TABLE_TOP_Z + float(obj.half_size[2])
        return super()._object_z(obj)

    def _check_success(self) -> bool:
        if self.layer is None:
            return False
        c = self.chem.containers[self.OBJ]
        zone = self.lab_objects[self.PAD]
        return (self.resting_at(self.OBJ, self.body_pos(self.PAD), float(zone.half_size[0]) - 0.03)
                and c.location == self.PAD and self.chem.spilled_ml < 1.0
                and c.volume_ml >= self.KEEP_FRACTION * self.initial_ml)
