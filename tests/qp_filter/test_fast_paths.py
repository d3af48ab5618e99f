"""The fast paths change no answer: the certified pass test, the stacked frame terms, the
state-affine joint rows, the cold-start active set and the screened OSQP tail."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qp_filter.baselines import daqp_reference
from qp_filter.timing import full_filter, nominal_states, record_states
from qp_filter.filter import CBFQPFilter


@pytest.fixture(scope="module")
def panda():
    f, _ = full_filter(skip_if_safe=True)
    return f


@pytest.fixture(scope="module")
def states():
    return record_states(episodes=2, steps=120)


def _exact(f: CBFQPFilter, q: np.ndarray, dq: np.ndarray, u: np.ndarray) -> np.ndarray:
    A, lb, _, _ = f.rows(q, dq)
    x = daqp_reference(A, lb, u, f.torque.lower, f.torque.upper)
    assert x is not None
    return x


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1), spread=st.sampled_from([0.0, 0.5, 3.0, 30.0]),
       speed=st.sampled_from([0.0, 0.2, 1.0]))
def test_pass_test_implies_the_qp_returns_u_ref(panda, seed, spread, speed):
    """Whenever the cheap acceleration-space test passes, the full QP's optimum is u_ref and
    every torque row holds at it."""
    f = panda
    rng = np.random.default_rng(seed)
    pm = f.model
    for _ in range(200):  # a configuration inside the safe set (else every step is unsafe)
        q = rng.uniform(pm.q_min + 0.1, pm.q_max - 0.1)
        if f.barrier_values(q, np.zeros(7)).min() > 0.02:
            break
    dq = rng.uniform(-1, 1, 7) * speed * pm.v_max
    t = f._fill(q, dq)
    u = np.clip(t.bias + rng.normal(scale=spread, size=7), f.torque.lower, f.torque.upper)
    if not f.passes_nominal(q, dq, u):
        return
    A, lb, _, _ = f.rows(q, dq)
    assert (A @ u - lb).min() >= 0.0
    np.testing.assert_allclose(_exact(f, q, dq, u), u, atol=1e-7)
    r = f.filter(q, dq, u)
    assert r.status == "pass" and r.path == "pass test"
    np.testing.assert_array_equal(r.u, u)


def test_pass_test_fires_on_most_nominal_steps(panda, states):
    """Holding still (u_ref = bias) along the recorded trajectories: the cheap test answers
    on most steps, and never where the full torque-row check would not pass."""
    f = panda
    paths: dict[str, int] = {}
    for q, dq, u in nominal_states(f, states):
        r = f.filter(q, dq, u)
        paths[r.path] = paths.get(r.path, 0) + 1
        if r.path == "pass test":
            A, lb, _, _ = f.rows(q, dq)
            assert (A @ u - lb).min() >= 0.0
    assert paths.get("pass test", 0) >= 0.8 * len(states), paths


def test_pass_test_never_changes_an_answer(states):
    on, _ = full_filter(skip_if_safe=True)
    off, _ = full_filter(skip_if_safe=True, pass_test=False)
    seen = set()
    for q, dq, u in states[::2] + nominal_states(on, states[::3]):
        a, b = on.filter(q, dq, u), off.filter(q, dq, u)
        assert a.status == b.status
        np.testing.assert_allclose(a.u, b.u, atol=1e-9)
        seen.add(a.path)
    assert {"pass test", "active set"} <= seen


def test_stacked_terms_equal_per_frame_pinocchio(panda):
    """The stacked [J | v | a0] arrays are Pinocchio's own frame queries, and two names for
    one body point share a slot."""
    f = panda
    pm, rng = f.model, np.random.default_rng(4)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    m, d = pm.pin_model, pm._data
    assert pm._frame_ids["ee"] == pm._frame_ids["s_ee"]
    for _ in range(5):
        q, dq = rng.uniform(pm.q_min, pm.q_max), rng.normal(size=7)
        t = pm.compute(q, dq, f.frames)
        assert t.slot["ee"] == t.slot["s_ee"]
        for name in f.frames:
            fid = pm._frame_ids[name]
            fr = t.frames[name]
            np.testing.assert_array_equal(fr.J, pin.getFrameJacobian(m, d, fid, lwa))
            np.testing.assert_array_equal(fr.a0, pin.getFrameClassicalAcceleration(m, d, fid, lwa).vector)
            np.testing.assert_array_equal(fr.p, d.oMf[fid].translation)
            np.testing.assert_allclose(np.r_[fr.v, fr.w], fr.J @ dq, atol=1e-13)
        np.testing.assert_allclose(t.M, t.M.T, atol=0)
        np.testing.assert_allclose(t.Minv @ t.M, np.eye(7), atol=1e-9)


def test_affine_joint_rows_equal_their_fill(panda, states):
    f = panda
    for q, dq, _ in states[::25]:
        t = f._fill(q, dq)
        for bar, sl in zip(f.barriers, f._slices):
            A, b, h = np.zeros((bar.size, 7)), np.zeros(bar.size), np.zeros(bar.size)
            bar.fill(t, A, b, h)
            np.testing.assert_array_equal(A, f._A[sl])
            np.testing.assert_allclose(b, f._b[sl], rtol=1e-13, atol=1e-12)
            np.testing.assert_allclose(h, f._h[sl], rtol=0, atol=1e-14)


def test_cold_start_and_qp_paths_give_the_exact_optimum(states):
    f, _ = full_filter()
    seen = set()
    for i, (q, dq, u) in enumerate(states):
        r = f.filter(q, dq, u)
        seen.add(r.path)
        if r.status == "modified" and (i % 10 == 0 or r.path != "active set"):
            np.testing.assert_allclose(r.u, _exact(f, q, dq, u), atol=1e-6)
    assert "active set" in seen


@pytest.mark.parametrize("screen_rows", [1, 24])
def test_screened_osqp_matches_the_full_qp(states, screen_rows):
    """437 rows, the active-set warm start off: OSQP sees a subset; whatever it misses is
    added and re-solved, and the answer is the full QP's optimum on every row."""
    f, clear = full_filter(obstacles=48, warm_active_set=False, screen_rows=screen_rows)
    assert clear == 400 and f.qp_screen is not None
    for q, dq, u in states[::12]:
        r = f.filter(q, dq, u)
        A, lb, _, _ = f.rows(q, dq)
        assert r.status == "modified", r.reason
        assert (A @ r.u - lb).min() >= -f.feas_tol
        np.testing.assert_allclose(r.u, _exact(f, q, dq, u), atol=1e-4)
    assert f.screen_stats["screened"] > 0
    if screen_rows == 1:
        assert f.screen_stats["added_rows"] > 0  # one row never suffices: the loop added the rest


def test_an_answer_that_misses_a_row_is_never_returned(panda, states, monkeypatch):
    """If a solver path returned a point that violates a row, the filter's own residual
    check on all rows brakes instead, naming the rows."""
    f, _ = full_filter()
    q, dq, u = states[60]
    assert f.filter(q, dq, u).status == "modified"
    monkeypatch.setattr(f, "_solve", lambda u_ref: (u_ref.copy(), 0.0, "solved (fake)", True, "fake", None))
    r = f.filter(q, dq, u)
    assert r.status == "brake" and "unmet" in r.reason and r.unmet
