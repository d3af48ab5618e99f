"""The dwell certificate (qp_filter/dwell.py): its kinematic and mass bounds hold, a certified
call gets exactly the full filter's verdict and torque, a state outside the envelope or a
spent window forces a full evaluation, non-finite inputs still brake, and nothing near a
limit is certified."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qp_filter import CBFQPFilter, PandaModel, barriers_from_limits
from qp_filter.dwell import DwellCertificate, ReachBound, mass_bound
from qp_filter.result import BRAKE, PASS

CERT = "certified dwell"
ROBOSUITE_ARMATURE = np.array([5.0 / (i + 1) for i in range(7)])  # what robosuite sets (kg m^2)


@pytest.fixture(scope="module")
def pm() -> PandaModel:
    m = PandaModel.load()
    m.set_armature(ROBOSUITE_ARMATURE)
    return m


def _lab(pm: PandaModel, **kw: Any) -> CBFQPFilter:
    """Joint limits and a linear and an angular speed cap (certifiable set); the compiled pass
    test (which would answer these calls first, tests/qp_filter/test_compiled_pass.py) off."""
    bars = barriers_from_limits(pm, speed_limit_m_s=1.0, tilt_rate_limit_deg_s=120.0)
    return CBFQPFilter(pm, bars, saturate_reference=True, compiled=False, **kw)


def _pair(pm: PandaModel) -> tuple[CBFQPFilter, CBFQPFilter]:
    return _lab(pm), _lab(pm, dwell=False)


def _command(pm: PandaModel, q: np.ndarray, dq: np.ndarray, acc: np.ndarray) -> np.ndarray:
    """The torque that gives joint acceleration acc at (q, dq) (gravity-compensated command)."""
    Minv, bias = pm.dynamics(q, dq)
    return np.linalg.solve(Minv, acc) + bias


def test_certificate_exists_only_for_certifiable_sets(pm):
    assert _lab(pm).dwell is not None
    assert _lab(pm, dwell=False).dwell is None
    box = barriers_from_limits(pm, workspace_box=((0.1, -0.5, 0.0), (0.8, 0.5, 0.9)))
    assert CBFQPFilter(pm, box).dwell is None  # a workspace box is not certified: no dwell
    bare = PandaModel.load()  # no armature: no bound on M^-1, no dwell
    assert CBFQPFilter(bare, barriers_from_limits(bare, speed_limit_m_s=1.0)).dwell is None


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1))
def test_kinematic_and_mass_bounds_hold(pm, seed):
    """|J col k| <= r_k, |a0| <= |dq| C |dq|, |J(q) - J(q0)| dq0 within |dq| C-bound, |M| <= m_max."""
    rng = np.random.default_rng(seed)
    q0, q = (rng.uniform(pm.q_min, pm.q_max) for _ in range(2))
    dq0, dq = (rng.uniform(-1, 1, 7) * pm.v_max for _ in range(2))
    m_max = mass_bound(pm)
    for angular, rows in ((False, slice(0, 3)), (True, slice(3, 6))):
        rb = ReachBound.of_point(pm, "ee", angular)
        t0, t = pm.compute(q0, dq0, ("ee",)), pm.compute(q, dq, ("ee",))
        J0, J = t0.K[0, rows, :7], t.K[0, rows, :7]
        assert (np.linalg.norm(J, axis=0) <= rb.r + 1e-12).all()
        assert np.linalg.norm(t.K[0, rows, 8]) <= np.abs(dq) @ rb.C @ np.abs(dq) + 1e-12
        dv = np.linalg.norm(J @ dq - J0 @ dq0)
        assert dv <= rb.r @ np.abs(dq - dq0) + np.abs(q - q0) @ rb.C @ np.abs(dq0) + 1e-12
        V = np.linalg.norm(J0 @ dq) + np.abs(q - q0).max() * (rb.C.sum(axis=0) @ np.abs(dq))
        assert np.linalg.norm(J @ dq) <= V + 1e-12  # the certificate's speed bound
        ddq = rng.normal(scale=10.0, size=7)
        G = np.linalg.norm(J0 @ ddq) + np.abs(q - q0).max() * (rb.C.sum(axis=0) @ np.abs(ddq))
        assert np.linalg.norm(J @ ddq) <= G + 1e-12  # and its acceleration bound (a0 aside)
    M = np.linalg.inv(pm.dynamics(q, dq)[0])
    assert np.abs(M).max() <= m_max


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1), acc=st.sampled_from([0.0, 1.0, 5.0, 30.0, 200.0]),
       near=st.booleans(), step=st.floats(0.0, 1.0))
def test_certified_verdict_equals_the_full_filters(pm, seed, acc, near, step):
    """Anchor at (q0, dq0), then a state inside the envelope and an arbitrary command: whenever
    the call is certified, the full filter (no dwell) passes the same torque; whatever the path,
    both give the same status and torque."""
    rng = np.random.default_rng(seed)
    f, g = _pair(pm)
    pad = 0.02 if near else 0.3
    q0 = rng.uniform(pm.q_min + pad, pm.q_max - pad)
    dq0 = rng.uniform(-0.3, 0.3, 7) * pm.v_max
    f.filter(q0, dq0, _command(pm, q0, dq0, np.zeros(7)))  # the full evaluation anchors
    r = f.dwell.radius * step
    q, dq = q0 + rng.uniform(-r, r, 7), dq0 + rng.uniform(-r, r, 7)
    u = _command(pm, q, dq, rng.normal(scale=acc, size=7)) if acc < 200 else rng.uniform(-90, 90, 7)
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.status == b.status
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-9)
    if a.path == CERT:
        assert b.status == PASS and np.array_equal(a.u, b.u)
        assert a.min_barrier <= b.min_barrier + 1e-12  # a lower bound of min h


def test_certificate_is_issued_on_slow_nominal_motion(pm):
    """Not vacuous: along a slow gravity-compensated drift most calls are certified."""
    f, g = _pair(pm)
    f.dwell.max_calls = 25
    rng = np.random.default_rng(5)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    paths = []
    for _ in range(100):
        u = _command(pm, q, dq, rng.normal(scale=1.0, size=7))
        a, b = f.filter(q, dq, u), g.filter(q, dq, u)
        assert a.status == b.status == PASS and np.array_equal(a.u, b.u)
        paths.append(a.path)
        ddq = pm.forward_dynamics(q, dq, a.u)
        dq = dq + 0.002 * ddq
        q = q + 0.002 * dq
    assert paths.count(CERT) >= 80
    assert paths[0] == "pass test" and paths[f.dwell.max_calls + 1] == "pass test"  # window of max_calls


def test_a_state_outside_the_envelope_forces_a_full_evaluation(pm):
    f = _lab(pm)
    q0, dq0 = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    u0 = _command(pm, q0, dq0, np.zeros(7))
    f.filter(q0, dq0, u0)
    assert f.filter(q0, dq0, u0).path == CERT
    jump = q0.copy()
    jump[3] += 1.5 * f.dwell.radius  # a teleport / reset
    r = f.filter(jump, dq0, _command(pm, jump, dq0, np.zeros(7)))
    assert r.path != CERT and f.dwell.stats["outside"] == 1
    assert f.filter(jump, dq0, _command(pm, jump, dq0, np.zeros(7))).path == CERT  # re-anchored there
    f.dwell.invalidate()
    assert f.filter(q0, dq0, u0).path != CERT


@pytest.mark.parametrize("where", ["q", "dq", "u"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_inside_a_window_brakes(pm, where, bad):
    f = _lab(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    u = _command(pm, q, dq, np.zeros(7))
    f.filter(q, dq, u)
    assert f.filter(q, dq, u).path == CERT
    x = {"q": q.copy(), "dq": dq.copy(), "u": u.copy()}
    x[where][2] = bad
    r = f.filter(x["q"], x["dq"], x["u"])
    assert r.status == BRAKE and r.reason == "non-finite input"


@pytest.mark.parametrize("offset", [-1e-3, -1e-9, 0.0, 1e-12, 1e-9, 1e-8])
def test_a_command_at_a_barrier_condition_is_not_certified(pm, offset):
    """At a position limit, a command whose CBF margin (hdd + 12 hd + 36 h of q2's upper row)
    is below or within the certificate's rounding margin is never certified; the full filter
    decides it, and both filters agree."""
    f, g = _pair(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    q[1], dq[1] = pm.q_max[1] - 1e-3, 2e-2  # near q2's upper limit, moving into it
    h, hd = pm.q_max[1] - q[1], -dq[1]
    acc = np.zeros(7)
    acc[1] = 12.0 * hd + 36.0 * h - offset  # margin -acc + 12 hd + 36 h = offset
    u = _command(pm, q, dq, acc)
    f.filter(q, dq, _command(pm, q, dq, np.zeros(7) - 1.0))  # anchor with a safe command
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.path != CERT
    assert a.status == b.status and np.allclose(a.u, b.u, atol=1e-9)


def test_nothing_at_the_speed_cap_is_certified(pm):
    """With the grasp point at 0.97 m/s (cap 1 m/s, rows at 0.95) no command is certified."""
    f, g = _pair(pm)
    q = (pm.q_min + pm.q_max) / 2
    dq = np.zeros(7)
    dq[1] = 1.0
    v = np.linalg.norm(pm.compute(q, dq, ("ee",)).K[0, :3, 7])
    dq *= 0.97 / v
    rng = np.random.default_rng(2)
    for scale in (0.0, 1.0, 10.0):
        u = _command(pm, q, dq, rng.normal(scale=scale, size=7))
        f.dwell.invalidate()
        f.filter(q, dq, u)  # anchor
        a, b = f.filter(q, dq, u), g.filter(q, dq, u)
        assert a.path != CERT and f.dwell.stats["refused"] >= 1
        assert a.status == b.status and np.allclose(a.u, b.u, atol=1e-9)


def test_window_parameters_are_validated(pm):
    f = _lab(pm)
    with pytest.raises(ValueError):
        DwellCertificate.build(pm, f.barriers, f._slot, None, None, 80.0, max_calls=0)
    with pytest.raises(ValueError):
        DwellCertificate.build(pm, f.barriers, f._slot, None, None, 80.0, radius=0.0)


def test_out_of_box_commands_are_handled_as_by_the_full_filter(pm):
    """Without saturation an out-of-box command is never certified (the full filter decides);
    with saturation the clipped command is certified and equals the full filter's answer."""
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    u = _command(pm, q, dq, np.zeros(7))
    u[5] = 50.0  # beyond the 12 N m wrist limit
    bars = barriers_from_limits(pm, speed_limit_m_s=1.0)
    f, g = CBFQPFilter(pm, bars, compiled=False), CBFQPFilter(pm, bars, dwell=False, compiled=False)
    f.filter(q, dq, _command(pm, q, dq, np.zeros(7)))
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.path != CERT and a.status == b.status and np.allclose(a.u, b.u, atol=1e-9)
    fs, gs = _pair(pm)
    fs.filter(q, dq, _command(pm, q, dq, np.zeros(7)))
    a, b = fs.filter(q, dq, u), gs.filter(q, dq, u)
    assert a.path == CERT and b.status == PASS and np.array_equal(a.u, b.u) and a.u[5] == 12.0


def test_a_changed_speed_limit_inside_a_window_is_read_at_once(pm):
    """Barrier parameters are read at each call by both paths: a lowered speed cap inside a
    window is not certified past, and both filters agree."""
    f, g = _pair(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    dq[1] = 0.3
    u = _command(pm, q, dq, np.zeros(7))
    f.filter(q, dq, u)
    assert f.filter(q, dq, u).path == CERT
    for filt in (f, g):
        bar = next(b for b in filt.barriers if b.name == "ee_speed")
        bar.max_speed, bar.s_eff2 = 0.05, (0.95 * 0.05) ** 2
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.path != CERT and a.status == b.status != PASS and np.allclose(a.u, b.u, atol=1e-9)


@pytest.mark.parametrize("field", ["s_eff2", "k"])
def test_a_nan_speed_parameter_inside_a_window_is_not_certified(pm, field):
    """A NaN speed bound must not vanish in a min (Python's min(x, nan) is x): not certified,
    and both filters agree."""
    f, g = _pair(pm)
    q, dq = (pm.q_min + pm.q_max) / 2, np.zeros(7)
    dq[1] = 0.3
    u = _command(pm, q, dq, np.zeros(7))
    f.filter(q, dq, u)
    assert f.filter(q, dq, u).path == CERT
    for filt in (f, g):
        setattr(next(b for b in filt.barriers if b.name == "ee_speed"), field, float("nan"))
    a, b = f.filter(q, dq, u), g.filter(q, dq, u)
    assert a.path != CERT and a.status == b.status and np.allclose(a.u, b.u, atol=1e-9, equal_nan=True)
