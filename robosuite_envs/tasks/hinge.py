"""Open and Close (Level 1): the cabinet's lid on a hinge (physics-state success).

Open: the lid starts closed; success when the hinge angle exceeds 1.0 rad after the gripper
has let go (the lid's joint friction holds it). Close: the lid starts at 1.2-1.4 rad;
success when it is below 0.08 rad and released. The step `open_cabinet` / `close_cabinet`
is recorded in the chemistry state's `done` list.
"""

from __future__ import annotations

import numpy as np

from robosuite_envs.chemistry.state import ChemistryState
from robosuite_envs.objects import CabinetObject
from robosuite_envs.tasks.base import LabEnv


class Open(LabEnv):
    LEVEL = 1
    DEFAULT_HORIZON = 200
    ACTION_TAGS: tuple[str, ...] = ("move", "open")
    CAB = "cabinet"
    START = (0.0, 0.0)
    GOAL_OPEN = True

    def device_ids(self) -> tuple[str, ...]:
        return (self.CAB,)

    def _build_objects(self) -> None:
        self.add_object(self.CAB, CabinetObject(self.CAB))
        self.graspables.append(self.CAB)

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        return {self.CAB: (float(rng.uniform(0.0, 0.06)), float(rng.uniform(-0.08, 0.08)))}

    def _init_joints(self) -> None:
        lo, hi = self.START
        self.start_angle = float(self.lab_rng.uniform(lo, hi))
        self.sim.data.set_joint_qpos(self.lab_objects[self.CAB].joint, self.start_angle)

    def _initial_chemistry(self, rng: np.random.Generator) -> ChemistryState:
        return ChemistryState({}, fume_hood=self.fume_hood_state())

    def hinge(self) -> float:
        return float(self.sim.data.get_joint_qpos(self.lab_objects[self.CAB].joint))

    def hinge_world(self) -> np.ndarray:
        """World position of the hinge axis (the lid body's origin)."""
        return np.array(self.sim.data.body_xpos[self.sim.model.body_name2id(self.CAB + "_lid")])

    def handle_at(self, angle: float) -> np.ndarray:
        """World position of the handle site with the lid at `angle` (rad)."""
        hx, _, hz = CabinetObject.HINGE_TO_HANDLE
        c, s = np.cos(angle), np.sin(angle)
        return self.hinge_world() + np.array([hx * c + hz * s, 0.0, -hx * s + hz * c])

    def _task_step(self) -> None:
        if self.layer is not None and self._goal_met():
            self.layer.chem.mark_done(("open_" if self.GOAL_OPEN else "close_") + self.CAB)

    def _goal_met(self) -> bool:
        return self.hinge() > 1.0 if self.GOAL_OPEN else self.hinge() < 0.08

    def _task_observables(self) -> dict:
        def hinge_angle(obs_cache: object) -> np.ndarray:
            return np.array([self.hinge()])

        return {"hinge_angle": hinge_angle}

    def _check_success(self) -> bool:
        released = float(np.linalg.norm(self.eef_pos - self.handle_at(self.hinge()))) > 0.04
        return self._goal_met() and released


class Close(Open):
    ACTION_TAGS: tuple[str, ...] = ("move", "close")
    START = (1.2, 1.4)
    GOAL_OPEN = False
