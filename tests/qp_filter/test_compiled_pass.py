"""The compiled pass test (qp_filter/compiled_pass.py): built only where it applies; a
compiled pass is a pass of the full filter with the identical torque, and whatever the path
the compiled filter and the full one give the same status and torque; non-finite inputs
brake; nothing at a barrier condition or at the speed cap passes compiled; speed parameters
are read at each call; inputs the kernel does not take go to the numpy path."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qp_filter import CBFQPFilter, PandaModel, barriers_from_limits
from qp_filter.compiled_pass import CompiledPassTest
from qp_filter.result import BRAKE, PASS

pytest.importorskip("qp_filter.pass_kernel")  # numba (a robosuite dependency)

COMPILED = "compiled pass test"


@pytest.fixture(scope="module")
def pm() -> PandaModel:
    m = PandaModel.load()
    m.set_armature(np.array([5.0 / (i + 1) for i in range(7)]))  # what robosuite sets (kg m^2)
    m.attach_payload("right_hand", 0.7, np.array([0.0, 0.0, 0.05]), np.diag([2e-3, 2e-3, 1e-3]))
    return m


def _lab(pm: PandaModel, **kw: Any) -> CBFQPFilter:
    bars = barriers_from_limits(pm, speed_limit_m_s=1.0, tilt_rate_limit_deg_s=120.0)
    return CBFQPFilter(pm, bars, saturate_reference=kw.pop("saturate_reference", True), **kw)


def _pair(pm: PandaModel, **kw: Any) -> tuple[CBFQPFilter, CBFQPFilter]:
    """(compiled, full: neither compiled test nor dwell certificate)."""
    return _lab(pm, **kw), _lab(pm, compiled=False, dwell=False, **kw)


def _command(pm: PandaModel, q: np.ndarray, dq: np.ndarray, acc: np.ndarray) -> np.ndarray:
    Minv, bias = pm.dynamics(q, dq)
    return np.linalg.solve(Minv, acc) + bias


def test_built_only_where_it_applies(pm):
    assert _lab(pm).compiled is not None
    assert _lab(pm, compiled=False).compiled is None
    assert _lab(pm, skip_if_safe=False).compiled is None  # the QP at every step: no pass test
    box = barriers_from_limits(pm, workspace_box=((0.1, -0.5, 0.0), (0.8, 0.5, 0.9)))
    assert CBFQPFilter(pm, box).compiled is None  # rows that need poses
    bare = PandaModel.load()  # no armature: no bound on M^-1
    assert CBFQPFilter(bare, barriers_from_limits(bare, speed_limit_m_s=1.0)).compiled is None


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1), acc=st.sampled_from([0.0, 1.0, 5.0, 30.0, 200.0]),
       near=st.booleans(), speed=st.floats(0.0, 1.0), saturate=st.booleans())
def test_compiled_verdict_equals_the_full_filters(pm, seed, acc, near, speed, saturate):
    """States near and far from the joint limits, joint speeds up to the limits, commands from
    gravity compensation to box-uniform: same status and torque; a compiled pass is a full pass
    with the identical torque and the exact min h."""
    rng = np.random.default_rng(seed)
    f, g = _pair(pm, saturate_reference=saturate)
    pad = 0.02 if near else 0.3
    q = rng.uniform(pm.q_min + pad, pm.q_max - pad)
    dq = rng.uniform(-1, 1, 7) * pm.v_max * speed
    u = _command(pm, q, dq, rng.normal(scale=acc, size=7)) if acc < 200 else rng.uniform(-90, 90, 7)
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.status == b.status
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-9)
    if a.path == COMPILED:
        assert b.status == PASS and np.array_equal(a.u, b.u)
        assert abs(a.min_barrier - b.min_barrier) <= 1e-9 * (1 + abs(b.min_barrier))


def test_the_compiled_test_answers_slow_nominal_motion(pm):
    """Not vacuous: along a gravity-compensated drift every call passes compiled."""
    f, g = _pair(pm)
    rng = np.random.default_rng(5)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    for _ in range(100):
        u = _command(pm, q, dq, rng.normal(scale=1.0, size=7))
        a, b = f.filter(q, dq, u), g.filter(q, dq, u)
        assert a.path == COMPILED and b.status == PASS and np.array_equal(a.u, b.u)
        dq = dq + 0.002 * pm.forward_dynamics(q, dq, a.u)
        q = q + 0.002 * dq


@pytest.mark.parametrize("where", ["q", "dq", "u"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_brakes(pm, where, bad):
    f = _lab(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    u = _command(pm, q, dq, np.zeros(7))
    assert f.filter(q, dq, u).path == COMPILED
    x = {"q": q.copy(), "dq": dq.copy(), "u": u.copy()}
    x[where][2] = bad
    r = f.filter(x["q"], x["dq"], x["u"])
    assert r.status == BRAKE and r.reason == "non-finite input"


@pytest.mark.parametrize("offset", [-1e-3, -1e-9, 0.0, 1e-12, 1e-9, 1e-8])
def test_a_command_at_a_barrier_condition_does_not_pass_compiled(pm, offset):
    """At q2's upper limit, a command whose CBF margin (hdd + 12 hd + 36 h) is below or within
    the rounding margin never passes compiled; the full filter decides, and both agree."""
    f, g = _pair(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    q[1], dq[1] = pm.q_max[1] - 1e-3, 2e-2
    h, hd = pm.q_max[1] - q[1], -dq[1]
    acc = np.zeros(7)
    acc[1] = 12.0 * hd + 36.0 * h - offset
    u = _command(pm, q, dq, acc)
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.path != COMPILED
    assert a.status == b.status and np.allclose(a.u, b.u, atol=1e-9)


def test_nothing_at_the_speed_cap_passes_compiled(pm):
    """Grasp point at 0.97 m/s (cap 1 m/s, rows at 0.95): never compiled, both agree."""
    f, g = _pair(pm)
    q = (pm.q_min + pm.q_max) / 2
    dq = np.zeros(7)
    dq[1] = 1.0
    dq *= 0.97 / np.linalg.norm(pm.compute(q, dq, ("ee",)).K[0, :3, 7])
    rng = np.random.default_rng(2)
    for scale in (0.0, 1.0, 10.0):
        u = _command(pm, q, dq, rng.normal(scale=scale, size=7))
        a, b = f.filter(q, dq, u), g.filter(q, dq, u)
        assert a.path != COMPILED
        assert a.status == b.status and np.allclose(a.u, b.u, atol=1e-9)


def test_a_changed_speed_limit_is_read_at_once(pm):
    f, g = _pair(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    dq[1] = 0.3
    u = _command(pm, q, dq, np.zeros(7))
    assert f.filter(q, dq, u).path == COMPILED
    for filt in (f, g):
        bar = next(b for b in filt.barriers if b.name == "ee_speed")
        bar.max_speed, bar.s_eff2 = 0.05, (0.95 * 0.05) ** 2
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.path != COMPILED and a.status == b.status != PASS and np.allclose(a.u, b.u, atol=1e-9)


@pytest.mark.parametrize("kind", ["list", "float32", "int", "column"])
def test_inputs_the_kernel_does_not_take_go_to_the_numpy_path(pm, kind):
    f, g = _pair(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    u = np.round(_command(pm, q, dq, np.zeros(7)))
    conv = {"list": list, "float32": lambda x: x.astype(np.float32), "int": lambda x: x.astype(np.int64),
            "column": lambda x: x.reshape(-1, 1)}[kind]
    a, b = f.filter(conv(q), conv(dq), conv(u)), g.filter(conv(q), conv(dq), conv(u))
    assert a.path != COMPILED and a.status == b.status and np.array_equal(a.u, b.u)


def test_wrong_length_still_raises(pm):
    f = _lab(pm)
    q = (pm.q_min + pm.q_max) / 2
    with pytest.raises(ValueError):
        f.filter(q, np.zeros(6), np.zeros(7))


def test_out_of_box_commands(pm):
    """Without saturation an out-of-box command never passes compiled (the full filter decides);
    with saturation the clipped command passes and equals the full filter's answer."""
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    u = _command(pm, q, dq, np.zeros(7))
    u[5] = 50.0  # beyond the 12 N m wrist limit
    f, g = _pair(pm, saturate_reference=False)
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.path != COMPILED and a.status == b.status and np.allclose(a.u, b.u, atol=1e-9)
    fs, gs = _pair(pm)
    a, b = fs.filter(q, dq, u), gs.filter(q, dq, u)
    assert a.path == COMPILED and b.status == PASS and np.array_equal(a.u, b.u) and a.u[5] == 12.0


