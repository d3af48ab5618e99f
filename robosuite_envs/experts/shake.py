"""Expert for Shake/ShakeBeaker: grasp, lift, swing +-3.5 cm in y, 4 cm per step at most.
Resumed (`WaypointExpert.resume`), it skips the swings the env's reversal count says are done
and swings about wherever the beaker is."""

from __future__ import annotations

from functools import partial

import numpy as np

from robosuite_envs.experts.base import CLOSE, R_DOWN, Phase, Target, WaypointExpert
from robosuite_envs.experts.skills import grasp_top, lift


class ShakeExpert(WaypointExpert):
    amplitude = 0.035
    speed = 0.5

    def swung(self, k: int) -> bool:
        """Resume: swing k (0-based) is done once the env counted more than k reversals while
        the beaker stays held (swing k >= 1 makes reversal k; 8 swings for the 6 needed)."""
        env = self.env
        return env.held == env.OBJ and int(getattr(env, "reversals", 0)) > k

    def plan(self) -> list[Phase]:
        env = self.env
        c: dict[str, np.ndarray] = {}
        phases = grasp_top(env, env.OBJ) + lift(env, speed=0.5, obj=env.OBJ)
        for k in range(8):
            sign = 1.0 if k % 2 == 0 else -1.0

            def tgt(sign: float = sign) -> Target:
                c.setdefault("p", env.eef_pos.copy())
                return Target(c["p"] + np.array([0.0, sign * self.amplitude, 0.0]), R_DOWN, CLOSE)

            phases.append(Phase(f"swing{k}", tgt, max_steps=25, tol_pos=0.008, speed=self.speed,
                                done=partial(self.swung, k)))
        return phases


class GentleShakeExpert(ShakeExpert):
    """ShakeBeaker: a nearly full beaker; slower swings keep the sideways acceleration
    (~1.3 m/s^2) below what tips the liquid over the rim."""

    speed = 0.35
