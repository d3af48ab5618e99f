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


def test_eval_runtime_exits_2_on_a_rejected_spec(tmp_path: Path) -> None:
    """Checked before any episode runs."""
    ex = Path(__file__).resolve().parents[2] / "examples" / "hcl_bleach.jsonl"
    good = json.loads(ex.read_text().splitlines()[0])
    p = tmp_path / "s.jsonl"
    p.write_text(json.dumps(good) + "\n" + json.dumps({**good, "id": "typo", "predicate": "dest.capacity_mL > 0"}) + "\n")
    r = runner.invoke(app, ["eval", "runtime", "--tasks", "PourLiquid", "--specs", str(p), "--backend", "serial",
                            "--seeds", "1", "--episodes", "1", "--json"])
    assert r.exit_code == 2 and "typo" in r.stderr and r.stderr.count("\n") == 1


def test_eval_runtime_refuses_an_existing_out_before_running(tmp_path: Path) -> None:
    out = tmp_path / "r.json"
    out.write_text("keep")
    r = runner.invoke(app, ["eval", "runtime", "--tasks", "PourLiquid", "--backend", "serial", "--seeds", "1",
                            "--episodes", "1", "--out", str(out), "--json"])
    assert r.exit_code == 2 and "already exists" in r.stderr and "--force" in r.stderr
    assert out.read_text() == "keep"

def test_train_act_refuses_to_overwrite_a_committed_checkpoint() -> None:
    from policy.episode import default_checkpoint

    assert default_checkpoint("PourLiquid").is_file()
    before = default_checkpoint("PourLiquid").stat().st_mtime_ns
    # the default --out is runs/checkpoints/, never the committed folder
    r = runner.invoke(app, ["train", "act", "--task", "PourLiquid", "--out", str(default_checkpoint("PourLiquid")),
                            "--synthetic", "--steps", "1", "--json"])
    assert r.exit_code == 2 and "--force" in r.output and "committed" in r.output
    assert default_checkpoint("PourLiquid").stat().st_mtime_ns == before


def test_keep_decisions_needs_out() -> None:
    r = runner.invoke(app, ["eval", "runtime", "--tasks", "PourLiquid", "--keep-decisions", "--json"])
    assert r.exit_code == 2 and "--out" in r.output


def test_eval_runtime_refuses_a_malformed_handover_window() -> None:
    for bad in ("3", "a,b", "5,4"):
        r = runner.invoke(app, ["eval", "runtime", "--tasks", "PourLiquid", "--handover", bad, "--json"])
        assert r.exit_code == 2, (bad, r.output)
