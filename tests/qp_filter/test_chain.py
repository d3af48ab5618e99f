"""The packed serial chain (qp_filter/chain.py) and the compiled recursion on it
(qp_filter/pass_kernel.py) agree with the filter's Pinocchio model: forward dynamics with
armature, damping and a lumped payload, and the grasp point's velocity and classical
acceleration, on generated states (stated tolerance: 1e-9 relative)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qp_filter import PandaModel
from qp_filter.chain import SerialChain

pass_kernel = pytest.importorskip("qp_filter.pass_kernel")  # numba (a robosuite dependency)
pin = pytest.importorskip("pinocchio")

TOL = 1e-9  # relative: |x_kernel - x_pinocchio|inf <= TOL (1 + |x|inf)


@pytest.fixture(scope="module")
def pm() -> PandaModel:
    m = PandaModel.load()
    m.set_armature(np.array([5.0 / (i + 1) for i in range(7)]))
    m.damping = np.array([0.1] * 5 + [0.01] * 2)
    m.attach_payload("right_hand", 0.9, np.array([0.01, -0.02, 0.06]), np.diag([3e-3, 2e-3, 1e-3]))
    return m


def _state(pm: PandaModel, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return (rng.uniform(pm.q_min, pm.q_max), rng.uniform(-1, 1, 7) * pm.v_max,
            rng.uniform(-1, 1, 7) * pm.tau_max)


def _packed(pm: PandaModel, ch: SerialChain) -> np.ndarray:
    """The chain as the kernel's parameter vector P (`pass_kernel.pack`, no rows)."""
    n = 7
    chain = (ch.R_p, ch.p_p, ch.I6, ch.armature, pm.damping, -pm.tau_max, pm.tau_max, ch.gravity)
    return pass_kernel.pack(chain, ch.axis, np.zeros(5), np.zeros((0, 3 * n)), np.zeros(0), np.zeros((0, 8 + n)))[0]


def _aba(pm: PandaModel, ch: SerialChain, q: np.ndarray, dq: np.ndarray, u: np.ndarray,
         ws: np.ndarray) -> np.ndarray:
    ddq = np.zeros(7)
    pass_kernel.aba_flat(_packed(pm, ch), ch.axis, q, dq, u - pm.damping * dq, ddq, ws)
    return ddq


def test_the_panda_is_a_serial_chain_and_a_tree_is_not(pm):
    ch = SerialChain.of(pm)
    assert ch is not None and ch.I6.shape == (7, 6, 6) and list(ch.axis) == [2] * 7
    assert np.allclose(ch.armature, pm.pin_model.armature)
    assert SerialChain.of(_Wrapped(pin.buildSampleModelHumanoid())) is None  # free flyer, branches


class _Wrapped:
    """Only what SerialChain.of reads."""

    def __init__(self, m: object) -> None:
        self.pin_model = m


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1))
def test_forward_dynamics_agrees_with_the_filters_model(pm, seed):
    """ddq = M^-1 (u - bias) of the filter's model (computeAllTerms, Cholesky, damping in bias)."""
    ch = SerialChain.of(pm)
    q, dq, u = _state(pm, seed)
    Minv, bias = pm.dynamics(q, dq)
    ref = Minv @ (u - bias)
    got = _aba(pm, ch, q, dq, u, pass_kernel.workspace(7))
    assert np.abs(got - ref).max() <= TOL * (1.0 + np.abs(ref).max())


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1))
def test_point_motion_agrees_with_pinocchios_frame_queries(pm, seed):
    """[v_p; w; a_p; dw/dt] (LOCAL_WORLD_ALIGNED, classical) of the grasp point at the computed
    ddq equals getFrameVelocity / getFrameClassicalAcceleration after forwardKinematics(q, dq, ddq)."""
    ch = SerialChain.of(pm)
    q, dq, u = _state(pm, seed)
    ws = pass_kernel.workspace(7)
    ddq = _aba(pm, ch, q, dq, u, ws)
    j, r = pm.point_placement("ee")
    out = np.zeros(12)
    pass_kernel.point_motion(ws, 7, j, r[0], r[1], r[2], _packed(pm, ch), out, 0)
    m, d = pm.pin_model, pm.pin_model.createData()
    pin.forwardKinematics(m, d, q, dq, ddq)
    pin.updateFramePlacements(m, d)
    fid = pm._frame_ids["ee"]
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    v = pin.getFrameVelocity(m, d, fid, lwa)
    a = pin.getFrameClassicalAcceleration(m, d, fid, lwa)
    ref = np.r_[v.linear, v.angular, a.linear, a.angular]
    assert np.abs(out - ref).max() <= TOL * (1.0 + np.abs(ref).max())


def test_pack_round_trips_the_sparse_joint_rows():
    """The CSR copy of W gives W z + c (the joint rows' margins) to rounding."""
    rng = np.random.default_rng(0)
    W = np.zeros((6, 9))
    W[0, 1], W[2, 4], W[2, 5], W[5, 8] = 1.5, -2.0, 0.25, 3.0
    c, z = rng.normal(size=6), rng.normal(size=9)
    n = 3
    chain = (np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 6, 6)), np.ones(n), np.zeros(n),
             -np.ones(n), np.ones(n), np.zeros(3))
    P, I = pass_kernel.pack(chain, np.zeros(n, dtype=np.int64), np.zeros(5), W, c, np.zeros((0, 8 + n)))
    y = W @ z + c
    worst, hmin, bmax = pass_kernel._joint_rows(P, I, z, 0)
    np.testing.assert_allclose([worst, hmin, bmax], [y[4:].min(), y[:2].min(), np.abs(y).max()], rtol=1e-14)
