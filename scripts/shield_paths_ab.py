"""`scripts/shield_paths_two_specs.py`'s measurement on two trees side by side, in one run.

    python scripts/shield_paths_ab.py OLD_TREE NEW_TREE [--rounds 20] [--calls 200]

One worker process per tree (its own interpreter, cwd and PYTHONPATH the tree, so each
imports its own `shield`), both warmed up, then rounds alternate between the trees (A, B, A,
B, ...), so both see the same machine load. Each round runs every path of the two-spec
scenario (by default pass / block / modify with the specs, state and actions of
`shield_paths_two_specs.py`; `--scenario sop_*`: a real repair of the runtime guard's SOP specs
beside its passing twin) for `calls` timed calls (perf_counter_ns) and reports the
median per path. Printed: per tree the minimum over rounds of the per-round medians (us),
each path's ratio to that tree's pass, and, per round pair, the modify / pass ratio of each
tree (their spread); the load average before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

WORKER = r'''
import json, statistics, sys, time
from pathlib import Path
sys.path.insert(0, "scripts")
from ir.spec import load_jsonl
from semantics.action import SemanticAction as Act
from shield.shield import Shield
scenario = sys.argv[1]
if scenario == "two_specs":
    import shield_paths_two_specs as S
    from semantics.state_io import load_state
    sh, st, ACTIONS = Shield.from_specs(S.SPECS), load_state("examples/lab_state.yaml"), S.ACTIONS
else:  # the runtime guard's SOP specs on the bench state, one real repair each
    from shield.timing import paths_state
    sh = Shield.from_specs(list(load_jsonl(Path("examples/sop/pour_heat_specs.jsonl"))))
    st = paths_state()
    st.robot.holding = "beaker_a"
    made = {"sop_heat": lambda t: Act("heat", dest="beaker_c", equipment="hotplate", target_temperature_c=t),
            "sop_tilt": lambda t: Act("pour", src="beaker_a", dest="beaker_c", volume_ml=50.0, speed_m_s=0.05,
                                      tilt_rate_deg_s=t),
            "sop_transport": lambda t: Act("transport", src="beaker_a", speed_m_s=t, tilt_deg=0.0, zone="bench")}
    values = {"sop_heat": (50.0, 90.0), "sop_tilt": (20.0, 150.0), "sop_transport": (0.2, 0.5)}[scenario]
    ACTIONS = {"pass": made[scenario](values[0]), "modify": made[scenario](values[1])}
verdicts = {k: sh.filter(a, st).verdict.value for k, a in ACTIONS.items()}
assert all(v == k for k, v in verdicts.items()), verdicts
for _ in range(300):
    for a in ACTIONS.values():
        sh.filter(a, st)
clock = time.perf_counter_ns
print(json.dumps({"verdicts": verdicts}), flush=True)
for line in sys.stdin:
    calls = int(line)
    out = {}
    for k, a in ACTIONS.items():
        xs = []
        for _ in range(calls):
            t = clock()
            sh.filter(a, st)
            xs.append((clock() - t) / 1e3)
        out[k] = statistics.median(xs)
    print(json.dumps(out), flush=True)
'''


def _worker(tree: Path, scenario: str) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=str(tree), PYTHONDONTWRITEBYTECODE="1")  # a tree is only read
    return subprocess.Popen([sys.executable, "-c", WORKER, scenario], cwd=tree, env=env, text=True,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("trees", nargs=2, type=Path)
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--calls", type=int, default=200)
    ap.add_argument("--scenario", default="two_specs", choices=["two_specs", "sop_heat", "sop_tilt", "sop_transport"],
                    help="two_specs: shield_paths_two_specs.py's paths; sop_*: examples/sop/pour_heat_specs.jsonl "
                         "on the bench state, a heat to 90 C, a pour tilting at 150 deg/s, a transport at 0.5 m/s "
                         "(each beside its passing twin)")
    args = ap.parse_args()
    load_before = [round(x, 2) for x in os.getloadavg()]
    names = [str(t) for t in args.trees]
    workers = [_worker(t.resolve(), args.scenario) for t in args.trees]
    for n, w in zip(names, workers, strict=True):
        assert w.stdout is not None
        print(n, json.loads(w.stdout.readline()))
    res: dict[str, list[dict[str, float]]] = {n: [] for n in names}
    for _ in range(args.rounds):
        for n, w in zip(names, workers, strict=True):
            assert w.stdin is not None and w.stdout is not None
            w.stdin.write(f"{args.calls}\n")
            w.stdin.flush()
            res[n].append(json.loads(w.stdout.readline()))
    for w in workers:
        assert w.stdin is not None
        w.stdin.close()
        w.wait()
    for n in names:
        med = {k: min(r[k] for r in res[n]) for k in res[n][0]}
        per_round = [r["modify"] / r["pass"] for r in res[n]]
        print(f"{n}: min-of-medians us {({k: round(v, 2) for k, v in med.items()})} "
              f"ratio to pass {({k: round(v / med['pass'], 2) for k, v in med.items()})} "
              f"per-round modify/pass median {statistics.median(per_round):.2f} "
              f"(min {min(per_round):.2f}, max {max(per_round):.2f})")
    print("load average before", load_before, "after", [round(x, 2) for x in os.getloadavg()])


if __name__ == "__main__":
    main()
