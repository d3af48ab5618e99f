"""The robosuite wrapper's fast path: `CBFQPFilter.compiled_torque` / `compiled_pass_function`
answer exactly where `filter` answers on its path "compiled pass test" (same torque, same min
h) and None everywhere else (the filter then decides); `FilterStats` counts those passes as
passes; the state reader's views show the current MuJoCo state; end to end on a robosuite env
with the lab barrier set every filtered torque equals a full filter's answer."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qp_filter import CBFQPFilter, PandaModel, barriers_from_limits
from qp_filter.result import COMPILED_PATH, PASS
from qp_filter.robosuite_wrapper import FilterStats, _state_reader

pytest.importorskip("qp_filter.pass_kernel")  # numba (a robosuite dependency)


@pytest.fixture(scope="module")
def pm() -> PandaModel:
    m = PandaModel.load()
    m.set_armature(np.array([5.0 / (i + 1) for i in range(7)]))
    return m


def _lab(pm: PandaModel, **kw: Any) -> CBFQPFilter:
    return CBFQPFilter(pm, barriers_from_limits(pm, speed_limit_m_s=1.0), saturate_reference=True, **kw)


def _command(pm: PandaModel, q: np.ndarray, dq: np.ndarray, acc: np.ndarray) -> np.ndarray:
    Minv, bias = pm.dynamics(q, dq)
    return np.linalg.solve(Minv, acc) + bias


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1), acc=st.sampled_from([0.0, 2.0, 30.0, 300.0]), near=st.booleans())
def test_compiled_torque_answers_exactly_where_filter_takes_the_compiled_path(pm, seed, acc, near):
    rng = np.random.default_rng(seed)
    f = _lab(pm)
    span = pm.q_max - pm.q_min
    q = rng.uniform(pm.q_min + 0.02 * span, pm.q_max - 0.02 * span)
    if near:
        j = rng.integers(7)
        q[j] = pm.q_max[j] - rng.uniform(0.0, 0.01)
    dq = rng.uniform(-0.5, 0.5, 7) * pm.v_max
    u = _command(pm, q, dq, rng.normal(scale=acc, size=7) if acc else np.zeros(7))
    fast = f.compiled_torque(q, dq, u)
    r = f.filter(q, dq, u)
    assert (fast is not None) == (r.path == COMPILED_PATH)
    if fast is not None:
        assert np.array_equal(fast[0], r.u) and fast[1] == r.min_barrier and r.status == PASS
        assert fast[0] is not f.compiled.ub  # a fresh copy


def test_compiled_pass_function_is_none_where_filter_decides(pm):
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    u = _command(pm, q, dq, np.zeros(7))
    m = PandaModel.load()
    m.set_armature(np.array([5.0 / (i + 1) for i in range(7)]))
    f = _lab(m)
    fn = f.compiled_pass_function()
    assert fn(q, dq, u) is not None
    assert fn(q, dq, np.full(7, np.nan)) is None  # non-finite: the filter brakes
    assert fn(q.tolist(), dq, u) is None  # not a float64 vector: the filter converts
    assert fn(q.astype(np.float32), dq, u) is None
    m.attach_payload("right_hand", 1.0, np.array([0.0, 0.0, 0.05]), np.diag([1e-3, 1e-3, 1e-3]))
    assert fn(q, dq, u) is None  # the model changed: filter renews the copy first
    f.filter(q, dq, u)
    assert f.compiled_pass_function()(q, dq, u) is not None
    f.deadline_s = 1.0
    assert fn(q, dq, u) is None and f.compiled_pass_function()(q, dq, u) is None
    assert f.compiled_torque(q, dq, u) is None
    assert _lab(m, compiled=False).compiled_pass_function()(q, dq, u) is None


def test_stats_count_compiled_passes_as_passes(pm):
    f = _lab(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    u = _command(pm, q, dq, np.zeros(7))
    st_ = FilterStats()
    r = f.filter(q, dq, u)
    st_.add(r)
    passed = f.compiled_torque(q, dq, u)
    assert passed is not None
    st_.add_compiled_pass(passed[0], passed[1], 2e-6)
    assert st_.steps == 2 and st_.compiled_passes == 1 and st_.total_s >= 2e-6
    assert st_.statuses == {"pass": 2} and st_.paths == {COMPILED_PATH: 2}
    last = st_.last
    assert last is not None and last.status == PASS and last.path == COMPILED_PATH
    assert np.array_equal(last.u, passed[0]) and last.min_barrier == passed[1]
    assert st_.last is last  # built once
    far = q.copy()
    far[1] = pm.q_max[1] + 0.2  # beyond the limit: not a pass
    r2 = f.filter(far, dq, _command(pm, far, dq, np.zeros(7)))
    st_.add(r2)
    assert st_.last is r2 and st_.steps == 3 and sum(st_.statuses.values()) == 3


def test_state_reader_views_show_the_current_state():
    data = SimpleNamespace(qpos=np.arange(10.0), qvel=np.arange(10.0) * 2)
    sim = SimpleNamespace(data=SimpleNamespace(_data=data))
    read = _state_reader(sim, [2, 3, 4], np.array([0, 1, 2]))
    q, dq = read()
    data.qpos[3], data.qvel[1] = 42.0, -1.0  # MuJoCo writes in place
    q2, dq2 = read()
    assert np.array_equal(q2, [2.0, 42.0, 4.0]) and np.array_equal(dq2, [0.0, -1.0, 4.0])
    scattered = _state_reader(sim, [4, 2, 3], [0, 2, 1])
    q3, dq3 = scattered()
    assert np.array_equal(q3, [4.0, 2.0, 42.0]) and np.array_equal(dq3, [0.0, 4.0, -1.0])
    data.qpos[4] = 7.0
    assert scattered()[0][0] == 7.0 and q3[0] == 4.0  # fresh copies per call


def test_wrapper_torques_equal_a_full_filters_answers():
    """robosuite Lift with the lab set (joint limits and a speed cap): every substep's torque
    from the wrapper (mostly the fast path) equals a filter without compiled test and dwell."""
    pytest.importorskip("robosuite")
    from qp_filter.robosuite_wrapper import SafeRobosuiteEnv, make_lift_env

    env = make_lift_env(horizon=40)
    env.reset()
    ctrl = env.robots[0].composite_controller.part_controllers["right"]
    own, calls = ctrl.run_controller, []

    def recorded() -> np.ndarray:
        tau = own()
        calls.append([np.array(env.sim.data.qpos[:7]), np.array(env.sim.data.qvel[:7]), np.array(tau)])
        return tau

    ctrl.run_controller = recorded
    w = SafeRobosuiteEnv(env, barriers=lambda m: barriers_from_limits(m, speed_limit_m_s=1.0))
    filtered = ctrl.run_controller

    def out() -> np.ndarray:
        u = filtered()
        calls[-1].append(np.array(u))
        return u

    ctrl.run_controller = out
    lo, hi = env.action_spec
    rng = np.random.default_rng(1)
    for _ in range(6):
        env.step(rng.uniform(lo, hi) * 0.5)
    assert w.stats.compiled_passes > 0 and w.stats.steps == len(calls)
    ref = CBFQPFilter(w.model, barriers_from_limits(w.model, speed_limit_m_s=1.0), saturate_reference=True,
                      compiled=False, dwell=False)
    for q, dq, tau, u in calls:
        r = ref.filter(q, dq, tau)
        assert np.allclose(u, r.u, atol=1e-7, rtol=0.0)
        if r.status == PASS:
            assert np.array_equal(u, r.u)
    np.testing.assert_allclose(env.sim.data.ctrl[:7], w.stats.last.u, atol=1e-9)
    env.close()
