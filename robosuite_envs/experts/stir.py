"""Expert for Stir: grasp the rod's top, lift it out of its holder, lower its tip into the
beaker and circle it (radius 2.2 cm, 0.22 rad per step) for 2.3 turns."""

from __future__ import annotations

import math

import numpy as np

from robosuite_envs.experts.base import CLOSE, R_DOWN, Phase, Target, WaypointExpert
from robosuite_envs.experts.skills import grasp_top, lift
from robosuite_envs.scene import TABLE_TOP_Z


class StirExpert(WaypointExpert):
    radius = 0.022
    dphi = 0.22

    def plan(self) -> list[Phase]:
        env = self.env
        st = {"phi": 0.0}

        def tip_goal(g: np.ndarray) -> Target:
            return Target(env.eef_pos + (g - env.tip()), R_DOWN, CLOSE)

        def over() -> Target:
            c = env.beaker_center()
            return tip_goal(np.array([c[0] + self.radius, c[1], TABLE_TOP_Z + 0.13]))

        def dip() -> Target:
            c = env.beaker_center()
            return tip_goal(np.array([c[0] + self.radius, c[1], c[2] + 0.012]))

        def circle() -> Target:
            st["phi"] += self.dphi
            c = env.beaker_center()
            g = np.array([c[0] + self.radius * math.cos(st["phi"]), c[1] + self.radius * math.sin(st["phi"]), c[2] + 0.012])
            return tip_goal(g)

        return (grasp_top(env, env.ROD, below_rim=0.03, site="top") + lift(env, z=TABLE_TOP_Z + 0.3, speed=0.5, obj=env.ROD)
                + [Phase("over", over, max_steps=60, tol_pos=0.01, speed=0.6),
                   Phase("dip", dip, max_steps=50, tol_pos=0.006, speed=0.4),
                   Phase("stir", circle, max_steps=120, hold=True, speed=0.5,
                         until=lambda: abs(env.angle) >= env.TURNS * 2 * math.pi + 0.5)]
                + lift(env, z=TABLE_TOP_Z + 0.3, speed=0.5))
