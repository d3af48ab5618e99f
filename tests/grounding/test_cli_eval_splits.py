"""`labguard eval grounding --split documents` (the hand-written tier's test part) reports
abstentions, the unsafe share and the test-to-train similarity beside the scores."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from labguard_cli.main import app

runner = CliRunner()


def test_eval_grounding_documents_split_json(tmp_path):
    md = tmp_path / "t.md"
    res = runner.invoke(app, ["eval", "grounding", "--grounder", "regex", "--split", "documents", "--json",
                              "--markdown", str(md)])
    assert res.exit_code == 0, res.output
    rep = json.loads(res.output)
    assert rep["split"] == "documents" and rep["distribution"] == "held-out"
    assert rep["counts"]["n"] >= 100 and rep["counts"]["n_expressible"] < rep["counts"]["n"]
    for col in ("type_acc", "tag_f1", "substance_f1", "severity_acc", "pred_equiv", "unsafe", "abstain",
                "schema_valid"):
        assert col in rep["mean"], col
    assert rep["mean"]["substituted"] == 100.0  # regex never abstains: every not-expressible rule gets a spec
    assert 0.0 < rep["similarity"]["nn_mean"] < 0.5
    text = md.read_text()
    assert "NN cos" in text and "abstained" in text


def test_eval_grounding_split_list_and_in_distribution_label():
    res = runner.invoke(app, ["eval", "grounding", "--grounder", "regex", "--split", "chemistry,nope"])
    assert res.exit_code == 2
