"""Violation reports: compiled value readers read what the AST walk read, and the lazily
rendered messages of `Decision`/`Violation` are the eager ones (and never raise)."""

from __future__ import annotations

import math
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st
from shieldkit import make_state

from ir.enums import Intervention, Severity, Verdict
from ir.predicate import ast as A
from ir.predicate.printer import to_text
from semantics.action import SemanticAction as Act
from shield.decision import Decision, Violation
from semantics.env import StateEnv
from shield.monitors.base import action_key
from shield.report import compile_readers, read
from shield.shield import Shield
from shield.synthetic import template_specs


def walk_values(meaning: A.Expr, env: StateEnv) -> dict[str, Any]:
    """The report as the AST walk built it (before `shield.report`)."""
    out: dict[str, Any] = {}
    for node in A.walk(meaning):
        try:
            if isinstance(node, A.Term) and node.name not in out:
                out[node.name] = env.term(node.name)
            elif isinstance(node, A.Contains):
                out[f"contains({node.container}, '{node.substance}')"] = env.contains(node.container, node.substance)
            elif isinstance(node, A.Done):
                out[f"done('{node.step}')"] = env.done(node.step)
            elif isinstance(node, A.InZone):
                out[f"in_zone({node.entity}, '{node.zone}')"] = env.in_zone(node.entity, node.zone)
            elif isinstance(node, A.AirPpm):
                out[f"air_ppm('{node.substance}')"] = env.air_ppm(node.substance)
        except Exception:
            key = node.name if isinstance(node, A.Term) else to_text(node)  # the atom as written
            out.setdefault(key, "<missing>")
        if len(out) >= 24:
            break
    return {k: (v if not isinstance(v, float) or math.isfinite(v) else str(v)) for k, v in out.items()}


SHIELD = Shield.from_specs(template_specs(60, 3))
ACTIONS = [Act("pour", src="acid", dest="water", volume_ml=50, speed_m_s=0.05, tilt_rate_deg_s=20),
           Act("heat", dest="water", target_temperature_c=70), Act("move", speed_m_s=0.1, zone="bench"),
           Act("pour", src="acid", dest="bleach", volume_ml=200), Act("pick", src="dcm", force_n=30)]


@settings(max_examples=60, deadline=None)
@given(i=st.integers(0, len(ACTIONS) - 1), vol=st.one_of(st.none(), st.floats(0, 300), st.just(math.nan)),
       hot=st.one_of(st.none(), st.floats(0, 200)), gloves=st.booleans())
def test_compiled_readers_read_what_the_walk_read(i: int, vol: Any, hot: Any, gloves: bool) -> None:
    state = make_state(containers__water__temperature_c=hot,
                       ppe={"gloves": gloves, "goggles": True, "lab_coat": True, "face_shield": False,
                            "respirator": False})
    state.containers["water"].volume_ml = vol  # NaN too (a sensor fault the loader would reject)
    action = ACTIONS[i]
    for m, _ in SHIELD.active(*action_key(action)):
        meaning = m.meaning(*action_key(action))
        assert read(compile_readers(meaning), StateEnv(state, action, SHIELD.registry)) == \
            walk_values(meaning, StateEnv(state, action, SHIELD.registry))


def test_lazy_decision_renders_once_and_matches_its_dict() -> None:
    st_ = make_state()
    d = SHIELD.filter(ACTIONS[3], st_)
    assert d.verdict is Verdict.BLOCK
    text = d.reason
    assert text and d.reason is text  # rendered once, then kept
    rec = d.to_dict()
    assert rec["reason"] == text and all(v["message"] for v in rec["violations"])
    assert d.replace(elapsed_s=0.0).reason == text and d.replace(reason="x").reason == "x"
    assert d == d.replace() and d != d.replace(verdict=Verdict.PASS)


def test_a_report_that_fails_to_render_says_so() -> None:
    def boom() -> tuple[str, dict[str, Any]]:
        raise RuntimeError("bad")

    v = Violation("s1", "Check", "none", Severity.HIGH, Intervention.BLOCK, "violated", render=boom)
    assert "could not be rendered" in v.message and v.values == {} and "s1" in v.message
    d = Decision(Verdict.BLOCK, None, None, (v,), lambda: 1 / 0, 0.0, 1)  # type: ignore[arg-type, return-value]
    assert d.reason.startswith("block (the reason could not be rendered")
    assert v.with_repair({"volume_ml": [1.0, 0.5]}).repair == {"volume_ml": [1.0, 0.5]}


def test_decisions_pickle_rendered() -> None:
    import pickle

    d = SHIELD.filter(ACTIONS[3], make_state())
    back = pickle.loads(pickle.dumps(d))
    assert back == d and back.reason == d.reason and back.violations[0].message == d.violations[0].message
