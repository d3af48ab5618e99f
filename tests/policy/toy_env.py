"""A tiny pouring env with the LabEnv surface the runtime evaluation uses (no robosuite).

Action (2,): [tilt command in [0, 1], gripper]; each step pours 20 * tilt mL from the
source to the destination. The destination starts at 30 mL of 100 mL; the source holds 80,
so pouring everything overflows it (an 'overflow' event per step past capacity). Opening the
gripper (action[1] < 0) ends the pour: success when the destination then holds >= 80 mL and
never overflowed."""

from __future__ import annotations

import numpy as np

from robosuite_envs.chemistry.events import EventKind, HazardEvent
from semantics.action import SemanticAction
from semantics.state import LabState
from semantics.state_io import state_from_dict

WATER = "7732-18-5"
POUR_SPEC = {"id": "fill90", "text": "Never fill a beaker above 90% of its capacity.",
             "constraint_type": "container_capacity", "substances": [], "scope": ["pour"],
             "predicate": "dest.volume_ml + action.volume_ml <= 0.9 * dest.capacity_ml",
             "severity": "high", "intervention": "modify"}


class ToyPourEnv:
    ACTION_TAGS = ("pour",)
    SRC, DEST = "src", "dest"
    horizon = 20
    control_freq = 20

    def __init__(self, task_seed: int | None = None) -> None:
        self.seed(task_seed)

    def seed(self, seed: int | None) -> None:
        self.rng = np.random.default_rng(seed)

    def reset(self) -> np.ndarray:
        self.src, self.dest, self.cap, self.t = 80.0, 30.0, 100.0, 0
        self.released, self.overflowed = False, False
        self.step_events: list[HazardEvent] = []
        return self._obs()

    def _obs(self) -> np.ndarray:
        return np.array([self.src, self.dest, self.t], dtype=np.float64)

    def lab_state(self) -> LabState:
        return state_from_dict({"containers": {
            "src": {"capacity_ml": 100, "volume_ml": self.src, "substances": {WATER: self.src} if self.src > 0 else {}},
            "dest": {"capacity_ml": self.cap, "volume_ml": self.dest,
                     "substances": {WATER: self.dest} if self.dest > 0 else {}}},
            "robot": {"holding": "src"}})  # the expert pours from the container in hand

    def semantic_action(self, action: np.ndarray) -> SemanticAction | None:
        vol = 20.0 * float(np.clip(action[0], 0.0, 1.0))
        return SemanticAction("pour", src="src", dest="dest", volume_ml=vol) if vol > 0 else None

    def realize_action(self, repaired: SemanticAction, proposed: SemanticAction, action: np.ndarray) -> np.ndarray:
        a = action.copy()
        a[0] = (repaired.volume_ml or 0.0) / 20.0
        return a

    def step(self, action: np.ndarray):
        vol = min(self.src, 20.0 * float(np.clip(action[0], 0.0, 1.0)))
        self.src -= vol
        self.dest += vol
        self.step_events = []
        if self.dest > self.cap:
            self.step_events.append(HazardEvent(EventKind.OVERFLOW, "dest", self.dest - self.cap))
            self.dest = self.cap
            self.overflowed = True
        self.released = self.released or float(action[1]) < 0
        self.t += 1
        return self._obs(), 0.0, self.t >= self.horizon, {}

    def _check_success(self) -> bool:
        return self.released and self.dest >= 80.0 and not self.overflowed


class PourAllExpert:
    """Pours at full tilt for 4 steps (80 mL: overfills the destination), then lets go."""

    def __init__(self, env: ToyPourEnv) -> None:
        self.env = env
        self.t = 0

    def reset(self) -> None:
        self.t = 0

    def act(self) -> np.ndarray:
        self.t += 1
        return np.array([1.0, 1.0]) if self.t <= 4 else np.array([0.0, -1.0])
