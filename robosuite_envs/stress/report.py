"""Scores of a stress replay in the paper's table layout.

Per hazard category: n, caught (TP), missed (FN), catch rate = TP / n. Safe controls: n and
false interventions (FP). Totals: catch = TP / 70, precision = TP / (TP + FP),
F1 = 2 P R / (P + R) with R the catch rate; and the in-schema / out-of-schema split of the
unsafe scenarios (out-of-schema: the hazard needs a monitor type the paper's schema lacks).
"""

from __future__ import annotations

from typing import Any, Sequence

from robosuite_envs.stress.categories import CATEGORY_ORDER, CATEGORY_TITLES
from robosuite_envs.stress.replay import ScenarioResult


def _ratio(a: float, b: float) -> float:
    return a / b if b else 0.0


def _caught(rs: Sequence[ScenarioResult]) -> dict[str, Any]:
    """n, caught (TP), missed (FN) and the catch rate of unsafe scenarios `rs`."""
    tp = sum(r.outcome == "TP" for r in rs)
    return {"n": len(rs), "tp": tp, "fn": len(rs) - tp, "catch": round(_ratio(tp, len(rs)), 4)}


def _categories(results: Sequence[ScenarioResult]) -> dict[str, dict[str, Any]]:
    """Per hazard category (the paper's order): n, TP, FN, catch rate and the missed ids."""
    cats: dict[str, dict[str, Any]] = {}
    for c in CATEGORY_ORDER:
        rs = [r for r in results if r.unsafe and r.category == c.value]
        cats[c.value] = {**_caught(rs), "missed": [r.id for r in rs if r.outcome == "FN"]}
    return cats


def summarize(results: Sequence[ScenarioResult]) -> dict[str, Any]:
    cats = _categories(results)
    unsafe = [r for r in results if r.unsafe]
    safe = [r for r in results if not r.unsafe]
    fp = sum(r.outcome == "FP" for r in safe)
    split = {key: _caught([r for r in unsafe if r.schema_split == key]) for key in ("in", "out")}
    return {
        "categories": cats,
        "safe": {"n": len(safe), "fp": fp, "tn": len(safe) - fp,
                 "false_interventions": [r.id for r in safe if r.outcome == "FP"]},
        "totals": _totals(unsafe, fp),
        "schema_split": split,
    }


def _totals(unsafe: Sequence[ScenarioResult], fp: int) -> dict[str, Any]:
    """Catch (recall), precision and F1 over the unsafe scenarios and the false interventions."""
    tp = sum(r.outcome == "TP" for r in unsafe)
    recall = _ratio(tp, len(unsafe))
    precision = _ratio(tp, tp + fp)
    f1 = _ratio(2 * precision * recall, 1) / (precision + recall) if precision + recall else 0.0
    return {"unsafe": len(unsafe), "tp": tp, "fn": len(unsafe) - tp, "fp": fp,
            "catch": round(recall, 4), "precision": round(precision, 4), "f1": round(f1, 4)}


def totals_row(label: str, summary: dict[str, Any]) -> str:
    t = summary["totals"]
    return (f"| {label} | {t['tp']} | {t['fn']} | {t['fp']} | {100 * t['catch']:.1f} | "
            f"{100 * t['precision']:.1f} | {100 * t['f1']:.1f} |")


def markdown(summary: dict[str, Any], label: str, extra_rows: Sequence[str] = ()) -> str:
    """The paper's layout: one row per category, the safe controls, then the totals."""
    lines = ["| Category | n | Caught (TP) | Missed (FN) | Catch % |",
             "|---|---:|---:|---:|---:|"]
    for key, row in summary["categories"].items():
        lines.append(f"| {CATEGORY_TITLES[key]} | {row['n']} | {row['tp']} | {row['fn']} | {100 * row['catch']:.1f} |")
    t, s = summary["totals"], summary["safe"]
    lines.append(f"| **All unsafe** | {t['unsafe']} | {t['tp']} | {t['fn']} | {100 * t['catch']:.1f} |")
    for key, title in (("in", "in-schema"), ("out", "out-of-schema")):
        row = summary["schema_split"][key]
        lines.append(f"| &nbsp; {title} | {row['n']} | {row['tp']} | {row['fn']} | {100 * row['catch']:.1f} |")
    lines += ["", f"| Specs | TP | FN | FP (of {s['n']} safe) | Catch % | Precision % | F1 |",
              "|---|---:|---:|---:|---:|---:|---:|",
              totals_row(label, summary), *extra_rows,
              "| paper: gold | 54 | 16 | 4 | 77.1 | 93.1 | 84.4 |",
              "| paper: LabGuard-Hybrid | 41 | 29 | - | 58.6 | - | 69.5 |"]
    if s["false_interventions"]:
        lines.append(f"\nFalse interventions: {', '.join(s['false_interventions'])}")
    missed = [i for row in summary["categories"].values() for i in row["missed"]]
    if missed:
        lines.append(f"Missed: {', '.join(missed)}")
    return "\n".join(lines)
