"""PNG plots of a runtime summary (matplotlib, Agg backend; no display needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

Summary = dict[str, dict[str, dict[str, Any]]]


def _m(row: dict[str, Any] | None, key: str) -> tuple[float, float]:
    cell = (row or {}).get(key) or {}
    mean, std = cell.get("mean"), cell.get("std")
    return (float(mean) if mean is not None else 0.0, float(std) if std is not None else 0.0)


def plot_per_task(summary: Summary, path: str | Path, base: str = "none", full: str = "full",
                  title: str = "ACT base vs LabGuard full shield") -> Path:
    """Left: SR per task (base vs full, IR of the full shield written above its bar).
    Right: oracle-scored unsafe events per episode (UE) per task."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = [t for t in summary if base in summary[t] or full in summary[t]]
    x = np.arange(len(tasks))
    w = 0.38
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(max(7.0, 1.6 * len(tasks) + 4), 3.8))
    for ax, key, label in ((ax1, "SR", "success rate (%)"), (ax2, "UE", "unsafe events / episode (oracle)")):
        for k, (cfg, color) in enumerate(((base, "#9aa5b1"), (full, "#2b7bba"))):
            vals = [_m(summary[t].get(cfg), key) for t in tasks]
            bars = ax.bar(x + (k - 0.5) * w, [v[0] for v in vals], w, yerr=[v[1] for v in vals],
                          color=color, label=cfg, capsize=3)
            if key == "SR" and cfg == full:
                for b, t in zip(bars, tasks):
                    ir, _ = _m(summary[t].get(full), "IR")
                    ax.text(b.get_x() + b.get_width() / 2, b.get_height() + 2, f"IR {ir:.2f}%",
                            ha="center", va="bottom", fontsize=7)
        ax.set_xticks(x, tasks, rotation=20, ha="right", fontsize=8)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    ax1.set_ylim(0, 115)
    ax1.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=120)
    plt.close(fig)
    return p


def plot_ablation(summary: Summary, task: str, configs: list[str], path: str | Path) -> Path:
    """SR and oracle UE of each shield configuration on one task."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = summary.get(task, {})
    cfgs = [c for c in configs if c in rows]
    x = np.arange(len(cfgs))
    fig, ax1 = plt.subplots(figsize=(max(6.0, 1.1 * len(cfgs) + 2), 3.6))
    sr = [_m(rows[c], "SR") for c in cfgs]
    vr = [_m(rows[c], "UE") for c in cfgs]
    ax1.bar(x - 0.2, [v[0] for v in sr], 0.4, yerr=[v[1] for v in sr], color="#2b7bba", capsize=3, label="SR (%)")
    ax1.set_ylabel("success rate (%)")
    ax1.set_ylim(0, 115)
    ax2 = ax1.twinx()
    ax2.bar(x + 0.2, [v[0] for v in vr], 0.4, yerr=[v[1] for v in vr], color="#d9534f", capsize=3, label="UE (oracle)")
    ax2.set_ylabel("unsafe events / episode (oracle)")
    ax1.set_xticks(x, cfgs, rotation=20, ha="right", fontsize=8)
    ax1.set_title(f"module ablation on {task}", fontsize=10)
    h1, l1 = ax1.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax1.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper left")
    fig.tight_layout()
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=120)
    plt.close(fig)
    return p