def test_a_missed_deadline_brakes(pm):
    f = _lab(pm, deadline_s=1e-9)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    r = f.filter(q, dq, _command(pm, q, dq, np.zeros(7)))
    assert r.status == BRAKE and r.reason.startswith("deadline missed")


def test_codes_of_the_kernel(pm):
    f = _lab(pm)
    cp = f.compiled
    assert isinstance(cp, CompiledPassTest)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    u = _command(pm, q, dq, np.zeros(7))
    assert cp(q, dq, u)[0] == CompiledPassTest.CERTIFIED and np.array_equal(cp.ub, u)
    assert cp(q, dq, np.full(7, np.nan))[0] == CompiledPassTest.NOT_APPLICABLE
    assert cp(q[:6], dq, u)[0] == CompiledPassTest.NOT_APPLICABLE
    far = q.copy()
    far[1] = pm.q_max[1] + 0.1  # beyond the limit: h < 0, the margin is negative
    assert cp(far, dq, _command(pm, far, dq, np.zeros(7)))[0] == CompiledPassTest.REFUSED


def test_a_changed_model_is_copied_again(pm):
    """A payload attached after construction (and a damping assignment) reaches the compiled
    copy at the next call: verdicts still equal the full filter's, which reads the model anew."""
    m = PandaModel.load()
    m.set_armature(np.array([5.0 / (i + 1) for i in range(7)]))
    f, g = _pair(m)
    old = f.compiled
    q, dq = (m.q_min + m.q_max) / 2, np.full(7, 0.2)
    u = _command(m, q, dq, np.zeros(7))
    assert f.filter(q, dq, u).path == COMPILED
    m.attach_payload("right_hand", 3.0, np.array([0.0, 0.0, 0.1]), np.diag([0.01, 0.01, 0.01]))
    m.damping = np.full(7, 0.5)
    rng = np.random.default_rng(3)
    for _ in range(30):
        uu = u + rng.normal(scale=3.0, size=7)
        a, b = f.filter(q, dq, uu), g.filter(q, dq, uu)
        assert a.status == b.status and np.allclose(a.u, b.u, atol=1e-9)
        if a.path == COMPILED:
            assert abs(a.min_barrier - b.min_barrier) <= 1e-9
    assert f.compiled is not old and f.compiled is not None and f.compiled.version == m.version
    f.compiled(q, dq, u)  # its ddq (scratch S[3n:4n], after ub and [q; dq]) is the new model's
    Minv, bias = m.dynamics(q, dq)
    S = f.compiled.kargs[2]
    np.testing.assert_allclose(S[21:28], Minv @ (u - bias), rtol=1e-9, atol=1e-9)
    bar = next(b for b in f.barriers if b.name == "ee_speed")
    assert len(bar._mirrors) == 1  # the old copy let go of the barrier


@pytest.mark.parametrize("field", ["max_speed", "s_eff2", "k"])
def test_a_nan_speed_parameter_is_decided_as_by_the_full_filter(pm, field):
    """A NaN margin (s_eff2 or k NaN) must not vanish in a min (min(inf, nan) is inf in Python
    and numba): the numpy path refuses it, so must the kernel. max_speed enters h only (the
    rows use s_eff2), so there both pass. Both filters agree either way."""
    f, g = _pair(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    dq[1] = 0.3
    u = _command(pm, q, dq, np.zeros(7))
    assert f.filter(q, dq, u).path == COMPILED
    for filt in (f, g):
        bar = next(b for b in filt.barriers if b.name == "ee_speed")  # the first speed row
        setattr(bar, field, float("nan"))
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.status == b.status and np.allclose(a.u, b.u, atol=1e-9, equal_nan=True)
    assert (a.path == COMPILED) == (field == "max_speed")
