"""Shield(..., motion_filter=CBFQPFilter(...)): semantic monitors and the CBF-QP in one call."""

import numpy as np

from ir.enums import ActionTag, Verdict
from qp_filter import CBFQPFilter, PandaModel, barriers_from_limits
from semantics.action import SemanticAction
from shield.shield import Shield
from semantics.state_io import state_from_dict


def _state(q, dq):
    return state_from_dict({"containers": {}, "robot": {"holding": None, "q": list(q), "dq": list(dq),
                                                          "ee": {"x_m": 0.5, "y_m": 0.0, "z_m": 0.5,
                                                                 "speed_m_s": 0.0}}})


def test_shield_applies_the_cbf_qp():
    pm = PandaModel.load()
    f = CBFQPFilter(pm, barriers_from_limits(pm))
    sh = Shield([], motion_filter=f)
    q = np.array([0.0, 0.2, 0.0, -2.0, 0.0, 2.0, 0.8])
    dq = np.zeros(7)
    dq[3] = 2.17  # joint 4 at its speed limit
    u = np.zeros(7)
    u[3] = 80.0  # pushing it faster
    d = sh.filter(SemanticAction(ActionTag.MOVE, speed_m_s=0.1), _state(q, dq), command=u)
    assert d.verdict is not Verdict.BLOCK
    assert d.motion_status == "modified"
    direct = f.filter(q, dq, u)
    np.testing.assert_allclose(d.command, direct.u, atol=1e-6)
    assert d.command[3] < 80.0
