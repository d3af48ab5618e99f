"""Experts for Open/Close: grasp the handle fin from above, carry it along the hinge arc
(the fin pivots in the pinch, whose axis is parallel to the hinge), release, retreat."""

from __future__ import annotations

import numpy as np

from robosuite_envs.experts.base import CLOSE, OPEN, R_DOWN, Phase, Target, WaypointExpert


class _HingeExpert(WaypointExpert):
    goal_angle = 1.25
    step_rad = 0.05

    def plan(self) -> list[Phase]:
        env = self.env
        st = {"a": env.hinge()}
        grip_drop = 0.012

        def handle() -> np.ndarray:
            return env.handle_at(env.hinge()) - np.array([0.0, 0.0, grip_drop])

        def above() -> Target:
            return Target(handle() + np.array([0, 0, 0.08]), R_DOWN, OPEN)

        def down() -> Target:
            return Target(handle(), R_DOWN, OPEN)

        def close() -> Target:
            st["a"] = env.hinge()
            return Target(handle(), R_DOWN, CLOSE)

        def arc() -> Target:
            d = self.goal_angle - st["a"]
            st["a"] += float(np.clip(d, -self.step_rad, self.step_rad))
            # lead the lid: aim at the handle position for the next angle
            return Target(env.handle_at(st["a"]) - np.array([0.0, 0.0, grip_drop]), R_DOWN, CLOSE)

        at: dict[str, np.ndarray] = {}

        def release() -> Target:
            at.setdefault("p", env.eef_pos.copy())
            return Target(at["p"], R_DOWN, OPEN)

        def retreat() -> Target:
            return Target(at.get("p", env.eef_pos) + np.array([-0.06, 0, 0.06]), R_DOWN, OPEN)

        def reached() -> bool:
            return abs(env.hinge() - self.goal_angle) < 0.06

        return [Phase("approach", above, max_steps=60, tol_pos=0.012),
                Phase("descend", down, max_steps=40, tol_pos=0.006, speed=0.5),
                Phase("grip", close, max_steps=10, min_steps=10, hold=True),
                Phase("arc", arc, max_steps=90, hold=True, until=reached, speed=0.6),
                Phase("release", release, max_steps=8, min_steps=8, hold=True),
                Phase("retreat", retreat, max_steps=30, tol_pos=0.02)]


class OpenExpert(_HingeExpert):
    goal_angle = 1.25


class CloseExpert(_HingeExpert):
    goal_angle = 0.0
