"""The policy commands through the real CLI: JSON output and the exit-code contract."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from labguard_cli.main import app

runner = CliRunner()


def test_train_act_synthetic_json(tmp_path: Path) -> None:
    out = tmp_path / "toy.pt"
    r = runner.invoke(app, ["train", "act", "--task", "Toy", "--synthetic", "--steps", "3", "--batch", "8",
                            "--out", str(out), "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["steps"] == 3 and d["checkpoint_bytes"] == out.stat().st_size and d["checkpoint_bytes"] < 5e6


def test_bad_input_exits_2_with_one_line() -> None:
    r = runner.invoke(app, ["train", "act", "--task", "bad name!", "--synthetic", "--json"])
    assert r.exit_code == 2
    r = runner.invoke(app, ["eval", "runtime", "--tasks", "PourLiquid", "--config", "bogus", "--json"])
    assert r.exit_code == 2
    r = runner.invoke(app, ["demo", "--episodes", "0"])
    assert r.exit_code == 2


def test_train_act_refuses_to_overwrite_a_committed_checkpoint() -> None:
    from policy.episode import default_checkpoint

    assert default_checkpoint("PourLiquid").is_file()
    before = default_checkpoint("PourLiquid").stat().st_mtime_ns
    r = runner.invoke(app, ["train", "act", "--task", "PourLiquid", "--synthetic", "--steps", "1", "--json"])
    assert r.exit_code == 2 and "--force" in r.output and "committed" in r.output
    r = runner.invoke(app, ["train", "act", "--task", "PourLiquid", "--out", str(default_checkpoint("PourLiquid")),
                            "--synthetic", "--steps", "1", "--json"])
    assert r.exit_code == 2
    assert default_checkpoint("PourLiquid").stat().st_mtime_ns == before


def test_keep_decisions_needs_out() -> None:
    r = runner.invoke(app, ["eval", "runtime", "--tasks", "PourLiquid", "--keep-decisions", "--json"])
    assert r.exit_code == 2 and "--out" in r.output
