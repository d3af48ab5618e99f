"""A 2-link planar arm (revolute z joints, point masses at the link tips, gravity along -y)
whose dynamics are known in closed form; used to test the filter against analytic answers.

With c2 = cos q2 and point masses m1 at l1, m2 at the tip:
    M11 = m1 l1^2 + m2 (l1^2 + l2^2 + 2 l1 l2 c2),  M12 = m2 (l2^2 + l1 l2 c2),  M22 = m2 l2^2
"""

from __future__ import annotations

import numpy as np

from qp_filter.model import RobotModel


def planar_two_link(l1: float = 1.0, l2: float = 1.0, m1: float = 1.0, m2: float = 1.0,
                    q_lim: float = 2.5, v_max: float = 2.0, tau_max: float = 50.0,
                    gravity: bool = False) -> RobotModel:
    import pinocchio as pin  # lazy: heavy dependency (~0.5 s to import)

    model = pin.Model()
    model.gravity.linear = np.array([0.0, -9.81, 0.0]) if gravity else np.zeros(3)
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "joint1")
    model.appendBodyToJoint(j1, pin.Inertia(m1, np.array([l1, 0.0, 0.0]), np.zeros((3, 3))), pin.SE3.Identity())
    model.addBodyFrame("link1", j1, pin.SE3.Identity(), 0)
    j2 = model.addJoint(j1, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([l1, 0.0, 0.0])), "joint2")
    model.appendBodyToJoint(j2, pin.Inertia(m2, np.array([l2, 0.0, 0.0]), np.zeros((3, 3))), pin.SE3.Identity())
    model.addBodyFrame("link2", j2, pin.SE3.Identity(), model.getFrameId("link1"))
    rm = RobotModel(model, np.full(2, -q_lim), np.full(2, q_lim), np.full(2, v_max), np.full(2, tau_max))
    rm.add_point("ee", "link2", (l2, 0.0, 0.0))
    return rm


def analytic_mass(q: np.ndarray, l1: float = 1.0, l2: float = 1.0, m1: float = 1.0, m2: float = 1.0) -> np.ndarray:
    c2 = np.cos(q[1])
    m11 = m1 * l1 ** 2 + m2 * (l1 ** 2 + l2 ** 2 + 2 * l1 * l2 * c2)
    m12 = m2 * (l2 ** 2 + l1 * l2 * c2)
    return np.array([[m11, m12], [m12, m2 * l2 ** 2]])
