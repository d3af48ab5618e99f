"""Barrier library: one class per file, each with its math in the module docstring."""

from qp_filter.barriers.base import Barrier
from qp_filter.barriers.clearance import ClearanceBarrier
from qp_filter.barriers.ee_speed import EESpeedLimit
from qp_filter.barriers.joint_position import JointPositionLimits
from qp_filter.barriers.joint_velocity import JointVelocityLimits
from qp_filter.barriers.keepout_box import KeepOutBox
from qp_filter.barriers.torque_limits import TorqueLimits
from qp_filter.barriers.workspace_box import WorkspaceBox

__all__ = [
           "Barrier",
           "ClearanceBarrier",
           "EESpeedLimit",
           "JointPositionLimits",
           "JointVelocityLimits",
           "KeepOutBox",
           "TorqueLimits",
           "WorkspaceBox",
]
