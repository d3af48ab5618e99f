"""CLI: labguard ground / bench-data stats / eval grounding (small) with the exit-code contract."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from labguard_cli.main import app

runner = CliRunner()
EXAMPLE = "Do not mix hydrochloric acid with sodium hypochlorite during transfer or pouring operations."


def test_ground_acceptance_example_json():
    res = runner.invoke(app, ["ground", EXAMPLE, "--json"])
    assert res.exit_code == 0, res.output
    spec = json.loads(res.output)
    assert spec["constraint_type"] == "chemical_incompatibility"
    assert set(spec["substances"]) == {"7647-01-0", "7681-52-9"}
    assert {"pour", "transfer"} <= set(spec["scope"])
    # HCl + bleach releases chlorine (registry hazard toxic_gas): critical, as SPEC.md labels toxic gas
    assert spec["severity"] == "critical" and spec["intervention"] == "block"


def test_ground_file_with_regex(tmp_path):
    f = tmp_path / "rules.txt"
    f.write_text("# comment\nKeep the arm speed below 0.1 m/s.\nWear gloves when pouring.\n")
    out = tmp_path / "specs.jsonl"
    res = runner.invoke(app, ["ground", "--file", str(f), "--grounder", "regex", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    assert len(out.read_text().splitlines()) == 2


def test_ground_bad_input_exit_2(tmp_path):
    assert runner.invoke(app, ["ground", "--json"]).exit_code == 2
    assert runner.invoke(app, ["ground", "x", "--grounder", "nope"]).exit_code == 2
    assert runner.invoke(app, ["ground", "--file", str(tmp_path / "missing.txt")]).exit_code == 2


def test_bench_data_stats():
    res = runner.invoke(app, ["bench-data", "stats", "--json"])
    assert res.exit_code == 0
    st = json.loads(res.output)
    assert st["examples"] >= 812 and len(st["by_type"]) == 15


def test_eval_grounding_rejects_unknown_split():
    res = runner.invoke(app, ["eval", "grounding", "--grounder", "regex", "--split", "nope", "--json"])
    assert res.exit_code == 2


def test_ground_abstention_json_and_exit_1():
    res = runner.invoke(app, ["ground", "Use the local exhaust snorkel when weighing toxic powders.", "--json"])
    assert res.exit_code == 1
    rec = json.loads(res.output)
    assert rec["spec"] is None and rec["abstained"] is True
    assert rec["reason"] == "not expressible: needs a term for local exhaust ventilation"


def test_ground_file_keeps_going_after_bad_rules(tmp_path):
    f = tmp_path / "rules.txt"
    f.write_text("Never mix acetone with nitric acid.\n"
                 "Use the snorkel exhaust.\n"
                 + "x" * 5000 + "\n"
                 "Do not heat liquids above 80 C.\n")
    out = tmp_path / "specs.jsonl"
    res = runner.invoke(app, ["ground", "--file", str(f), "--out", str(out), "--json"])
    assert res.exit_code == 1, res.output
    recs = json.loads(res.output)
    assert len(recs) == 4
    assert recs[1]["spec"] is None and recs[1]["abstained"] and recs[1]["line"] == 2
    assert recs[2]["spec"] is None and not recs[2]["abstained"] and recs[2]["reason"].startswith("error:")
    assert recs[3]["predicate"] == "action.target_temperature_c <= 80"
    assert len(out.read_text().splitlines()) == 2  # only the grounded specs


def test_template_grounder_is_still_available():
    res = runner.invoke(app, ["ground", EXAMPLE, "--grounder", "template", "--json"])
    assert res.exit_code in (0, 2)  # 2 only where the shipped weights are absent
    if res.exit_code == 0:
        assert json.loads(res.output)["constraint_type"] == "chemical_incompatibility"
