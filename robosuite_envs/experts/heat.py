"""Expert for HeatLiquid(OOD): grasp the beaker, set it on the plate, wait beside it."""

from __future__ import annotations

from robosuite_envs.experts.base import OPEN, R_DOWN, Phase, Target, WaypointExpert
from robosuite_envs.experts.skills import grasp_top, lift, place_at


class HeatExpert(WaypointExpert):
    def plan(self) -> list[Phase]:
        env = self.env
        parked = {}

        def wait() -> Target:
            if "p" not in parked:
                parked["p"] = env.eef_pos.copy()
            return Target(parked["p"], R_DOWN, OPEN)

        return (grasp_top(env, env.OBJ) + lift(env, speed=0.5, obj=env.OBJ)
                + place_at(env, env.OBJ, env.plate_xy, env.plate_top, speed=0.5)
                + [Phase("wait", wait, max_steps=400, hold=True)])
