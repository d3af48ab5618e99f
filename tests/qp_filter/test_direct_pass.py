"""The direct pass test (joint limits + speed caps: margins without building any row) gives
the rows' own margins, implies the QP's optimum is u_ref, and changes no answer; the filter's
status vocabulary maps onto the shield's verdicts."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ir.enums import Verdict
from qp_filter import CBFQPFilter, PandaModel, barriers_from_limits
from qp_filter.baselines import daqp_reference
from qp_filter.result import BRAKE, MODIFIED, PASS, MotionStatus
from qp_filter.terms import Terms


def _lab(pm: PandaModel, **kw: Any) -> CBFQPFilter:
    """The robosuite lab set: joint position and velocity limits and two speed caps."""
    return CBFQPFilter(pm, barriers_from_limits(pm, speed_limit_m_s=0.3, tilt_rate_limit_deg_s=60.0), **kw)


@pytest.fixture(scope="module")
def pm() -> PandaModel:
    return PandaModel.load()


def _state(pm: PandaModel, rng: np.random.Generator, speed: float) -> tuple[np.ndarray, np.ndarray]:
    q = rng.uniform(pm.q_min + 0.05, pm.q_max - 0.05)
    return q, rng.uniform(-1, 1, 7) * speed * pm.v_max


def test_the_lab_set_takes_the_direct_path(pm):
    f = _lab(pm)
    assert f._direct and all(b.direct_nominal for b, *_ in f._views)
    full = CBFQPFilter(pm, barriers_from_limits(pm, workspace_box=((0.1, -0.5, 0.0), (0.8, 0.5, 0.9))))
    assert not full._direct


def test_direct_margins_equal_the_rows_margins(pm):
    """Barrier.nominal's margin and h are the filled row's a ddq - b and h, for any ddq."""
    f, rng = _lab(pm), np.random.default_rng(3)
    for _ in range(20):
        q, dq = _state(pm, rng, 0.5)
        t = f._fill(q, dq)
        ddq = rng.normal(scale=5.0, size=7)
        motion = Terms(t.q, t.dq, t.slot, None, t.K, None, t.Minv, t.bias)
        for bar, A, b, h, _ in f._views:
            hn, mn = np.zeros(bar.size), np.zeros(bar.size)
            bmax = bar.nominal(motion, ddq, hn, mn)
            np.testing.assert_allclose(mn, A @ ddq - b, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(hn, h, rtol=0, atol=1e-14)
            assert bmax == pytest.approx(float(np.abs(b).max()), rel=1e-12, abs=1e-12)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1), spread=st.sampled_from([0.0, 1.0, 10.0, 80.0]),
       speed=st.sampled_from([0.0, 0.1, 0.4]))
def test_direct_pass_implies_the_qp_returns_u_ref(pm, seed, spread, speed):
    """Whenever the direct test passes, every torque row holds at u_ref and DAQP's optimum of
    the full QP is u_ref; the filter returns it unchanged on the 'pass test' path."""
    f, rng = _lab(pm), np.random.default_rng(seed)
    q, dq = _state(pm, rng, speed)
    bias = pm.dynamics(q, dq)[1]
    u = np.clip(bias + rng.normal(scale=spread, size=7), f.torque.lower, f.torque.upper)
    if not f.passes_nominal(q, dq, u):
        return
    A, lb, _, _ = f.rows(q, dq)
    assert (A @ u - lb).min() >= 0.0
    x = daqp_reference(A, lb, u, f.torque.lower, f.torque.upper)
    assert x is not None
    np.testing.assert_allclose(x, u, atol=1e-7)
    r = f.filter(q, dq, u)
    assert r.status == PASS and r.path == "pass test"
    np.testing.assert_array_equal(r.u, u)


def test_direct_pass_test_never_changes_an_answer(pm):
    on, off = _lab(pm), _lab(pm, pass_test=False)
    rng, seen = np.random.default_rng(7), set()
    for i in range(300):
        q, dq = _state(pm, rng, 0.3)
        u = pm.dynamics(q, dq)[1] + rng.normal(scale=(0.0, 2.0, 40.0)[i % 3], size=7)
        a, b = on.filter(q, dq, u), off.filter(q, dq, u)
        assert a.status == b.status, (a.path, b.path)
        np.testing.assert_allclose(a.u, b.u, atol=1e-9)
        seen.add(a.path)
    assert {"pass test", "active set"} <= seen, seen


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", [0, 1, 2])
def test_a_non_finite_input_brakes_on_the_direct_path(pm, bad, where):
    f = _lab(pm, saturate_reference=True)  # saturation would turn an infinite u_ref finite
    x = [np.zeros(7), np.zeros(7), pm.dynamics(np.zeros(7), np.zeros(7))[1].copy()]
    x[where][3] = bad
    r = f.filter(*x)
    assert r.status == BRAKE and r.solver_status == "invalid_input"


def test_huge_finite_inputs_are_not_called_non_finite(pm):
    """The one-sum finiteness check overflows on huge finite entries; the exact check decides."""
    f = _lab(pm)
    r = f.filter(np.zeros(7), np.zeros(7), np.full(7, 1e308))
    assert r.solver_status != "invalid_input"


def test_statuses_map_onto_the_shield_verdicts():
    assert [s.verdict for s in MotionStatus] == [Verdict.PASS, Verdict.MODIFY, Verdict.BLOCK]
    assert (PASS, MODIFIED, BRAKE) == ("pass", "modified", "brake")  # the JSON strings, unchanged
    assert str(MODIFIED) == "modified" and f"{BRAKE}" == "brake"
