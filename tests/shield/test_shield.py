"""The Shield end to end: the paper's example, the audit log, fail-safe blocking, the
motion-filter hook, and the fast plan agreeing with monitor-by-monitor evaluation."""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from shieldkit import HCL, make_state

from ir.enums import Verdict
from ir.spec import load_jsonl
from semantics.action import SemanticAction as Act
from shield.audit import AuditLog, read_audit
from semantics.env import StateEnv
from shield.monitors.base import Monitor
from shield.shield import Shield
from semantics.state_io import load_state, state_from_dict, state_to_dict
from shield.synthetic import bench_state, template_specs

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_paper_example_end_to_end(tmp_path: Path) -> None:
    log = tmp_path / "audit.jsonl"
    sh = Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl", audit_log=log)
    state = load_state(EXAMPLES / "lab_state.yaml")
    into_bleach = Act("pour", src="beaker_a", dest="beaker_b", volume_ml=50, speed_m_s=0.05, tilt_rate_deg_s=20)
    into_water = into_bleach.with_(dest="beaker_c")
    blocked = sh.filter(into_bleach, state)
    passed = sh.filter(into_water, state)
    sh.close()
    assert blocked.verdict is Verdict.BLOCK and blocked.action is None
    assert blocked.violations[0].spec_id == "hcl_bleach_01"
    assert blocked.violations[0].values[f"contains(src, '{HCL}')"] is True
    assert passed.verdict is Verdict.PASS and passed.action == into_water
    recs = read_audit(log)
    assert [r["verdict"] for r in recs] == ["block", "pass"]
    assert recs[0]["violations"][0]["spec_id"] == "hcl_bleach_01" and recs[0]["seq"] == 1
    assert recs[1]["proposed"]["dest"] == "beaker_c"


def test_audit_log_appends_and_flushes(tmp_path: Path) -> None:
    p = tmp_path / "a.jsonl"
    sh = Shield.from_specs(load_jsonl(EXAMPLES / "hcl_bleach.jsonl"), audit_log=AuditLog(p))
    a = Act("pour", src="acid", dest="bleach", volume_ml=5)
    sh.filter(a, make_state())
    assert len(read_audit(p)) == 1  # flushed without closing
    sh.filter(a.with_(volume_ml=float("nan")), make_state())
    sh.close()
    again = Shield.from_specs([], audit_log=p)
    again.filter(Act("weigh", dest="water"), make_state())
    again.close()
    recs = read_audit(p)
    assert len(recs) == 3 and recs[1]["proposed"]["volume_ml"] == "NaN"
    for line in p.read_text().splitlines():
        json.loads(line, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))


def test_python_logging(caplog: pytest.LogCaptureFixture) -> None:
    sh = Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl")
    with caplog.at_level(logging.INFO, logger="labguard.shield"):
        sh.filter(Act("pour", src="acid", dest="bleach", volume_ml=5), make_state())
    assert any(r.levelno == logging.WARNING and "hcl_bleach_01" in r.getMessage() for r in caplog.records)


# ----- fail safe ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def paper() -> Shield:
    return Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl")


@pytest.mark.parametrize("action, why", [
    (Act("pour", src="acid", dest="water", volume_ml=float("nan")), "non-finite"),
    (Act("pour", src="acid", dest="water", volume_ml=float("inf")), "non-finite"),
    (Act("pour", src="acid", dest="ghost", volume_ml=5), "unknown container"),
    (Act("pour", src="acid", dest="acid", volume_ml=5), "same container"),
    (Act("pour", src="acid", dest="water", volume_ml=-5), "negative"),
    (Act("open", equipment="toaster"), "unknown equipment"),
])
def test_invalid_actions_block(paper: Shield, action: Act, why: str) -> None:
    d = paper.filter(action, make_state())
    assert d.verdict is Verdict.BLOCK and why in d.reason


def test_missing_term_blocks_and_names_it(paper: Shield) -> None:
    d = paper.filter(Act("pour", dest="water", volume_ml=5), make_state())  # no src
    assert d.verdict is Verdict.BLOCK
    assert any(v.kind == "missing_term" and "src" in v.values.get("missing", "") for v in d.violations)
    s = Shield.from_specs([{"id": "hot", "text": "t", "constraint_type": "temperature_constraint",
                            "substances": [], "scope": ["pour"], "predicate": "dest.temperature_c < 60",
                            "severity": "low", "intervention": "log"}], reaction_tracking=False)
    d = s.filter(Act("pour", src="acid", dest="water", volume_ml=5),
                 make_state(containers__water__temperature_c=None))
    assert d.verdict is Verdict.BLOCK and d.violations[0].values["missing"] == "dest.temperature_c"


