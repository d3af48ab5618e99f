"""`labguard bench filter` reports every verdict path beside both baselines (timings are
reported, never asserted)."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from labguard_cli.main import app


def test_bench_filter_reports_every_path() -> None:
    res = CliRunner().invoke(app, ["bench", "filter", "--sizes", "3,20", "--calls", "200", "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.output)["rows"]
    assert [r["verdicts"] for r in rows][-1] == {"pass": ["pass"], "block": ["block"], "modify": ["modify"]}
    for r in rows:
        assert set(r["filter"]) == set(r["closure_baseline"]) == set(r["naive_walk"]) == {"pass", "block", "modify"}
