"""`labguard bench plan`: fresh vs prepared plan checks per episode agree (timings are
reported, never asserted)."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from labguard_cli.main import app


def test_bench_plan_small() -> None:
    res = CliRunner().invoke(app, ["bench", "plan", "--episodes", "3", "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert d["reports_agree"] is True and d["episodes"] == 3
    assert d["prepared"]["first_ms"] > 0 and d["prepared"]["later_median_ms"] is not None
    assert set(d["machine"]) >= {"platform", "cpu", "cores"}

