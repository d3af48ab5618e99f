"""Rebuild a merged runtime-results file from per-task ones (`policy.merge.merge_runtime`).

    python scripts/merge_runtime.py OUT.json IN.json [IN.json ...] [--plot] [--tables]

e.g. the committed aggregate (the old aggregate first: it keeps only the tasks no per-task file has):
    python scripts/merge_runtime.py results/runtime_act_v2.json results/runtime_act_v2.json \
        results/runtime_act_v2_*.json --plot
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ir.outfile import write_output
from policy.merge import merge_runtime
from policy.plots import plot_per_task
from policy.results import tables_from_files


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("inputs", type=Path, nargs="+")
    ap.add_argument("--plot", action="store_true", help="also write OUT.png (SR per task, none vs full)")
    ap.add_argument("--tables", action="store_true",
                    help="then rebuild results/tables.md and summary.json from the committed result files")
    a = ap.parse_args()
    inputs = [p for p in a.inputs if not p.name.endswith("_interventions.json")]  # breakdowns, not results
    merged = merge_runtime(inputs)
    write_output(a.out, json.dumps(merged, indent=1, default=str) + "\n", force=True)
    if a.plot:
        plot_per_task(merged["summary"], a.out.with_suffix(".png"))
    print(merged["table"])
    print(f"wrote {a.out} ({len(merged['episodes'])} episodes; tasks from: "
          + ", ".join(f"{t}={Path(p).name}" for t, p in merged["sources"].items()) + ")")
    if a.tables:
        print("rebuilt results/tables.md from: " + ", ".join(tables_from_files()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
