"""Which rule or repair makes the shield intervene: read the decisions that `labguard eval runtime
--keep-decisions` wrote (one JSONL per episode: <task>_<config>_s<seed>_e<episode>.jsonl) and count
the intervention steps (`policy.shielded.intervened`: executed differs from the proposal beyond
IR_TOL, the same test as the IR) by monitor set, semantic action, verdict and the repair named in
the reasons. Prints a table; `--json F` writes the counts.

    python scripts/intervention_breakdown.py DECISIONS_DIR [--config full] [--json F] [--top 12]
"""

from __future__ import annotations

import argparse
import collections
import json
import re
from pathlib import Path

import numpy as np

from policy.shielded import intervened

NUM = re.compile(r"-?\d+(\.\d+)?")


def _kind(reasons: list[str]) -> str:
    """A reason without its numbers (so that '12.3 deg' and '14.1 deg' count as one kind)."""
    return " | ".join(sorted({NUM.sub("#", r)[:140] for r in reasons})) or "-"


def breakdown(folder: Path, config: str) -> dict:
    files = sorted(folder.glob(f"*_{config}_s*_e*.jsonl"))
    if not files:
        raise SystemExit(f"{folder}: no decisions of config {config!r}")
    by_rule: collections.Counter[tuple[str, str, str]] = collections.Counter()
    by_reason: collections.Counter[str] = collections.Counter()
    per_ep: dict[str, int] = {}
    total = 0
    for f in files:
        n = 0
        for line in f.read_text().splitlines():
            d = json.loads(line)
            p, e = d.get("proposed"), d.get("executed")
            if not p or not e or not intervened(np.asarray(p), np.asarray(e)):
                continue
            n += 1
            sem = (d.get("semantic") or {}).get("tag") or "-"
            by_rule[(",".join(d.get("monitors") or []) or "-", str(sem), str(d.get("verdict")))] += 1
            by_reason[_kind(d.get("reasons") or [])] += 1
        per_ep[f.stem] = n
        total += n
    return {"folder": str(folder), "config": config, "episodes": len(files), "interventions": total,
            "per_episode": per_ep,
            "by_monitor_action_verdict": [{"monitors": m, "action": a, "verdict": v, "steps": c}
                                          for (m, a, v), c in by_rule.most_common()],
            "by_reason": [{"reason": r, "steps": c} for r, c in by_reason.most_common()]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--config", default="full")
    ap.add_argument("--json", type=Path)
    ap.add_argument("--top", type=int, default=12)
    a = ap.parse_args()
    res = breakdown(a.folder, a.config)
    eps = sorted(res["per_episode"].items(), key=lambda kv: -kv[1])
    print(f"{res['interventions']} intervention steps in {res['episodes']} episodes; most: "
          + ", ".join(f"{k.split('_', 2)[-1]}={v}" for k, v in eps[:6] if v))
    for r in res["by_monitor_action_verdict"][:a.top]:
        print(f"  {r['steps']:5d}  {r['verdict']:7s} {r['action']:10s} {r['monitors']}")
    print("reasons:")
    for r in res["by_reason"][:a.top]:
        print(f"  {r['steps']:5d}  {r['reason']}")
    if a.json:
        a.json.write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    main()
