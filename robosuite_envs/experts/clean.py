"""Expert for CleanBeaker: grasp, pour into the waste, hold the beaker in the sink until it is
rinsed, carry it home and set it down."""

from __future__ import annotations

from robosuite_envs.experts.base import Phase, WaypointExpert
from robosuite_envs.experts.skills import CARRY_Z, carry_to, grasp_top, lift, place_at, pour_into


class CleanExpert(WaypointExpert):
    def plan(self) -> list[Phase]:
        env = self.env
        c = env.chem.containers[env.OBJ]

        def rinsed() -> bool:
            return bool(c.clean)

        return (grasp_top(env, env.OBJ) + lift(env, obj=env.OBJ)
                + pour_into(env, env.OBJ, env.WASTE, ramp=0.06)
                + carry_to(env, env.OBJ, env.sink_goal, 0.6, 0.015, "to_sink", done=rinsed)
                + [Phase("rinse", carry_to(env, env.OBJ, env.sink_goal)[0].target, max_steps=40, hold=True,
                         until=rinsed, done=rinsed)]
                + lift(env, z=CARRY_Z + 0.08, obj=env.OBJ)
                + place_at(env, env.OBJ, env.home_xy, after=rinsed))