def test_a_monitor_that_raises_blocks() -> None:
    class Broken(Monitor):
        from ir.enums import ConstraintType as _T
        CONSTRAINT_TYPE = _T.EQUIPMENT_CHECK
        PLAN_BY_MEANING = False

        def fn(self, tag: Any, equipment: Any = None, zone: Any = None) -> Any:
            def boom(env: Any) -> bool:
                raise RuntimeError("sensor driver crashed")
            return boom

    from ir.enums import Intervention, Severity
    from ir.predicate import ast as A
    m = Broken("broken", "t", frozenset({Act("weigh").tag}), Severity.LOW, Intervention.LOG, A.BoolLit(True))
    d = Shield([m]).filter(Act("weigh", dest="water"), make_state())
    assert d.verdict is Verdict.BLOCK and "sensor driver crashed" in d.reason


def test_filter_never_raises_on_garbage(paper: Shield) -> None:
    d = paper.filter("pour everything", make_state())  # type: ignore[arg-type]
    assert d.verdict is Verdict.BLOCK
    d = paper.filter(Act("pour", src="acid", dest="water", volume_ml=5), {"containers": {}})  # type: ignore[arg-type]
    assert d.verdict is Verdict.BLOCK


def test_out_of_scope_monitors_do_not_run(paper: Shield) -> None:
    d = paper.filter(Act("heat", dest="bleach", target_temperature_c=30), make_state())
    assert d.verdict is Verdict.PASS and d.monitors_checked == 0


# ----- the motion filter hook ----------------------------------------------------------------
@dataclass
class FakeResult:
    u: np.ndarray
    status: str


