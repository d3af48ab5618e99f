"""policy.results.tables_from_files: tables.md / summary.json rebuilt from the result files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from policy import results


def test_tables_copied_from_each_result_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(results, "RESULTS", tmp_path)
    (tmp_path / "runtime_act_v2.json").write_text(json.dumps({"table": "ACT TABLE", "errors": [{"e": 1}]}))
    (tmp_path / "runtime_scripted.json").write_text(json.dumps({"table": "SCRIPTED TABLE", "errors": []}))
    out = results.tables_from_files()
    assert list(out) == ["runtime_act_v2", "runtime_scripted"]  # a missing file is left out
    md = (tmp_path / "tables.md").read_text()
    assert "## runtime_act_v2" in md and "ACT TABLE" in md and "SCRIPTED TABLE" in md
    assert "ablation_pour" not in md
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["runtime_act_v2"]["errors"] == 1 and summary["runtime_scripted"]["errors"] == 0


def test_a_result_file_without_a_table_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(results, "RESULTS", tmp_path)
    (tmp_path / "ablation_pour.json").write_text(json.dumps({"episodes": []}))
    with pytest.raises(ValueError, match="no 'table'"):
        results.tables_from_files()
    assert not (tmp_path / "tables.md").exists()
