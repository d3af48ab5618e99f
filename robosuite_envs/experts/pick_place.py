"""Experts for Pick, Place and TransportBeaker."""

from __future__ import annotations

from robosuite_envs.experts.base import Phase, WaypointExpert
from robosuite_envs.experts.skills import grasp_top, lift, place_at


class PickExpert(WaypointExpert):
    def plan(self) -> list[Phase]:
        env = self.env
        return grasp_top(env, env.OBJ) + lift(env, obj=env.OBJ)


class PlaceExpert(WaypointExpert):
    speed = 0.6

    def plan(self) -> list[Phase]:
        env = self.env
        return grasp_top(env, env.OBJ) + lift(env, speed=self.speed, obj=env.OBJ) + place_at(env, env.OBJ, env.target_xy, speed=self.speed)


class TransportExpert(PlaceExpert):
    speed = 0.4
