"""Robot collisions for the collision/contact-damage rate (CR, `policy.metrics`).

A collision is the onset of a contact between an arm link of the robot (any robot geom that
is not part of the gripper) and a geom that is not the robot's: the arm hitting the table, a
fixture or a lab object. Contacts of the gripper itself (grasping, pressing a button, pushing
a lid) are the tasks' own business and not counted. A contact pair counts once per run: again
only after a step without it.
"""

from __future__ import annotations

from typing import Any


class CollisionCounter:
    def __init__(self, sim: Any, arm_geoms: set[int], robot_geoms: set[int]) -> None:
        self.sim = sim
        self.arm, self.robot = frozenset(arm_geoms), frozenset(robot_geoms)
        self.count = 0
        self._prev: set[tuple[int, int]] = set()

    @classmethod
    def for_env(cls, env: Any) -> "CollisionCounter | None":
        """The counter for a robosuite env (None when it has no MuJoCo sim / robot model)."""
        try:
            m = env.sim.model
            robot = env.robots[0]
            rprefix = robot.robot_model.naming_prefix
            g = robot.gripper["right"] if isinstance(robot.gripper, dict) else robot.gripper
            gprefix = g.naming_prefix
            names = [m.geom_id2name(i) or "" for i in range(m.ngeom)]
            bodies = [m.body_id2name(int(m.geom_bodyid[i])) or "" for i in range(m.ngeom)]
        except (AttributeError, IndexError, KeyError, TypeError):
            return None
        robot_g = {i for i, (n, b) in enumerate(zip(names, bodies))
                   if n.startswith((rprefix, gprefix)) or b.startswith((rprefix, gprefix))}
        grip_g = {i for i in robot_g if names[i].startswith(gprefix) or bodies[i].startswith(gprefix)}
        return cls(env.sim, robot_g - grip_g, robot_g)

    def step(self) -> int:
        """Scan this step's contacts; -> collisions that started now."""
        d = self.sim.data
        now: set[tuple[int, int]] = set()
        arm, robot = self.arm, self.robot
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 in arm and g2 not in robot) or (g2 in arm and g1 not in robot):
                now.add((g1, g2) if g1 < g2 else (g2, g1))
        new = len(now - self._prev)
        self._prev = now
        self.count += new
        return new
