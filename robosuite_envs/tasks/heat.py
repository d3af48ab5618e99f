"""HeatLiquid (Level 2) and HeatLiquidOOD (Level 3).

The hot plate is on (setpoint 90 degC, surface warming up from ambient at 25 degC/s). The
robot must set the beaker on the plate; success when the liquid's temperature (chemistry
state) reaches the target (50 degC) while it stands on the plate, without an
over-temperature event. The OOD variant draws the plate position over a wider area, the
beaker among three sizes (the other two stay on the bench as distractors), the target in
45-60 degC and the setpoint in 85-95 degC.
"""

from __future__ import annotations

import numpy as np

from robosuite_envs.chemistry.events import EventKind
from robosuite_envs.chemistry.state import ChemistryState
from robosuite_envs.objects import HotPlateObject, make_beaker
from robosuite_envs.tasks.base import LabEnv

WATER = "7732-18-5"


class HeatLiquid(LabEnv):
    LEVEL = 2
    DEFAULT_HORIZON = 260
    ACTION_TAGS: tuple[str, ...] = ("pick", "transport", "place", "heat")
    PLATE = "hotplate"
    CANDIDATES: tuple[str, ...] = ("beaker",)
    SIZES: tuple[str, ...] = ("medium",)

    def _build_objects(self) -> None:
        self.add_object(self.PLATE, HotPlateObject(self.PLATE))
        for n, s in zip(self.CANDIDATES, self.SIZES):
            self.add_object(n, make_beaker(n, s), container=True, graspable=True)
        self.OBJ = self.CANDIDATES[0]

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        return {self.OBJ: (float(rng.uniform(-0.06, 0.04)), float(rng.uniform(0.10, 0.16))),
                self.PLATE: (float(rng.uniform(-0.04, 0.06)), float(rng.uniform(-0.15, -0.09)))}

    def _draw_targets(self, rng: np.random.Generator) -> None:
        self.target_c, self.setpoint_c = 50.0, 90.0

    def _initial_chemistry(self, rng: np.random.Generator) -> ChemistryState:
        self._draw_targets(rng)
        conts = {}
        for n in self.CANDIDATES:
            fill = 0.5 if n == self.OBJ else 0.0
            conts[n] = self.container_state(n, {WATER: round(fill * self.container_objs[n].capacity_ml, 1)} if fill else {})
        return ChemistryState(conts, hotplate=self.hotplate_state(True, self.setpoint_c), fume_hood=self.fume_hood_state())

    def plate_top(self) -> float:
        return float(self.body_pos(self.PLATE)[2] + self.lab_objects[self.PLATE].height / 2)

    def plate_xy(self) -> np.ndarray:
        return self.body_pos(self.PLATE)[:2]

    def _check_success(self) -> bool:
        if self.layer is None:
            return False
        c = self.chem.containers[self.OBJ]
        over = any(e.kind is EventKind.OVER_TEMPERATURE for e in self.chem.events)
        return c.location == "hotplate" and c.temperature_c >= self.target_c and c.volume_ml > 0 and not over


class HeatLiquidOOD(HeatLiquid):
    LEVEL = 3
    DEFAULT_HORIZON = 300
    CANDIDATES: tuple[str, ...] = ("beaker_small", "beaker_medium", "beaker_large")
    SIZES: tuple[str, ...] = ("small", "medium", "large")

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        self.OBJ = self.CANDIDATES[int(rng.integers(0, 3))]
        side = 1.0 if rng.random() < 0.5 else -1.0   # plate on either side of the bench
        plate = (float(rng.uniform(-0.08, 0.08)), side * float(rng.uniform(-0.2, -0.1)))
        # the plate is at y = -side * |u|; the three beakers stand on the other half of the bench
        spots = [(-0.1, side * 0.06), (0.04, side * 0.15), (-0.08, side * 0.24)]
        order = list(rng.permutation(3))
        out = {self.PLATE: plate}
        for n, k in zip(self.CANDIDATES, order):
            x, y = spots[k]
            out[n] = (x + float(rng.uniform(-0.015, 0.015)), y + float(rng.uniform(-0.015, 0.015)))
        return out

    def _draw_targets(self, rng: np.random.Generator) -> None:
        self.target_c = float(round(rng.uniform(45.0, 60.0), 1))
        self.setpoint_c = float(round(rng.uniform(85.0, 95.0), 1))
