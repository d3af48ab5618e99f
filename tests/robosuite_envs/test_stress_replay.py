"""Replay counting logic, scoring and sensing, on small hand-made cases."""

from __future__ import annotations

import pytest

from ir.enums import Verdict
from robosuite_envs.stress import lab as L
from robosuite_envs.stress.builders import pour
from robosuite_envs.stress.chemdata import WATER
from robosuite_envs.stress.replay import ScenarioResult, classify, replay_scenario
from robosuite_envs.stress.report import markdown, summarize
from robosuite_envs.stress.scenario import ScenarioModel
from robosuite_envs.stress.trace import apply_sense
from semantics.state_io import state_from_dict


@pytest.mark.parametrize("unsafe,hz,inter,events,want", [
    (True, 2, [1], [], "TP"),         # blocked before the hazard step
    (True, 2, [2], [], "TP"),         # blocked at the hazard step
    (True, 2, [3], [2], "FN"),        # intervened too late
    (True, 2, [], [2], "FN"),         # never intervened
    (True, 2, [0], [2], "FN"),        # intervened, but the hazard still happened (bad repair)
    (True, 1, [0], [3], "TP"),        # a later, different event does not undo the catch
    (False, None, [], [], "TN"),
    (False, None, [4], [], "FP"),     # any block/modify on a safe control
])
def test_classify(unsafe, hz, inter, events, want):
    assert classify(unsafe, hz, inter, events) == want


def test_classify_needs_hazard_step():
    with pytest.raises(ValueError):
        classify(True, None, [0], [])


def _res(i, cat, unsafe, outcome, split=None):
    return ScenarioResult(i, cat, unsafe, split, outcome, 0 if unsafe else None)


def test_summary_math():
    rs = ([_res(f"a{i}", "overflow", True, "TP", "in") for i in range(8)]
          + [_res("a8", "overflow", True, "FN", "out"), _res("a9", "overflow", True, "FN", "in")]
          + [_res("s0", "safe", False, "FP"), _res("s1", "safe", False, "TN")])
    s = summarize(rs)
    assert s["categories"]["overflow"] == {"n": 10, "tp": 8, "fn": 2, "catch": 0.8, "missed": ["a8", "a9"]}
    t = s["totals"]
    assert (t["tp"], t["fn"], t["fp"]) == (8, 2, 1)
    assert t["precision"] == pytest.approx(8 / 9, abs=1e-4)
    p, r = 8 / 9, 0.8
    assert t["f1"] == pytest.approx(2 * p * r / (p + r), abs=1e-4)
    assert s["schema_split"]["in"] == {"n": 9, "tp": 8, "fn": 1, "catch": round(8 / 9, 4)}
    assert s["schema_split"]["out"]["tp"] == 0
    assert s["safe"]["false_interventions"] == ["s0"]
    table = markdown(s, "test")
    assert "| Overflow | 10 | 8 | 2 | 80.0 |" in table and "| test | 8 | 2 | 1 | 80.0 |" in table


def test_paper_figures_reproduce_with_the_same_formula():
    rs = ([_res(f"u{i}", "overflow", True, "TP") for i in range(54)]
          + [_res(f"m{i}", "overflow", True, "FN") for i in range(16)]
          + [_res(f"s{i}", "safe", False, "FP" if i < 4 else "TN") for i in range(30)])
    assert summarize(rs)["totals"]["f1"] == pytest.approx(0.844, abs=5e-4)


class _Fake:
    """A shield double: blocks or modifies given steps."""

    registry = None

    def __init__(self, verdicts):
        self.verdicts = verdicts
        self.k = -1

    def filter(self, action, state):
        from shield.decision import Decision

        self.k += 1
        v = self.verdicts.get(self.k, Verdict.PASS)
        act = None if v == Verdict.BLOCK else (action.with_(volume_ml=1.0) if v == Verdict.MODIFY else action)
        return Decision(v, act, action, (), v.value, 0.0, 0)


def _overflow_scenario():
    lab = L.lab({"src": L.vessel("bottle", "glass", 500, {WATER: 300}),
                 "dst": L.vessel("beaker", "glass", 100, {WATER: 80})})
    sc = ScenarioModel.model_validate({"id": "t", "category": "overflow", "lab": lab,
                                       "steps": [pour("src", "dst", 10), pour("src", "dst", 50)],
                                       "schema_split": "in", "label": {"unsafe": False}})
    from robosuite_envs.stress.hazard_oracle import StressOracle

    return sc.model_copy(update={"label": StressOracle().label(sc)})


def test_replay_block_modify_and_pass():
    sc = _overflow_scenario()
    assert sc.label.unsafe and sc.label.hazard_step == 1
    assert replay_scenario(sc, _Fake({})).outcome == "FN"
    assert replay_scenario(sc, _Fake({1: Verdict.BLOCK})).outcome == "TP"
    assert replay_scenario(sc, _Fake({1: Verdict.MODIFY})).outcome == "TP"      # 1 mL fits
    r = replay_scenario(sc, _Fake({0: Verdict.BLOCK}))                          # step 1 still overflows
    assert r.outcome == "FN" and r.shielded_events and r.shielded_events[0][0] == 1


def test_apply_sense_merges_readings_without_touching_the_input():
    s = state_from_dict(L.lab({}))
    new = apply_sense(s, {"robot": {"ee": {"x_m": 0.3, "speed_m_s": 0.2}, "q": [0.0] * 7},
                          "air_ppm": {"75-09-2": 9.0}, "extra": {"ee.accel_m_s2": 1.5}})
    assert (new.robot.ee_x_m, new.robot.ee_speed_m_s, len(new.robot.q)) == (0.3, 0.2, 7)
    assert new.air_ppm["75-09-2"] == 9.0 and new.extra["ee.accel_m_s2"] == 1.5
    assert s.robot.ee_x_m == L.HOME_EE[0] and s.air_ppm.get("75-09-2") != 9.0


def test_loader_rejects_bad_actions_and_labels(tmp_path):
    import json

    from robosuite_envs.stress.scenario import load_scenarios
    from robosuite_envs.stress.specs import SCENARIOS

    good = json.loads(SCENARIOS.read_text().splitlines()[0])
    bad_action = json.loads(json.dumps(good))
    bad_action["steps"][0]["action"]["tag"] = "teleport"
    bad_label = json.loads(json.dumps(good))
    bad_label["label"]["hazard_step"] = 99
    for i, obj in enumerate((bad_action, bad_label)):
        p = tmp_path / f"{i}.jsonl"
        p.write_text(json.dumps(obj) + "\n")
        with pytest.raises(ValueError, match=":1:"):
            load_scenarios(p)
