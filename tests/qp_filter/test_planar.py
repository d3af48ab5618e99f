"""2-link planar arm: the filter against closed-form answers."""

import numpy as np
import pytest

from qp_filter import CBFQPFilter, JointPositionLimits, JointVelocityLimits, WorkspaceBox
from qp_filter.planar import analytic_mass, planar_two_link


@pytest.fixture
def arm():
    return planar_two_link()


def test_mass_matrix_and_fk_are_analytic(arm):
    for q in ([0.3, 0.7], [-1.2, 2.0], [0.0, 0.0]):
        q = np.array(q)
        t = arm.compute(q, np.zeros(2), ["ee"])
        np.testing.assert_allclose(t.M, analytic_mass(q), atol=1e-12)
        np.testing.assert_allclose(t.Minv @ t.M, np.eye(2), atol=1e-12)
        tip = [np.cos(q[0]) + np.cos(q.sum()), np.sin(q[0]) + np.sin(q.sum()), 0.0]
        np.testing.assert_allclose(t.frames["ee"].p, tip, atol=1e-12)


def test_single_active_velocity_row_matches_projection(arm):
    """One active row a.tau >= b: the QP optimum is tau_ref + (b - a.tau_ref)/|a|^2 a."""
    f = CBFQPFilter(arm, [JointVelocityLimits(arm.v_max, k=10.0)])
    q, dq = np.array([0.2, 0.5]), np.array([1.9, 0.0])  # joint 1 near +2 rad/s
    u_ref = np.array([20.0, 0.0])  # would accelerate joint 1 further
    r = f.filter(q, dq, u_ref)
    assert r.status == "modified"
    M = analytic_mass(q)
    Minv = np.linalg.inv(M)
    # row: -ddq1 >= -k (v_max - dq1), ddq1 = e1 Minv tau (no gravity, no Coriolis at dq2 = 0? keep bias)
    t = arm.compute(q, dq)
    a = -Minv[0]
    b = -10.0 * (2.0 - 1.9) + a @ t.bias
    expect = u_ref + max(0.0, b - a @ u_ref) / (a @ a) * a
    np.testing.assert_allclose(r.u, expect, atol=1e-5)
    assert "dq1_max" in r.active
    assert -(Minv @ (r.u - t.bias))[0] >= -10.0 * 0.1 - 1e-6


def test_joint_position_hocbf_row_is_exact(arm):
    """The torque the filter returns makes hdd + (k1+k2) hd + k1 k2 h = 0 on the active row."""
    k1 = k2 = 3.0
    f = CBFQPFilter(arm, [JointPositionLimits(arm.q_min, arm.q_max, k1, k2)])
    q, dq = np.array([2.3, 0.1]), np.array([0.5, 0.0])
    r = f.filter(q, dq, np.array([30.0, 0.0]))
    t = arm.compute(q, dq)
    ddq = t.Minv @ (r.u - t.bias)
    h, hd = 2.5 - q[0], -dq[0]
    assert -ddq[0] + (k1 + k2) * hd + k1 * k2 * h == pytest.approx(0.0, abs=1e-5)
    assert r.active == ("q1_max",)


def test_safe_reference_returned_unchanged(arm):
    f = CBFQPFilter(arm, [JointPositionLimits(arm.q_min, arm.q_max), JointVelocityLimits(arm.v_max)])
    q, dq, u = np.array([0.1, -0.2]), np.array([0.1, 0.0]), np.array([1.0, -0.5])
    r = f.filter(q, dq, u)
    assert r.status == "pass" and not r.intervened
    np.testing.assert_array_equal(r.u, u)
    f2 = CBFQPFilter(arm, f.barriers, skip_if_safe=False)  # solve anyway: same answer
    r2 = f2.filter(q, dq, u)
    assert r2.status == "modified"
    np.testing.assert_allclose(r2.u, u, atol=1e-5)


def test_workspace_row_uses_jacobian_and_drift(arm):
    """tip x <= 1.5 with the tip moving out: the returned torque satisfies the HOCBF."""
    f = CBFQPFilter(arm, [WorkspaceBox("ee", [-3, -3, -1], [1.5, 3, 1], 2.0, 2.0)])
    q, dq = np.array([-0.6, 0.9]), np.array([0.8, -0.3])
    r = f.filter(q, dq, np.array([40.0, -40.0]))
    t = arm.compute(q, dq, ["ee"])
    fr = t.frames["ee"]
    ddq = t.Minv @ (r.u - t.bias)
    a = fr.J[:3] @ ddq + fr.a0[:3]
    lhs = -a[0] + 4.0 * (-fr.v[0]) + 4.0 * (1.5 - fr.p[0])
    assert lhs >= -1e-5


def test_a_late_answer_is_void_and_brakes(arm):
    """A deadline the call cannot meet (1 ns) turns every answer, safe or modified, into the
    braking fallback, with the reason; without a deadline the same call passes."""
    from qp_filter.brake import brake_torque

    q, dq, u_ref = np.array([0.2, 0.5]), np.array([0.3, -0.2]), np.array([1.0, 0.5])
    free = CBFQPFilter(arm, [JointVelocityLimits(arm.v_max, k=10.0)])
    assert free.filter(q, dq, u_ref).status == "pass"
    late = CBFQPFilter(arm, [JointVelocityLimits(arm.v_max, k=10.0)], deadline_s=1e-9)
    r = late.filter(q, dq, u_ref)
    assert r.status == "brake" and r.braking and "deadline missed" in r.reason
    np.testing.assert_allclose(r.u, brake_torque(arm.compute(q, dq), dq, arm.tau_max, k=late.brake_gain))
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="deadline_s"):
            CBFQPFilter(arm, [JointVelocityLimits(arm.v_max)], deadline_s=bad)
    for bad in (True, False, np.bool_(True), "0.002"):  # a bool is not 1 s
        with pytest.raises(TypeError, match="deadline_s"):
            CBFQPFilter(arm, [JointVelocityLimits(arm.v_max)], deadline_s=bad)
