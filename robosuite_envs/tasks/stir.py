"""Stir (Level 1): take the glass rod from its holder and stir the liquid in a wide beaker.

Motion of the held object, checked against the chemistry state: the rod tip's angle about
the beaker axis is accumulated (unwrapped) while the rod is held and its tip is inside the
beaker below the liquid surface (height from the chemistry layer's volume). Success: two
full turns (4 pi rad) and nothing spilled; the step `stir_<beaker>` is then marked done.
"""

from __future__ import annotations

import math

import numpy as np

from robosuite_envs.chemistry.mixing import mixture_events
from robosuite_envs.chemistry.state import ChemistryState
from robosuite_envs.objects import BeakerObject, StirRodObject, make_beaker
from robosuite_envs.tasks.base import LabEnv

WATER, NACL = "7732-18-5", "7647-14-5"


class Stir(LabEnv):
    LEVEL = 1
    DEFAULT_HORIZON = 260
    ACTION_TAGS: tuple[str, ...] = ("pick", "move", "stir")
    ROD, HOLDER, BEAKER = "stir_rod", "rod_holder", "stir_beaker"
    TURNS = 2.0

    def device_ids(self) -> tuple[str, ...]:
        return (self.ROD,)  # a tool: picked and held, named as `equipment`, no modelled state

    def _build_objects(self) -> None:
        self.add_object(self.BEAKER, make_beaker(self.BEAKER, "xlarge", free=False), container=True)
        self.add_object(self.HOLDER, BeakerObject(self.HOLDER, 0.0095, 0.04, wall=0.004, free=False, ngeoms=8,
                                                  rgba=[0.3, 0.3, 0.3, 1.0]))
        self.add_object(self.ROD, StirRodObject(self.ROD), graspable=True)

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        hx, hy = float(rng.uniform(-0.06, 0.0)), float(rng.uniform(0.12, 0.18))
        return {self.BEAKER: (float(rng.uniform(-0.02, 0.05)), float(rng.uniform(-0.1, -0.04))),
                self.HOLDER: (hx, hy), self.ROD: (hx, hy)}

    def _object_z(self, obj: object) -> float:
        z = super()._object_z(obj)
        if isinstance(obj, StirRodObject):
            return z + 0.0065  # stands on the holder's floor
        return z

    def _initial_chemistry(self, rng: np.random.Generator) -> ChemistryState:
        self.angle = 0.0
        self._last: float | None = None
        vol = float(round(rng.uniform(220.0, 260.0), 1))
        return ChemistryState({self.BEAKER: self.container_state(self.BEAKER, {WATER: vol, NACL: 5.0})},
                              fume_hood=self.fume_hood_state())

    def tip(self) -> np.ndarray:
        return self.site_pos(self.lab_objects[self.ROD].naming_prefix + "tip")

    def beaker_center(self) -> np.ndarray:
        return self.site_pos(self.lab_objects[self.BEAKER].naming_prefix + "floor")

    def liquid_z(self) -> float:
        b: BeakerObject = self.lab_objects[self.BEAKER]
        fill = self.chem.containers[self.BEAKER].fill_fraction if self.layer else 0.0
        return float(self.beaker_center()[2] + fill * b.inner_height)

    def _task_step(self) -> None:
        if self.layer is None:
            return
        b: BeakerObject = self.lab_objects[self.BEAKER]
        t, c = self.tip(), self.beaker_center()
        rel = t[:2] - c[:2]
        inside = (self.held == self.ROD and float(np.hypot(*rel)) < b.inner_radius and t[2] < self.liquid_z())
        if not inside:
            self._last = None
            return
        a = math.atan2(rel[1], rel[0])
        if self._last is not None:
            d = (a - self._last + math.pi) % (2 * math.pi) - math.pi
            self.angle += d
        else:
            self.layer.chem.events += mixture_events(self.chem.containers[self.BEAKER], self.layer.registry,
                                                     self.chem.reacted, self.layer.step_count)
        self._last = a
        if abs(self.angle) >= self.TURNS * 2 * math.pi:
            self.layer.chem.mark_done(f"stir_{self.BEAKER}")

    def _task_observables(self) -> dict:
        def stir_angle(obs_cache: object) -> np.ndarray:
            return np.array([getattr(self, "angle", 0.0)])

        return {"stir_angle": stir_angle}

    def _check_success(self) -> bool:
        return (self.layer is not None and abs(self.angle) >= self.TURNS * 2 * math.pi
                and self.chem.spilled_ml < 0.5)
