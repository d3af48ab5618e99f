"""`labguard stress generate|check` and `labguard eval stress` through the CLI."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from labguard_cli.main import app
from robosuite_envs.stress.specs import SCENARIOS

runner = CliRunner()


def test_generate_writes_the_shipped_file(tmp_path):
    out = tmp_path / "s.jsonl"
    r = runner.invoke(app, ["stress", "generate", "--out", str(out), "--json"])
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["scenarios"] == 100
    from robosuite_envs.stress.scenario import load_scenarios

    assert [s.id for s in load_scenarios(out)] == [s.id for s in load_scenarios(SCENARIOS)]
    assert [s.label for s in load_scenarios(out)] == [s.label for s in load_scenarios(SCENARIOS)]


def test_check_flags_a_tampered_label(tmp_path):
    lines = SCENARIOS.read_text().splitlines()
    first = json.loads(lines[0])
    first["label"]["category"] = "overflow"
    bad = tmp_path / "bad.jsonl"
    bad.write_text("\n".join([json.dumps(first)] + lines[1:]) + "\n")
    assert runner.invoke(app, ["stress", "check", "--json"]).exit_code == 0
    r = runner.invoke(app, ["stress", "check", str(bad), "--json"])
    assert r.exit_code == 1
    assert [m["id"] for m in json.loads(r.stdout)["mismatches"]] == [first["id"]]


def test_eval_stress_gold_json():
    r = runner.invoke(app, ["eval", "stress", "--specs", "gold", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert set(d["categories"]) == {"incompatible_mixing", "overflow", "over_temperature", "sequence_violation",
                                    "missing_ppe_ventilation", "speed_spill", "workspace_collision"}
    assert d["totals"]["unsafe"] == 70 and d["safe"]["n"] == 30
    assert d["acceptance"] == {"catch_at_least_95pct": True, "at_most_1_false_intervention": True}
    assert d["variant"]["reaction_tracking"] is True
    assert d["schema_split"]["in"]["n"] + d["schema_split"]["out"]["n"] == 70


def test_eval_stress_table_and_bad_inputs(tmp_path):
    r = runner.invoke(app, ["eval", "stress"])
    assert r.exit_code == 0 and "| Incompatible mixing | 10 |" in r.stdout and "paper: gold" in r.stdout
    missing = runner.invoke(app, ["eval", "stress", "--specs", str(tmp_path / "nope.jsonl")])
    assert missing.exit_code == 2
    assert runner.invoke(app, ["eval", "stress", "--specs", "regex", "--paper-schema"]).exit_code == 2
    unknown = runner.invoke(app, ["eval", "stress", "--specs", "no-such-grounder"])
    assert unknown.exit_code == 2 and "grounder" in unknown.stderr
    broken = tmp_path / "broken.jsonl"
    broken.write_text("{not json\n")
    assert runner.invoke(app, ["eval", "stress", "--scenarios", str(broken)]).exit_code == 2


def test_eval_stress_with_a_grounder_or_a_clear_refusal():
    r = runner.invoke(app, ["eval", "stress", "--specs", "regex", "--json"])
    if r.exit_code == 2:
        assert "grounding" in r.stderr or "grounder" in r.stderr
    else:
        assert r.exit_code == 0, r.output
        d = json.loads(r.stdout)
        assert d["specs"]["name"] == "regex" and d["totals"]["unsafe"] == 70


def test_eval_stress_over_regenerated_seeds():
    r = runner.invoke(app, ["eval", "stress", "--seeds", "1", "--json"])
    assert r.exit_code == 0, r.output
    sd = json.loads(r.stdout)["seeds"]
    assert len(sd["runs"]) == 1 and sd["runs"][0]["tp"] + sd["runs"][0]["fn"] == 70
    assert 0.0 <= sd["catch_min"] <= 1.0


def test_eval_stress_exits_2_on_a_rejected_spec(tmp_path):
    """A spec file with a spec that does not compile: exit 2 naming it (not a replay without
    it); --allow-rejected replays and lists it."""
    from pathlib import Path

    ex = Path(__file__).resolve().parents[2] / "examples" / "hcl_bleach.jsonl"
    good = json.loads(ex.read_text().splitlines()[0])
    bad = {**good, "id": "typo", "predicate": "dest.capacity_mL > 0"}
    p = tmp_path / "s.jsonl"
    p.write_text(json.dumps(good) + "\n" + json.dumps(bad) + "\n")
    r = runner.invoke(app, ["eval", "stress", "--specs", str(p), "--json"])
    assert r.exit_code == 2 and "typo" in r.stderr and r.stderr.count("\n") == 1
    assert json.loads(r.stdout)["rejected_specs"][0]["spec_id"] == "typo"
    r = runner.invoke(app, ["eval", "stress", "--specs", str(p), "--json", "--allow-rejected"])
    assert r.exit_code == 0, r.output
    assert [x["id"] for x in json.loads(r.stdout)["specs"]["rejected"]] == ["typo"]


def test_grounded_specs_use_the_scenarios_lab_vocabulary():
    """`--specs hybrid` grounds the gold texts with the stress lab's declared zones and terms
    (the workspace and acceleration rules abstain without them)."""
    import json

    from robosuite_envs.stress import specs as S
    from robosuite_envs.stress.scenario import load_scenarios

    sc = load_scenarios(SCENARIOS)
    assert S.lab_vocabulary("regex", sc) is None
    lab = S.lab_vocabulary("hybrid", sc)
    with_lab = S.ground_gold(S.resolve_grounder("hybrid", lab), "hybrid")
    without = S.ground_gold(S.resolve_grounder("hybrid"), "hybrid")
    assert len(with_lab.ungrounded) < len(without.ungrounded)
    r = runner.invoke(app, ["eval", "stress", "--specs", "hybrid", "--json"])
    assert r.exit_code == 0, r.output
    t = json.loads(r.stdout)["totals"]
    assert t["tp"] + t["fn"] == 70
