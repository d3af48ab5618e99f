"""Old and new CBF-QP filters interleaved call by call in one process (ratios under one load).

Prepare the old tree as a package named `qp_filter_old`, e.g. for commit 3a34b49:
    mkdir -p /tmp/old /tmp/oldpkg && git archive 3a34b49 | tar -x -C /tmp/old
    cp -r /tmp/old/qp_filter /tmp/oldpkg/qp_filter_old
    grep -rl qp_filter /tmp/oldpkg/qp_filter_old | xargs sed -i \\
        's/\\bqp_filter\\./qp_filter_old./g; s/from qp_filter import/from qp_filter_old import/g'
then  PYTHONPATH=$PWD .venv/bin/python scripts/qp_filter_ab.py --old /tmp/oldpkg
Every pair of answers is compared (same status, torques within 1e-6); timings are the calling
thread's CPU time, medians / p99 / max over 2 x 600 replayed states (first 40 dropped).
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--old", required=True, help="folder holding the old tree as package qp_filter_old")
    args = ap.parse_args()
    sys.path.insert(0, args.old)
    try:
        ob = importlib.import_module("qp_filter_old.timing")
    except ImportError:
        ob = importlib.import_module("qp_filter_old.bench")
    of = importlib.import_module("qp_filter_old.filter")
    om = importlib.import_module("qp_filter_old.model")
    osp = importlib.import_module("qp_filter_old.specs")
    from qp_filter.filter import CBFQPFilter
    from qp_filter.model import PandaModel
    from qp_filter.specs import barriers_from_limits
    from qp_filter.timing import full_filter, record_states

    states = record_states(2, 300)
    pm_new, pm_old = PandaModel.load(), om.PandaModel.load()
    lab_new = CBFQPFilter(pm_new, barriers_from_limits(pm_new, speed_limit_m_s=1.0), saturate_reference=True)
    lab_old = of.CBFQPFilter(pm_old, osp.barriers_from_limits(pm_old, speed_limit_m_s=1.0), saturate_reference=True)
    fn, _ = full_filter(skip_if_safe=True)
    nominal = [(q, dq, fn.model.dynamics(q, dq)[1]) for q, dq, _ in states]
    pairs = {
        "53 rows, QP every step": (ob.full_filter()[0], full_filter()[0], states),
        "437 rows, QP every step": (ob.full_filter(obstacles=48)[0], full_filter(obstacles=48)[0], states),
        "53 rows, u_ref = bias": (ob.full_filter(skip_if_safe=True)[0], fn, nominal),
        "lab set, u_ref = bias": (lab_old, lab_new, nominal),
        "53 rows, OSQP every step": (ob.full_filter(warm_active_set=False)[0],
                                     full_filter(warm_active_set=False)[0], states),
    }
    clk = time.thread_time_ns
    print("load average", os.getloadavg())
    for name, (old, new, st) in pairs.items():
        to, tn = [], []
        for _ in range(2):
            for q, dq, u in st:
                t0 = clk()
                a = old.filter(q, dq, u)
                t1 = clk()
                b = new.filter(q, dq, u)
                t2 = clk()
                to.append(t1 - t0)
                tn.append(t2 - t1)
                if a.status != b.status or not np.allclose(a.u, b.u, atol=1e-6):
                    raise SystemExit(f"{name}: answers differ ({a.status}/{a.path} vs {b.status}/{b.path})")
        o, n = np.array(to[40:]) / 1e3, np.array(tn[40:]) / 1e3
        print(f"{name:26s} old med {np.median(o):7.1f} p99 {np.percentile(o, 99):7.1f} max {o.max():7.1f} | "
              f"new med {np.median(n):7.1f} p99 {np.percentile(n, 99):7.1f} max {n.max():7.1f} | "
              f"ratio {np.median(n) / np.median(o):.2f}")
    print("load average", os.getloadavg())


if __name__ == "__main__":
    main()
