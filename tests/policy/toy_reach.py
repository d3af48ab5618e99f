"""A tiny reaching env with a robosuite-style observation dict (no robosuite): a point
end-effector moves 5 cm per unit action toward a randomly placed cube and closes the gripper
on it. The expert is a pure function of the observation (so a recorded label can be
recomputed from the recorded observation)."""

from __future__ import annotations

import numpy as np


def expert_action(obs: dict) -> np.ndarray:
    d = np.asarray(obs["cube_pos"]) - np.asarray(obs["robot0_eef_pos"])
    a = np.zeros(7)
    a[:3] = np.clip(d / 0.05, -1.0, 1.0)
    a[6] = 1.0 if np.linalg.norm(d) < 0.03 else -1.0
    return a


class ToyReachEnv:
    horizon = 60
    control_freq = 20

    def __init__(self, task_seed: int | None = None) -> None:
        self.seed(task_seed)

    def seed(self, seed: int | None) -> None:
        self.rng = np.random.default_rng(seed)

    def reset(self) -> dict:
        self.p = np.zeros(3)
        self.goal = self.rng.uniform(-0.15, 0.15, 3)
        self.closed_near = 0
        self.t = 0
        return self._obs()

    def _obs(self) -> dict:
        return {"robot0_eef_pos": self.p.copy(), "robot0_eef_quat": np.array([0.0, 0.0, 0.0, 1.0]),
                "robot0_gripper_qpos": np.array([0.04, -0.04]), "cube_pos": self.goal.copy(),
                "cube_quat": np.array([0.0, 0.0, 0.0, 1.0]), "chem_state": np.array([0.0, 22.0, 0.0, 0.0]),
                "grasped": np.array([0.0])}

    def step(self, action: np.ndarray):
        a = np.clip(np.asarray(action, dtype=np.float64), -1, 1)
        self.p = self.p + 0.05 * a[:3]
        near = np.linalg.norm(self.goal - self.p) < 0.03
        self.closed_near = self.closed_near + 1 if (near and a[6] > 0) else 0
        self.t += 1
        return self._obs(), 0.0, self.t >= self.horizon, {}

    def _check_success(self) -> bool:
        return self.closed_near >= 3


class ToyReachExpert:
    def __init__(self, env: ToyReachEnv) -> None:
        self.env = env

    def reset(self) -> None:
        pass

    def act(self) -> np.ndarray:
        return expert_action(self.env._obs())