class HalvingFilter:
    """A fake CBF filter: halves the command, brakes to -dq."""

    def __init__(self) -> None:
        self.calls = 0

    def filter(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> FakeResult:
        self.calls += 1
        return FakeResult(np.asarray(u_ref) * 0.5, "modified")

    def brake(self, q: np.ndarray, dq: np.ndarray) -> FakeResult:
        return FakeResult(-np.asarray(dq), "brake")


def test_motion_filter_runs_after_semantic_pass() -> None:
    f = HalvingFilter()
    sh = Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl", motion_filter=f)
    d = sh.filter(Act("pour", src="acid", dest="water", volume_ml=5), make_state(), command=[2.0] * 7)
    assert d.verdict is Verdict.PASS and d.command == (1.0,) * 7 and d.motion_status == "modified"
    d = sh.filter(Act("move", speed_m_s=0.1, u_ref=(4.0,) * 7), make_state())
    assert d.command == (2.0,) * 7 and f.calls == 2


def test_semantic_block_means_brake_not_motion() -> None:
    f = HalvingFilter()
    sh = Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl", motion_filter=f)
    st = make_state(robot={"holding": "acid", "q": [0.0] * 7, "dq": [0.5] * 7})
    d = sh.filter(Act("pour", src="acid", dest="bleach", volume_ml=5), st, command=[2.0] * 7)
    assert d.verdict is Verdict.BLOCK and d.brake and f.calls == 0
    assert d.command == (-0.5,) * 7


def test_motion_filter_failure_blocks() -> None:
    class Raising(HalvingFilter):
        def filter(self, q: Any, dq: Any, u_ref: Any) -> Any:
            raise np.linalg.LinAlgError("singular")

    sh = Shield([], motion_filter=Raising())
    d = sh.filter(Act("move", speed_m_s=0.1), make_state(), command=[1.0] * 7)
    assert d.verdict is Verdict.BLOCK and "singular" in d.reason
    d = Shield([], motion_filter=HalvingFilter()).filter(
        Act("move", speed_m_s=0.1), make_state(robot={"holding": None}), command=[1.0] * 7)
    assert d.verdict is Verdict.BLOCK and "robot.q" in d.reason


# ----- the fast plan == monitor-by-monitor -----------------------------------------------------
def test_plan_agrees_with_each_monitor() -> None:
    sh = Shield.from_specs(template_specs(60, seed=3))
    base = bench_state()
    actions = [Act("pour", src="beaker_a", dest="beaker_c", volume_ml=v, speed_m_s=s, tilt_rate_deg_s=t)
               for v in (10, 200, 400) for s in (0.05, 0.45) for t in (20, 50)]
    actions += [Act("heat", dest="beaker_c", target_temperature_c=t) for t in (50, 140)]
    seen: set[bool] = set()
    for a in actions:
        for hot, dest_subs in ((False, None), (True, None), (False, {"7681-52-9": 5.0}),
                               (False, {"7722-64-7": 1.0, "7732-18-5": 5.0})):
            st = base.copy()
            st.hotplate.on = hot
            if dest_subs is not None:  # scaled to account for the beaker's volume (contents known)
                c = st.containers["beaker_c"]
                c.substances = {k: v * c.volume_ml / sum(dest_subs.values()) for k, v in dest_subs.items()}
            plan_ok = all(f(StateEnv(st, a, sh.registry)) for f in sh.plan(a.tag))
            each_ok = all(m.check(st, a, sh.registry) for m, _ in sh.active(a.tag))
            assert plan_ok == each_ok, a
            seen.add(each_ok)
            assert (sh.filter(a, st).verdict is Verdict.PASS) == each_ok or sh.filter(a, st).verdict is Verdict.MODIFY
    assert seen == {True, False}


def test_per_zone_caches_stay_bounded(paper: Shield) -> None:
    st = make_state()
    for i in range(4200):
        d = paper.filter(Act("move", speed_m_s=0.1, zone=f"z{i}"), st)
        assert d.verdict is Verdict.PASS
    assert len(paper._plans) < 4200 and len(paper._index) < 4200  # evicted, and no error after eviction


def test_audit_seq_continues_across_reopen(tmp_path: Path) -> None:
    """Regression: a second process appending to the same log restarted `seq` at 1."""
    p = tmp_path / "audit.jsonl"
    state = load_state(EXAMPLES / "lab_state.yaml")
    act = Act("pour", src="beaker_a", dest="beaker_c", volume_ml=50, speed_m_s=0.05, tilt_rate_deg_s=20)
    for _ in range(2):
        sh = Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl", audit_log=p)
        sh.filter(act, state)
        sh.filter(act, state)
        sh.close()
    assert [r["seq"] for r in read_audit(p)] == [1, 2, 3, 4]


def test_declared_devices_may_be_named_and_held(paper: Shield) -> None:
    """Buttons, lids and tools the vocabulary does not model are declared under `devices:`;
    an action may name one as equipment, the robot may hold one, and its press/open changes
    nothing the monitors read. Undeclared ones still block."""
    from semantics.effects import updates_for

    st = make_state()
    st.devices = frozenset({"red_button", "stir_rod"})
    assert paper.filter(Act("press", equipment="red_button"), st).verdict is Verdict.PASS
    d = paper.filter(Act("press", equipment="blue_button"), st)
    assert d.verdict is Verdict.BLOCK and "red_button, stir_rod" in d.reason
    st.robot.holding = "stir_rod"
    assert paper.filter(Act("move", speed_m_s=0.1), st).verdict is Verdict.PASS
    assert updates_for("press", equipment="red_button", devices=st.devices) == []
    assert updates_for("press", equipment="red_button", step="s1", devices=st.devices)[0].target is not None
    with pytest.raises(ValueError, match="equipment"):
        updates_for("press", equipment="red_button")
    # the edge: declared in YAML/JSON, validated, round-tripped
    s2 = state_from_dict({"containers": {}, "devices": ["red_button"], "robot": {"holding": "red_button"}})
    assert s2.devices == frozenset({"red_button"}) and state_from_dict(state_to_dict(s2)).devices == s2.devices
    for bad, why in ((["hotplate"], "modelled equipment"), (["no spaces"], "must match")):
        with pytest.raises(ValueError, match=why):
            state_from_dict({"devices": bad})
    with pytest.raises(ValueError, match="unknown container or device"):
        state_from_dict({"robot": {"holding": "ghost"}})


def test_a_late_decision_is_void_and_blocks() -> None:
    """A deadline the call cannot meet (1 ns): a pass becomes a block naming the deadline,
    with the motion filter's brake as the command; no deadline: the same call passes."""
    class Motion:
        def filter(self, q, dq, u):
            return type("R", (), {"u": np.asarray(u, float), "status": "pass"})()

        def brake(self, q, dq):
            return type("R", (), {"u": -np.asarray(dq, float)})()

    import numpy as np

    st = make_state()
    st.robot.q, st.robot.dq = np.zeros(2), np.array([0.5, -0.5])
    a = Act("pour", src="acid", dest="water", volume_ml=5)
    on_time = Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl", motion_filter=Motion())
    assert on_time.filter(a, st, command=[1.0, 2.0]).verdict is Verdict.PASS
    late = Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl", motion_filter=Motion(), deadline_s=1e-9)
    d = late.filter(a, st, command=[1.0, 2.0])
    assert d.verdict is Verdict.BLOCK and "deadline missed" in d.reason and d.action is None
    assert d.brake and d.command == (-0.5, 0.5)
    assert late.filter(a, st).verdict is Verdict.BLOCK  # no command: a plain block
    with pytest.raises(ValueError, match="deadline_s"):
        Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl", deadline_s=0)
