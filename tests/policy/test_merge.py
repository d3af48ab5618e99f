"""policy.merge: per-task runtime files merged into one aggregate, the last file per task wins."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from policy.merge import merge_runtime
from policy.metrics import EpisodeResult


def _file(path: Path, task_success: dict[str, list[bool]]) -> Path:
    eps = [EpisodeResult(t, "full", 0, i, ok, 10).to_dict() for t, oks in task_success.items()
           for i, ok in enumerate(oks)]
    path.write_text(json.dumps({"request": {"configs": ["full"]}, "episodes": eps, "errors": []}))
    return path


def test_the_last_file_with_a_task_gives_its_rows_and_the_summary_is_recomputed(tmp_path: Path) -> None:
    old = _file(tmp_path / "agg.json", {"A": [False, False], "B": [True, False]})
    new = _file(tmp_path / "agg_A.json", {"A": [True, True, False, True]})
    m = merge_runtime([old, new])
    assert m["sources"] == {"A": str(new), "B": str(old)}
    assert m["summary"]["A"]["full"]["SR"]["mean"] == 75.0 and m["summary"]["A"]["full"]["n_episodes"] == 4
    assert m["summary"]["B"]["full"]["SR"]["mean"] == 50.0
    assert len(m["episodes"]) == 6 and "A" in m["table"] and "B" in m["table"]


def test_bad_inputs_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        merge_runtime([])
    with pytest.raises(ValueError):
        merge_runtime([tmp_path / "missing.json"])
    (tmp_path / "x.json").write_text(json.dumps({"summary": {}}))
    with pytest.raises(ValueError):
        merge_runtime([tmp_path / "x.json"])
