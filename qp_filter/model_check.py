"""Guard against a model mismatch: Pinocchio vs MuJoCo on the same configurations.

For random (q, dq) within the limits compares, in the robot's base frame:
forward kinematics of the grasp point (m), the arm block of the mass matrix (kg m^2), and
bias = Coriolis + gravity + joint damping (N m) against MuJoCo's qfrc_bias - qfrc_damper.
MuJoCo's other passive forces (fluid drag when the world sets density/viscosity, as
robosuite's arenas do) are not modelled; their largest size is reported as
`unmodelled_passive_nm` (drag opposes motion, so it only ever slows the arm).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from qp_filter.limits import PANDA_JOINT_NAMES
from qp_filter.model import RobotModel

if TYPE_CHECKING:  # annotations only (mujoco ships no type information)
    import mujoco


@dataclass
class MatchReport:
    samples: int
    fk_err_m: float
    mass_err: float
    bias_err: float
    mass_rel_err: float
    unmodelled_passive: float = 0.0

    def ok(self, tol: float = 1e-8) -> bool:
        return max(self.fk_err_m, self.mass_rel_err) < tol and self.bias_err < tol * 1e3

    def to_dict(self) -> dict[str, float | int]:
        return {"samples": self.samples, "fk_err_m": self.fk_err_m, "mass_err": self.mass_err,
                "mass_rel_err": self.mass_rel_err, "bias_err_nm": self.bias_err,
                "unmodelled_passive_nm": self.unmodelled_passive}


def compare_with_mujoco(pm: RobotModel, mj_model: mujoco.MjModel, mj_data: mujoco.MjData | None = None, prefix: str = "",
                        samples: int = 20, seed: int = 0, point: str = "ee", base_body: str = "base") -> MatchReport:
    import mujoco  # lazy: heavy dependency (~0.9 s to import)

    d = mj_data if mj_data is not None else mujoco.MjData(mj_model)
    jids = [mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, prefix + n) for n in PANDA_JOINT_NAMES]
    qadr = [int(mj_model.jnt_qposadr[j]) for j in jids]
    vadr = [int(mj_model.jnt_dofadr[j]) for j in jids]
    pt = pm.points[point]
    bid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, prefix + pt.body)
    base = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, prefix + base_body)
    rng = np.random.default_rng(seed)
    saved_q, saved_v = d.qpos.copy(), d.qvel.copy()
    fk = me = be = mr = up = 0.0
    M = np.zeros((mj_model.nv, mj_model.nv))
    try:
        for _ in range(samples):
            q = rng.uniform(pm.q_min, pm.q_max)
            dq = rng.uniform(-pm.v_max, pm.v_max) * 0.5
            d.qpos[:], d.qvel[:] = saved_q, 0.0
            d.qpos[qadr], d.qvel[vadr] = q, dq
            mujoco.mj_forward(mj_model, d)
            mujoco.mj_fullM(mj_model, M, d.qM)
            Mm = M[np.ix_(vadr, vadr)]
            bias_mj = (d.qfrc_bias - d.qfrc_damper - d.qfrc_spring)[vadr]
            other = (d.qfrc_passive - d.qfrc_damper - d.qfrc_spring)[vadr]
            up = max(up, float(np.abs(other).max()))
            Rb, pb = d.xmat[base].reshape(3, 3), d.xpos[base]
            p_mj = Rb.T @ (d.xpos[bid] + d.xmat[bid].reshape(3, 3) @ np.asarray(pt.offset) - pb)
            t = pm.compute(q, dq, (point,))
            M_pin = t.M
            if M_pin is None:
                raise RuntimeError("the model's terms carry no mass matrix")
            fk = max(fk, float(np.abs(t.frames[point].p - p_mj).max()))
            me = max(me, float(np.abs(M_pin - Mm).max()))
            mr = max(mr, float(np.abs(M_pin - Mm).max() / np.abs(Mm).max()))
            be = max(be, float(np.abs(t.bias - bias_mj).max()))
    finally:
        d.qpos[:], d.qvel[:] = saved_q, saved_v
        mujoco.mj_forward(mj_model, d)
    return MatchReport(samples, fk, me, be, mr, up)
