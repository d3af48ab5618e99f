"""qp_filter: a CBF-QP safety filter over Pinocchio dynamics, solved with OSQP.

    pm = PandaModel.load()
    f = CBFQPFilter(pm, barriers_from_limits(pm, speed_limit_m_s=0.1, workspace_box=(lo, hi)))
    r = f.filter(q, dq, u_ref)   # -> FilterResult(u, status, active, slack, solve_time_s, ...)

Heavy imports (pinocchio, osqp, mujoco) happen inside the functions that need them.
"""

from qp_filter.barriers import (Barrier, ClearanceBarrier, EESpeedLimit, JointPositionLimits, JointVelocityLimits,
                                KeepOutBox, TorqueLimits, WorkspaceBox)
from qp_filter.filter import CBFQPFilter
from qp_filter.geometry import Box, Sphere
from qp_filter.model import PandaModel, RobotModel
from qp_filter.qp import QPSettings
from qp_filter.result import FilterResult
from qp_filter.specs import CBFGains, MotionLimits, barriers_from_limits, limits_from_specs

__all__ = ["Barrier", "Box", "CBFGains", "CBFQPFilter", "ClearanceBarrier", "EESpeedLimit", "FilterResult",
           "JointPositionLimits", "JointVelocityLimits", "KeepOutBox", "MotionLimits", "PandaModel",
           "QPSettings", "RobotModel", "Sphere", "TorqueLimits", "WorkspaceBox", "barriers_from_limits",
           "limits_from_specs"]
