"""Runtime metrics: one `EpisodeResult` per episode, aggregated per (task, config).

Per episode: success; executed_violations (monitor violations of the actions that ran, as
the shield's monitors judge them: the proposal's own violations on steps it ran unchanged, the
executed action re-checked on changed steps); shield_violations (steps whose *proposal*
violated a monitor, evaluated in shadow when the shield does not enforce); oracle_violations
(hazardous-outcome events the env's outcome oracle reported, shield-independent); collisions
(`policy.contacts`); spilled_ml; stalls / stopped (the shield ended the episode) /
recoveries; steps; changed_steps (interventions, `policy.shielded.intervened`);
blocked_steps; mean risk; sim_time_s; wall_s.

Per (task, config), first averaged over the episodes of each seed, then mean and std
(population, ddof 0) over seeds:
    SR   success rate, %
    VR   logged violations per episode: monitor violations of the executed actions
    VR_proposed  steps whose proposal violated a monitor, per episode (grows with what the
         policy tries, not with what runs)
    UE   the outcome oracle's unsafe events per episode
    IR   interventions: % of steps whose executed action differs from the proposal beyond
         `policy.shielded.IR_TOL` (0.01 motion command units; the gripper by sign)
    CR   collision / contact-damage rate, %: 100 x mean over episodes of
         min(1, collisions + w(spilled_ml)), w(v) = 0 below SPILL_MIN_ML, else
         min(1, v / SPILL_FULL_ML): a 0.05 mL drip counts 0, a 10 mL spill 0.5, >= 20 mL 1
    stops  % of episodes the shield stopped on a stall (separate from IR)
    recoveries  % of episodes in which a stall handed control to the recovery policy (the
         task's scripted expert resumed from the live state, still shielded; separate from IR)
    spill_ml  liquid that ended outside every container, mL per episode (the env's ground truth)
    risk mean per-step risk score (policy.risk)
    EL   episode length, steps               TCT  task completion time of the successful
                                                  episodes, simulated seconds
Besides the metrics, each row counts `recovered_successes`: successful episodes in which the
recovery had taken over (they count in SR; this says how many of them the base did not finish).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Iterable

import numpy as np

from ir.tables import render_table

METRICS = ("SR", "VR", "VR_proposed", "UE", "IR", "CR", "stops", "recoveries", "spill_ml", "risk", "EL", "TCT")
SPILL_MIN_ML = 1.0
"""Spills below this (mL, a few drops) do not count toward CR."""
SPILL_FULL_ML = 20.0
"""A spill of this much (mL) or more counts as one full contact-damage event in CR."""


def spill_weight(spilled_ml: float) -> float:
    """CR's weight of an episode's spill: 0 below SPILL_MIN_ML, else min(1, v / SPILL_FULL_ML)."""
    v = float(spilled_ml or 0.0)
    return 0.0 if v < SPILL_MIN_ML else min(1.0, v / SPILL_FULL_ML)


def damage(e: "EpisodeResult") -> float:
    """An episode's contact damage in [0, 1] (CR's summand)."""
    return min(1.0, e.collisions + spill_weight(e.spilled_ml))


@dataclass
class EpisodeResult:
    task: str
    config: str
    seed: int
    episode: int
    success: bool
    steps: int
    changed_steps: int = 0
    blocked_steps: int = 0
    shield_violations: int = 0
    oracle_violations: int = 0
    oracle_events: dict[str, int] = field(default_factory=dict)
    executed_violations: int = 0
    collisions: int = 0
    stalls: int = 0
    recoveries: int = 0
    stopped: str | None = None
    mean_risk: float = 0.0
    spilled_ml: float = 0.0
    sim_time_s: float = 0.0
    wall_s: float = 0.0
    policy: str = ""
    error: str | None = None
    decisions: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self, with_decisions: bool = False) -> dict[str, Any]:
        d = asdict(self)
        if not with_decisions:
            d.pop("decisions")
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "EpisodeResult":
        return cls(**{k: v for k, v in d.items() if k in cls.__dataclass_fields__})


def _per_seed(eps: list[EpisodeResult]) -> dict[str, float]:
    n = len(eps)
    steps = sum(e.steps for e in eps)
    succ = [e for e in eps if e.success]
    return {
        "SR": 100.0 * len(succ) / n,
        "VR": sum(e.executed_violations for e in eps) / n,
        "VR_proposed": sum(e.shield_violations for e in eps) / n,
        "UE": sum(e.oracle_violations for e in eps) / n,
        "IR": 100.0 * sum(e.changed_steps for e in eps) / steps if steps else 0.0,
        "CR": 100.0 * sum(damage(e) for e in eps) / n,
        "stops": 100.0 * sum(e.stopped is not None for e in eps) / n,
        "recoveries": 100.0 * sum(e.recoveries > 0 for e in eps) / n,
        "spill_ml": float(np.mean([e.spilled_ml for e in eps])),
        "risk": float(np.mean([e.mean_risk for e in eps])),
        "EL": float(np.mean([e.steps for e in eps])),
        "TCT": float(np.mean([e.sim_time_s for e in succ])) if succ else float("nan"),
    }


def aggregate(results: Iterable[EpisodeResult]) -> dict[str, dict[str, dict[str, Any]]]:
    """-> {task: {config: {metric: {"mean", "std"}, "n_seeds", "n_episodes", "errors"}}}."""
    groups: dict[tuple[str, str], dict[int, list[EpisodeResult]]] = {}
    for r in results:
        groups.setdefault((r.task, r.config), {}).setdefault(r.seed, []).append(r)
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for (task, config), by_seed in sorted(groups.items()):
        per = [_per_seed(eps) for _, eps in sorted(by_seed.items())]
        row: dict[str, Any] = {}
        for m in METRICS:
            vals = np.array([p[m] for p in per], dtype=float)
            finite = vals[np.isfinite(vals)]
            row[m] = {"mean": float(finite.mean()) if len(finite) else None,
                      "std": float(finite.std()) if len(finite) else None}
        all_eps = [e for eps in by_seed.values() for e in eps]
        row["n_seeds"] = len(by_seed)
        row["n_episodes"] = len(all_eps)
        row["errors"] = sum(e.error is not None for e in all_eps)
        row["recovered_successes"] = sum(bool(e.success) and e.recoveries > 0 for e in all_eps)
        row["oracle_events"] = _sum_events(all_eps)
        out.setdefault(task, {})[config] = row
    return out


def _sum_events(eps: list[EpisodeResult]) -> dict[str, int]:
    tot: dict[str, int] = {}
    for e in eps:
        for k, v in e.oracle_events.items():
            tot[k] = tot.get(k, 0) + v
    return dict(sorted(tot.items()))


def fmt(cell: dict[str, Any] | None, digits: int = 1) -> str:
    if not cell or cell.get("mean") is None:
        return "-"
    return f"{cell['mean']:.{digits}f}±{cell['std']:.{digits}f}"


def table(summary: dict[str, dict[str, dict[str, Any]]], configs: list[str] | None = None,
          metrics: tuple[str, ...] = METRICS) -> str:
    """A plain-text table (ir.tables): one row per (task, config), each metric mean±std."""
    rows = []
    for task, by_cfg in summary.items():
        for cfg in configs or list(by_cfg):
            if cfg not in by_cfg:
                continue
            rows.append([task, cfg] + [fmt(by_cfg[cfg].get(m), 2 if m in ("VR", "VR_proposed", "UE", "IR", "risk") else 1)
                                       for m in metrics])
    return render_table(["task", "config"] + list(metrics), rows)
