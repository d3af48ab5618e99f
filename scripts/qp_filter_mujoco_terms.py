"""Could the filter reuse MuJoCo's terms under robosuite? (docs/qp_filter.md, robosuite section)

Scripted PourLiquid with the torque filter on (`policy.motion.torque_filter`). At each filter
call, first (so as cache-cold as the filter itself) one candidate operation is timed in turn
(thread CPU time): an empty call, `pin.aba`, `mujoco.mj_solveM` (the substep's factor in
data.qLD), `np.linalg.solve` on the OSC controller's 7x7 arm mass matrix. Then the
accelerations both MuJoCo routes give for the clipped command are compared with the filter's
own ddq = M^-1 (u - bias). Also printed: what a dynamics-free window bound would face, |dq|_1,
the per-call command step |u - u_prev|inf and the joint rows' exact margins (rad/s^2):
    PYTHONPATH=$PWD .venv/bin/python scripts/qp_filter_mujoco_terms.py --steps 120
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np

CLOCK = time.thread_time_ns


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="PourLiquid")
    ap.add_argument("--steps", type=int, default=120)
    args = ap.parse_args()
    import mujoco  # lazy: heavy
    import pinocchio as pin  # lazy: heavy

    from policy.envs_adapter import make_env, make_expert
    from policy.motion import torque_filter

    env = make_env(args.task, 0)
    env.reset()
    expert = make_expert(args.task, env)
    expert.reset()
    err_block: list[float] = []
    err_tree: list[float] = []
    dq1: list[float] = []
    du: list[float] = []
    margin: list[float] = []
    prev: list[np.ndarray] = []
    with torque_filter(env) as tf:
        filt = tf.wrapper.filter
        inner = filt.filter
        ctrl = env.robots[0].composite_controller.part_controllers["right"]
        mjm, mjd = env.sim.model._model, env.sim.data._data
        vidx = np.asarray(env.robots[0]._ref_joint_vel_indexes)
        pm = filt.model
        x, y = np.zeros((1, mjm.nv)), np.zeros((1, mjm.nv))
        ops = {"empty": lambda q, dq, u: None,
               "pin.aba": lambda q, dq, u: pin.aba(pm.pin_model, pm._data, q, dq, u - pm.damping * dq),
               "mj_solveM": lambda q, dq, u: mujoco.mj_solveM(mjm, mjd, x, y),
               "np.linalg.solve(M_arm)": lambda q, dq, u: np.linalg.solve(ctrl.mass_matrix, u)}
        names = list(ops)
        times: dict[str, list[int]] = {k: [] for k in names}

        def probe(q, dq, u):  # type: ignore[no-untyped-def]
            name = names[len(err_block) % len(names)]
            t0 = CLOCK()
            ops[name](q, dq, u)
            times[name].append(CLOCK() - t0)
            uc = np.clip(u, filt._lo, filt._hi)
            Minv, bias = pm.dynamics(q, dq)
            ref = Minv @ (uc - bias)
            b_mj = mjd.qfrc_bias[vidx] + pm.damping * dq
            err_block.append(float(np.abs(np.linalg.solve(ctrl.mass_matrix, uc - b_mj) - ref).max()))
            y[:] = 0.0
            y[0, vidx] = uc - b_mj
            mujoco.mj_solveM(mjm, mjd, x, y)
            err_tree.append(float(np.abs(x[0, vidx] - ref).max()))
            dq1.append(float(np.abs(dq).sum()))
            if prev:
                du.append(float(np.abs(uc - prev[0]).max()))
            prev[:] = [uc]
            y_aff = filt._affine(q, dq, ref)
            margin.append(float(y_aff[2 * (y_aff.size // 3):].min()))
            return inner(q, dq, u)

        filt.filter = probe
        for _ in range(args.steps):
            if env.step(expert.act())[2]:
                break
        del filt.filter
    pct = lambda a: [round(float(v), 7) for v in np.percentile(a, [50, 99, 100])]  # noqa: E731
    print(json.dumps({"calls": len(err_block),
                      "first_in_call_cpu_median_us": {k: round(statistics.median(v) / 1e3, 2) for k, v in times.items()},
                      "arm_block_solve_vs_filter_ddq_p50_p99_max": pct(err_block),
                      "mj_solveM_tree_vs_filter_ddq_p50_p99_max": pct(err_tree),
                      "dq_l1_p50_p99_max": pct(dq1), "du_inf_p50_p99_max": pct(du),
                      "joint_row_margin_min_p1_p50": [round(float(v), 4) for v in np.percentile(margin, [0, 1, 50])],
                      "load_average": [round(v, 2) for v in os.getloadavg()]}))


if __name__ == "__main__":
    main()
