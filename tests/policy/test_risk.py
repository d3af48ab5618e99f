"""The heuristic risk scorer: fixed documented weights, bounded, monotone in each factor."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from policy import risk
from ir.enums import Verdict


def test_weights_are_the_documented_fixed_ones() -> None:
    assert (risk.W_SEVERITY, risk.W_MARGIN, risk.W_MOTION, risk.W_HAZARD) == (0.4, 0.3, 0.2, 0.1)
    assert sum(risk.WEIGHTS.values()) == pytest.approx(1.0)
    assert "0.4, 0.3, 0.2, 0.1" in risk.__doc__


def test_score_extremes_and_components() -> None:
    assert risk.score().risk == 0.0
    worst = risk.score(["critical"], {"x": 0.0}, 5.0, ["class:pyrophoric"])
    assert worst.risk == pytest.approx(1.0)
    r = risk.score(["medium"], {"a.fill": 0.5}, 0.0, ["class:acid"])
    assert r.risk == pytest.approx(0.4 * 0.5 + 0.3 * 0.5 + 0.1 * 0.5)


def test_margins_from_state() -> None:
    c = SimpleNamespace(volume_ml=225.0, capacity_ml=250.0, temperature_c=22.0)
    st = SimpleNamespace(containers={"b": c}, robot=SimpleNamespace(ee_speed_m_s=0.25))
    m = risk.state_margins(st, ["b", None, "missing"])
    assert m["b.fill"] == pytest.approx(0.0) and m["b.temperature"] == pytest.approx(1.0)
    assert m["ee.speed"] == pytest.approx(0.5)


def test_gate_and_correction() -> None:
    assert risk.risk_gate(0.9) is Verdict.BLOCK and risk.risk_gate(0.6) is Verdict.MODIFY
    assert risk.risk_gate(0.1) is Verdict.PASS and risk.risk_gate(float("nan")) is Verdict.BLOCK
    assert risk.motion_correction([1.0, 0.0], [0.5, 0.0]) == pytest.approx(0.5)
    assert risk.motion_correction(None, [1.0]) == 0.0
    assert risk.severity_level(["low", "unknown-level"]) == 1.0


_num = st.one_of(st.none(), st.floats(-50.0, 400.0), st.just(float("nan")))


@st.composite
def _states(draw: st.DrawFn) -> tuple[SimpleNamespace, list[str | None]]:
    names = draw(st.lists(st.sampled_from(["a", "b", "c"]), max_size=3, unique=True))
    containers = {n: SimpleNamespace(volume_ml=draw(_num), capacity_ml=draw(st.one_of(st.none(), st.floats(0.0, 500.0))),
                                     temperature_c=draw(_num)) for n in names}
    robot = SimpleNamespace(ee_speed_m_s=draw(_num)) if draw(st.booleans()) else None
    ids = draw(st.lists(st.sampled_from(["a", "b", "c", "missing", None]), max_size=5))
    return SimpleNamespace(containers=containers, robot=robot), ids


@settings(max_examples=300, deadline=None)
@given(_states(), st.lists(st.sampled_from(["low", "medium", "high", "critical", "other"]), max_size=3),
       st.one_of(st.floats(-1.0, 3.0), st.just(float("nan")), st.just(-0.0)),
       st.sets(st.sampled_from(["class:acid", "class:oxidizer", "flammable", "class:inert"]), max_size=3))
def test_least_margin_and_combine_are_the_score(state_ids, severities, correction, classes) -> None:
    """The guard's per-step path (least_margin, combine) gives exactly score()'s margin and risk."""
    state, ids = state_ids
    margins = risk.state_margins(state, ids)
    assert risk.least_margin(state, ids) == (min(margins.values()) if margins else 1.0)
    full = risk.score(severities, margins, correction, classes)
    fast = risk.combine(risk.severity_level(severities), risk.least_margin(state, ids), correction,
                        risk.hazard_level(classes))
    assert fast == full.risk and 0.0 <= fast <= 1.0
