"""Merge runtime-evaluation JSON files (`policy.runtime_eval.run_eval` outputs) into one: the
committed aggregate `results/runtime_act_v2.json` is rebuilt from the per-task files
`results/runtime_act_v2_<T>.json` (`scripts/merge_runtime.py`, docs/policy.md).

Files are read in order; a task's rows (its summary and episodes) come from the LAST file that
has it, so an older aggregate given first keeps only the tasks no per-task file re-ran. The
summary is recomputed from the merged episodes (`policy.metrics.aggregate`), never copied;
`sources` records which file each task came from.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from policy.metrics import EpisodeResult, aggregate, table

MAX_BYTES = 200_000_000
"""Largest input file read (bytes)."""


def _load(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ValueError(f"no runtime results at {path}")
    if path.stat().st_size > MAX_BYTES:
        raise ValueError(f"{path} is larger than {MAX_BYTES} bytes")
    data = json.loads(path.read_text())
    if not isinstance(data, dict) or not isinstance(data.get("episodes"), list):
        raise ValueError(f"{path} is not a runtime evaluation output (no 'episodes' list)")
    return data


def _errors_of(data: dict[str, Any], owner: dict[str, Path], p: Path) -> list[dict[str, Any]]:
    """The failed jobs a file reports for the tasks it gives (an error of a task no episode
    of any file has stays with the file that reported it)."""
    return [e for e in data.get("errors", []) if owner.get(str(e.get("task")), p) == p]


def _configs(data: dict[str, Any]) -> list[str]:
    req = data.get("request")
    return [str(c) for c in req.get("configs", [])] if isinstance(req, dict) else []


def merge_runtime(paths: list[Path]) -> dict[str, Any]:
    """-> {"sources", "requests", "summary", "episodes", "errors", "table"} of the merged files."""
    if not paths:
        raise ValueError("nothing to merge")
    loaded = [(Path(p), _load(Path(p))) for p in paths]
    owner = {str(e["task"]): p for p, data in loaded for e in data["episodes"]}  # the last file wins
    episodes: list[dict[str, Any]] = []
    errors: list[dict[str, Any]] = []
    requests: dict[str, Any] = {}
    configs: list[str] = []
    for p, data in loaded:
        mine = [e for e in data["episodes"] if owner[str(e["task"])] == p]
        if not mine:
            continue
        requests[str(p)] = data.get("request")
        episodes += mine
        errors += _errors_of(data, owner, p)
        configs += [c for c in _configs(data) if c not in configs]
    summary = aggregate(EpisodeResult.from_dict(e) for e in episodes)
    return {"sources": {t: str(p) for t, p in sorted(owner.items())}, "requests": requests,
            "summary": summary, "episodes": episodes, "errors": errors,
            "table": table(summary, configs or None)}
