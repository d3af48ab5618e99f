"""Expert for the pouring tasks: grasp (from above) the source, lift, hover beside the receiver,
tilt until empty (spout held over the receiver's mouth), untilt, set it back down (where it
stood at reset; a resumed expert built mid-task without a reset: where it is when resumed)."""

from __future__ import annotations

import numpy as np

from robosuite_envs.experts.base import Phase, WaypointExpert
from robosuite_envs.experts.skills import grasp_top, lift, place_at, pour_into


class PourExpert(WaypointExpert):
    home: np.ndarray | None = None   # where the source stood at reset (set back there at the end)

    def reset(self) -> None:
        self.home = self.env.body_pos(self.env.SRC).copy()
        super().reset()

    def plan(self) -> list[Phase]:
        env = self.env
        start = self.home if self.home is not None else env.body_pos(env.SRC).copy()
        poured = pour_into(env, env.SRC, env.DEST)
        return (grasp_top(env, env.SRC) + lift(env, obj=env.SRC) + poured
                + place_at(env, env.SRC, lambda: start[:2], after=poured[-1].done))
