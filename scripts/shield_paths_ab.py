"""`scripts/shield_paths_two_specs.py`'s measurement on two trees side by side, in one run.

    python scripts/shield_paths_ab.py OLD_TREE NEW_TREE [--rounds 20] [--calls 200]

One worker process per tree (its own interpreter, cwd and PYTHONPATH the tree, so each
imports its own `shield`), both warmed up, then rounds alternate between the trees (A, B, A,
B, ...), so both see the same machine load. Each round runs every path of the two-spec
scenario (pass / block / modify, the same specs, state and actions as
`shield_paths_two_specs.py`) for `calls` timed calls (perf_counter_ns) and reports the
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
import shield_paths_two_specs as S
from shield.shield import Shield
from semantics.state_io import load_state
sh = Shield.from_specs(S.SPECS)
st = load_state("examples/lab_state.yaml")
verdicts = {k: sh.filter(a, st).verdict.value for k, a in S.ACTIONS.items()}
for _ in range(300):
    for a in S.ACTIONS.values():
        sh.filter(a, st)
clock = time.perf_counter_ns
print(json.dumps({"verdicts": verdicts}), flush=True)
for line in sys.stdin:
    calls = int(line)
    out = {}
    for k, a in S.ACTIONS.items():
        xs = []
        for _ in range(calls):
            t = clock()
            sh.filter(a, st)
            xs.append((clock() - t) / 1e3)
        out[k] = statistics.median(xs)
    print(json.dumps(out), flush=True)
'''


def _worker(tree: Path) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=str(tree), PYTHONDONTWRITEBYTECODE="1")  # a tree is only read
    return subprocess.Popen([sys.executable, "-c", WORKER], cwd=tree, env=env, text=True,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("trees", nargs=2, type=Path)
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--calls", type=int, default=200)
    args = ap.parse_args()
    load_before = [round(x, 2) for x in os.getloadavg()]
    names = [str(t) for t in args.trees]
    workers = [_worker(t.resolve()) for t in args.trees]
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
