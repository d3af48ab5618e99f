"""Shield.filter pass / block / modify medians on two specs (examples/hcl_bleach.jsonl's
HCl-bleach rule and a `dest.fill_fraction <= 0.9` modify rule, plus the reaction monitor),
on examples/lab_state.yaml. Runs on any tree of this repository (old commits too), so two
trees can be compared side by side:

    cd TREE && PYTHONPATH=$PWD python scripts/shield_paths_two_specs.py

Each path: 20 interleaved rounds of 200 timed calls (perf_counter_ns) after a warm-up; the
minimum over rounds of the per-round median, in us, and each path's ratio to the pass."""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from ir.spec import load_jsonl
from semantics.action import SemanticAction as Act
from shield.shield import Shield
from semantics.state_io import load_state

SPECS = list(load_jsonl(Path("examples/hcl_bleach.jsonl")))[:1] + [
    {"id": "cap_mod", "text": "fill at most 90%", "constraint_type": "container_capacity", "substances": [],
     "scope": ["pour"], "predicate": "dest.fill_fraction <= 0.9", "severity": "high", "intervention": "modify"}]
POUR = dict(speed_m_s=0.05, tilt_rate_deg_s=20)
ACTIONS = {"pass": Act("pour", src="beaker_a", dest="beaker_c", volume_ml=50, **POUR),
           "block": Act("pour", src="beaker_a", dest="beaker_b", volume_ml=50, **POUR),
           "modify": Act("pour", src="beaker_a", dest="beaker_c", volume_ml=100, **POUR)}


def main() -> None:
    sh = Shield.from_specs(SPECS)
    st = load_state("examples/lab_state.yaml")
    for k, a in ACTIONS.items():
        d = sh.filter(a, st)
        print(f"{k}: {d.verdict.value}: {d.reason}")
        for _ in range(300):
            sh.filter(a, st)
    clock = time.perf_counter_ns
    res: dict[str, list[float]] = {k: [] for k in ACTIONS}
    for _ in range(20):
        for k, a in ACTIONS.items():
            xs = []
            for _ in range(200):
                t = clock()
                sh.filter(a, st)
                xs.append((clock() - t) / 1e3)
            res[k].append(statistics.median(xs))
    med = {k: min(v) for k, v in res.items()}
    print("median us:", {k: round(v, 2) for k, v in med.items()},
          "ratio to pass:", {k: round(v / med["pass"], 2) for k, v in med.items()})


if __name__ == "__main__":
    main()
