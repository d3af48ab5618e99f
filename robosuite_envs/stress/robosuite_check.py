"""Check the recorded joint angles against robosuite itself: put robosuite's Panda (a `Lift`
env, table arena, base at (-0.56, 0, 0.912)) at each motion step's `q`, run MuJoCo forward
kinematics, and measure how far the ee point (right hand + 0.1 m, the point the IK solved
for) and robosuite's `grip_site` land from the step's commanded end point (m)."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from robosuite_envs.stress.scenario import ScenarioModel

REACHABLE_M = 0.003  # steps whose IK residual is above this (out-of-reach targets) are skipped


def fk_check(scenarios: Sequence[ScenarioModel]) -> dict[str, Any]:
    import robosuite as suite  # lazy: heavy simulator stack, only for this check

    env = suite.make("Lift", robots="Panda", has_renderer=False, has_offscreen_renderer=False,
                     use_camera_obs=False)
    try:
        env.reset()
        sim, robot = env.sim, env.robots[0]
        names = [sim.model.site_id2name(i) for i in range(sim.model.nsite)]
        site = sim.model.site_name2id(next(n for n in names if n.endswith("right_grip_site")))
        hand = sim.model.body_name2id(next(sim.model.body_id2name(i) for i in range(sim.model.nbody)
                                           if (sim.model.body_id2name(i) or "").endswith("right_hand")))
        point, grip = [], []
        for s in scenarios:
            for st in s.steps:
                q = st.sense.get("robot", {}).get("q") if st.sense else None
                if st.motion is None or q is None or (st.motion.ik_residual_m or 0.0) > REACHABLE_M:
                    continue
                robot.set_robot_joint_positions(np.asarray(q, float))
                sim.forward()
                target = np.asarray(st.motion.end, float)
                R = np.asarray(sim.data.body_xmat[hand]).reshape(3, 3)
                p = np.asarray(sim.data.body_xpos[hand]) + R @ np.array([0.0, 0.0, 0.1])
                point.append(float(np.linalg.norm(p - target)))
                grip.append(float(np.linalg.norm(np.asarray(sim.data.site_xpos[site]) - target)))
    finally:
        env.close()
    return {"steps": len(point),
            "ee_point_error_m": {"max": max(point, default=0.0), "mean": float(np.mean(point)) if point else 0.0},
            "grip_site_error_m": {"max": max(grip, default=0.0), "mean": float(np.mean(grip)) if grip else 0.0}}
