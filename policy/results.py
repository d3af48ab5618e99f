"""Regenerate the committed results (results/*.json, *.png, tables.md) with one command:

    labguard eval runtime --preset results

1. runtime_act_v2: every task with a committed v2 ACT checkpoint (policy/checkpoints/v2),
   configurations none vs full (full needs the motion filter; without it the shielded row is
   'semantic', and the JSON says so), the stall recovery on (docs/policy.md);
2. runtime_scripted: the same tasks with the scripted expert as the base policy (the
   at-ceiling reference for the intervention rate);
3. ablation_pour: the controlled pour stress scenario (the scripted PourLiquid expert's
   actions scaled by 1.8 plus noise of std 0.2: a weak base policy that spills), all six
   configurations.
At the paper's scale: 3 seeds x 10 episodes each (seeds=/episodes= to change it).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from policy.paths import V2_DIR
from ir.outfile import write_output
from policy.envs_adapter import motion_available
from policy.runtime_eval import ABLATION_ORDER, EvalRequest, run_eval

RESULTS = Path(__file__).resolve().parent.parent / "results"


def _motion_available() -> bool:
    return motion_available()[0]


def regenerate(progress: bool = True, backend: str = "process", workers: int | None = None,
               seeds: int = 3, episodes: int = 10) -> dict[str, Any]:
    tasks = sorted(p.stem.removeprefix("act_") for p in V2_DIR.glob("act_*.pt"))
    if not tasks:
        raise ValueError(f"no v2 ACT checkpoints in {V2_DIR}; run `labguard train act --task T --out ...` first")
    shielded = "full" if _motion_available() else "semantic"
    RESULTS.mkdir(exist_ok=True)
    out: dict[str, Any] = {}
    main = run_eval(EvalRequest(tasks=tasks, configs=["none", shielded], seeds=seeds, episodes=episodes,
                                policy="act", checkpoint_dir=V2_DIR, backend=backend, workers=workers,
                                progress=progress, out=RESULTS / "runtime_act_v2.json", force=True))
    out["runtime_act_v2"] = {"table": main["table"], "errors": len(main["errors"]), "shielded_config": shielded}
    scr = run_eval(EvalRequest(tasks=tasks, configs=["none", shielded], seeds=seeds, episodes=episodes,
                               policy="scripted", backend=backend, workers=workers, progress=progress,
                               out=RESULTS / "runtime_scripted.json", force=True))
    out["runtime_scripted"] = {"table": scr["table"], "errors": len(scr["errors"]), "shielded_config": shielded}
    if "PourLiquid" in tasks:
        configs = [c for c in ABLATION_ORDER if c != "action" or _motion_available()]
        abl = run_eval(EvalRequest(tasks=["PourLiquid"], configs=configs, seeds=seeds, episodes=episodes,
                                   policy="perturbed", base="scripted", gain=1.8, noise=0.2, backend=backend,
                                   workers=workers, progress=progress, out=RESULTS / "ablation_pour.json",
                                   force=True))
        out["ablation_pour"] = {"table": abl["table"], "errors": len(abl["errors"]), "configs": configs}
    write_tables(out)
    return out


def write_tables(out: dict[str, Any]) -> None:
    """results/tables.md and summary.json from the sections of `out` (name -> table, errors)."""
    md = ["# Runtime results (regenerate: `labguard eval runtime --preset results`)", ""]
    for k, v in out.items():
        md += [f"## {k}", "", "```", v["table"], "```", ""]
    write_output(RESULTS / "tables.md", "\n".join(md), force=True)  # the repo's results, regenerated
    write_output(RESULTS / "summary.json", json.dumps(out, indent=1) + "\n", force=True)


def tables_from_files() -> dict[str, Any]:
    """tables.md and summary.json rebuilt from the committed result files (runtime_act_v2.json,
    runtime_scripted.json, ablation_pour.json: each as last written, e.g. per task and merged
    by scripts/merge_runtime.py), without running anything."""
    out: dict[str, Any] = {}
    for name in ("runtime_act_v2", "runtime_scripted", "ablation_pour"):
        path = RESULTS / f"{name}.json"
        if not path.is_file():
            continue
        d = json.loads(path.read_text())
        if not isinstance(d, dict) or not isinstance(d.get("table"), str):
            raise ValueError(f"{path}: no 'table' text to copy")
        out[name] = {"table": d["table"], "errors": len(d.get("errors") or [])}
    write_tables(out)
    return out
