"""Panda model vs MuJoCo, and the filter's QP hygiene on the full barrier set."""

import mujoco
import numpy as np
import pytest

from qp_filter import PandaModel
from qp_filter.timing import full_filter
from qp_filter.limits import PANDA_TORQUE_LIMIT
from qp_filter.model import robosuite_panda_xml
from qp_filter.model_check import compare_with_mujoco


def test_panda_limits_are_finite_and_published():
    pm = PandaModel.load()
    assert np.all(np.isfinite(pm.v_max)) and np.all(np.isfinite(pm.tau_max))
    assert pm.v_max[0] == 2.175 and pm.v_max[6] == 2.61
    assert np.all(pm.tau_max <= PANDA_TORQUE_LIMIT)  # and the MJCF motors' 80 N m
    assert pm.q_min[3] == pytest.approx(-3.0718)


def test_pinocchio_matches_bare_mujoco():
    mj = mujoco.MjModel.from_xml_path(str(robosuite_panda_xml()))
    rep = compare_with_mujoco(PandaModel.load(), mj, samples=10)
    assert rep.fk_err_m < 1e-10 and rep.mass_err < 1e-10 and rep.bias_err < 1e-9
    assert rep.ok()


def test_armature_and_payload_enter_the_mass_matrix():
    pm = PandaModel.load()
    q = np.array([0.1, 0.3, -0.2, -2.0, 0.1, 1.8, 0.5])
    M0 = pm.compute(q, np.zeros(7)).M
    pm.set_armature(np.full(7, 0.5))
    M1 = pm.compute(q, np.zeros(7)).M
    np.testing.assert_allclose(np.diag(M1 - M0), 0.5, atol=1e-12)
    t = pm.compute(q, np.zeros(7))
    np.testing.assert_allclose(t.Minv @ t.M, np.eye(7), atol=1e-9)
    pm.attach_payload("right_hand", 1.0, np.array([0, 0, 0.05]), np.eye(3) * 1e-3)
    assert pm.compute(q, np.zeros(7)).M[0, 0] > M1[0, 0]


def test_solver_set_up_once_and_rows_met():
    f, _ = full_filter()
    solver = f.qp.solver
    rng = np.random.default_rng(3)
    pm = f.model
    for _ in range(30):
        q = rng.uniform(pm.q_min + 0.3, pm.q_max - 0.3)
        dq = rng.normal(scale=0.3, size=7)
        r = f.filter(q, dq, rng.normal(scale=40, size=7))
        assert f.qp.solver is solver  # updated in place, never rebuilt
        assert np.all(np.abs(r.u) <= pm.tau_max + 1e-9)
        if r.status == "modified":
            A, lb, _, _ = f.rows(q, dq)
            assert (A @ r.u - lb).min() >= -f.feas_tol


def test_qp_tolerances_are_tight():
    f, _ = full_filter()
    assert f.qp.s.eps_abs < 1e-3 and f.qp.s.polish and f.feas_tol <= 1e-5


def test_safe_reference_unchanged_on_panda():
    f, _ = full_filter()
    pm = f.model
    q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])  # grasp point above the hot-plate column
    assert f.barrier_values(q, np.zeros(7)).min() > 0  # a safe state
    dq = np.zeros(7)
    u_ref = pm.compute(q, dq).bias + 0.5  # hold against gravity, gently
    f.skip_if_safe = True
    r = f.filter(q, dq, u_ref)
    assert r.status == "pass" and r.active == ()
    np.testing.assert_array_equal(r.u, u_ref)
    f.skip_if_safe = False  # the QP itself returns it too, within solver tolerance
    r2 = f.filter(q, dq, u_ref)
    np.testing.assert_allclose(r2.u, u_ref, atol=1e-4)
