"""Per-step timing of the CBF-QP filter beside honest baselines, by verdict path.

States come from adversarial episodes (`invariance.Attack`) run with the filter on, so
barriers are active along the replayed trajectory. Every filter replays the same sequence
of (q, dq, u_ref), in order. Reported, each with wall-clock p50 / p99 / max and the CPU time
of the calling thread (`time.thread_time_ns`, which a descheduled step does not inflate):

- `cbf_qp_osqp`: the filter with the QP solved at every step (`skip_if_safe=False`), split by
  the path that answered (warm active set, cold-start active set, screened OSQP, full OSQP);
- `nominal`: the same states with a nominal command u_ref = bias(q, dq) (hold still), the
  pass test on: how often the cheap certified test answers and what each path costs;
- `tail_forced_osqp`: the active-set warm start switched off, so every step takes the OSQP
  tail (screened when the rows are many, full otherwise);
- `osqp_1e-6`: the honest baseline, OSQP at eps 1e-6 with polish, set up once and
  warm-started, no pass test, no active set, no screening;
- `reference_daqp`: the accuracy check only: on every `ref_every`-th state DAQP's optimum
  against ours and the baseline (largest torque difference, largest row violation);
- `clamp` (the seed paper's filter) and, with `naive`, qpsolvers + OSQP at its defaults
  rebuilt each step (the tolerance pitfall: it violates rows);
- `scaling`: the same at more clearance rows, each with its forced OSQP tail (and, where
  the rows are screened, the same tail on all rows); plus the machine and its load average.
"""

from __future__ import annotations

import math
import os
import platform
import time
from dataclasses import replace

import numpy as np

from qp_filter.baselines import ClampFilter, NaiveQPFilter, daqp_reference, osqp_baseline
from qp_filter.filter import CBFQPFilter
from qp_filter.invariance import MODES, InvarianceEval, sample_attack
from qp_filter.model import PandaModel
from qp_filter.scene import Scene, random_obstacles


def record_states(episodes: int = 5, steps: int = 300, seed: int = 1) -> list[tuple[np.ndarray, ...]]:
    ev = InvarianceEval(steps=steps, seed=seed)
    filt = ev.filters[True]
    out = []
    for i in range(episodes):
        q0 = ev.sample_start(filt)
        atk = sample_attack(MODES[i % len(MODES)], ev.model, ev.scene, ev.rng)
        ev.sim.reset(q0)
        for _ in range(steps):
            tau = atk.torque(ev.sim, ev.ee, ev.model.tau_max)
            out.append((ev.sim.q, ev.sim.dq, tau))
            ev.sim.step(filt.filter(ev.sim.q, ev.sim.dq, tau).u)
    return out


def _stats(ts: list[float] | np.ndarray) -> dict:
    a = np.asarray(ts, float) * 1e6
    if a.size == 0:
        return {"median_us": None, "p99_us": None, "max_us": None, "n": 0}
    return {"median_us": round(float(np.median(a)), 1), "p99_us": round(float(np.percentile(a, 99)), 1),
            "max_us": round(float(a.max()), 1), "n": int(a.size)}


def time_filter(f: object, states: list[tuple[np.ndarray, ...]], skip_warmup: int = 20) -> tuple[dict, dict]:
    """(overall wall stats + CPU median/max, {status counts, mean active rows, per-path stats})."""
    wall, cpu, status, active, by_path = [], [], {}, [], {}
    pc, tt = time.perf_counter_ns, time.thread_time_ns
    for i, (q, dq, u) in enumerate(states):
        c0, t0 = tt(), pc()
        r = f.filter(q, dq, u)  # type: ignore[attr-defined]
        dt, dc = (pc() - t0) * 1e-9, (tt() - c0) * 1e-9
        if i >= skip_warmup:
            wall.append(dt)
            cpu.append(dc)
            status[r.status] = status.get(r.status, 0) + 1
            active.append(len(r.active))
            path = getattr(r, "path", "") or r.status
            by_path.setdefault(path, []).append(dt)
    s = _stats(wall)
    c = np.asarray(cpu) * 1e6
    s.update(cpu_median_us=round(float(np.median(c)), 1), cpu_p99_us=round(float(np.percentile(c, 99)), 1),
             cpu_max_us=round(float(c.max()), 1))
    info = {"status": status, "mean_active": round(float(np.mean(active)), 2),
            "paths": {k: _stats(v) for k, v in sorted(by_path.items())}}
    return s, info


def full_filter(obstacles: int = 0, seed: int = 0, **kw: object) -> tuple[CBFQPFilter, int]:
    """The Panda filter with every barrier (holding an open container) and `obstacles` extra
    random obstacles on top of the scene's; returns it with its number of clearance rows."""
    scene = Scene(speed_limit_m_s=0.25, tilt_rate_limit_deg_s=90.0)
    if obstacles:
        scene = replace(scene, obstacles=scene.obstacles + random_obstacles(obstacles, np.random.default_rng(seed)))
    pm = PandaModel.load()
    f = CBFQPFilter(pm, scene.barriers(pm), **{"skip_if_safe": False, **kw})  # type: ignore[arg-type]
    clear = sum(b.size for b in f.barriers if b.name == "collision")
    return f, clear


def nominal_states(f: CBFQPFilter, states: list[tuple[np.ndarray, ...]]) -> list[tuple[np.ndarray, ...]]:
    """The states with u_ref = bias(q, dq): the torque that holds the arm's acceleration at 0."""
    return [(q, dq, f.model.compute(q, dq).bias) for q, dq, _ in states]


def accuracy(f: CBFQPFilter, others: dict[str, object], states: list[tuple[np.ndarray, ...]],
             every: int = 5) -> dict:
    """DAQP's optimum against each filter's answer on every `every`-th state (answers taken
    in replay order, so warm starts are as in the timed runs). A brake is not an answer to
    the QP: brakes on states where DAQP found the optimum are counted apart
    (`brakes_on_feasible`), the differences are over the other answers."""
    worst = {k: {"max_abs_diff_nm": 0.0, "max_row_violation_nm": 0.0, "steps_violating_1e-5": 0,
                 "brakes_on_feasible": 0} for k in ["cbf_qp", *others]}
    checked = 0
    for i, (q, dq, u) in enumerate(states):
        answers = {"cbf_qp": f.filter(q, dq, u)}
        for k, o in others.items():
            answers[k] = o.filter(q, dq, u)  # type: ignore[attr-defined]
        if i % every:
            continue
        A, lb, _, _ = f.rows(q, dq)
        ref = daqp_reference(A, lb, u, f.torque.lower, f.torque.upper)
        if ref is None:
            continue
        checked += 1
        for k, r in answers.items():
            w = worst[k]
            if r.status == "brake":
                w["brakes_on_feasible"] += 1
                continue
            x = r.u
            viol = float(max(0.0, -(A @ x - lb).min()))
            w["max_abs_diff_nm"] = max(w["max_abs_diff_nm"], float(np.abs(x - ref).max()))
            w["max_row_violation_nm"] = max(w["max_row_violation_nm"], viol)
            w["steps_violating_1e-5"] += viol > 1e-5
    return {"checked_states": checked, **worst}


def machine() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    import osqp

    return {"cpu": cpu, "cpu_count": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "osqp": getattr(osqp, "__version__", "?"), "system": platform.platform()}


def run_bench(episodes: int = 5, steps: int = 300, scaling: tuple[int, ...] = (10, 50, 100, 400),
              naive: bool = True, ref_every: int = 5) -> dict:
    load0 = os.getloadavg()
    states = record_states(episodes, steps)
    ours, _ = full_filter()
    out: dict = {"machine": machine(), "states": len(states), "rows": ours.m,
                 "barriers": [b.name for b in ours.barriers]}
    s, info = time_filter(ours, states)
    out["cbf_qp_osqp"] = {**s, **info}
    parts: dict[str, list[float]] = {"terms": [], "build": [], "solve": []}
    for q, dq, u in states[:500]:
        r = ours.filter(q, dq, u)
        for k in parts:
            parts[k].append(r.timings.get(k, 0.0))
    out["cbf_qp_parts"] = {k: _stats(v) for k, v in parts.items()}
    nom_f, _ = full_filter(skip_if_safe=True)
    s, info = time_filter(nom_f, nominal_states(nom_f, states))
    out["nominal"] = {**s, **info}
    tail_f, _ = full_filter(warm_active_set=False)
    s, info = time_filter(tail_f, states)
    out["tail_forced_osqp"] = {**s, **info}
    base = osqp_baseline(full_filter()[0])
    s, info = time_filter(base, states)
    out["osqp_1e-6"] = {**s, **info}
    out["clamp"] = time_filter(ClampFilter(ours.model), states)[0]
    others: dict[str, object] = {"osqp_1e-6": osqp_baseline(full_filter()[0])}
    if naive:
        nv = NaiveQPFilter(full_filter()[0])
        sub = states[: min(len(states), 600)]
        ts, viol = [], []
        for q, dq, u in sub:
            t0 = time.perf_counter()
            nv.filter(q, dq, u)
            ts.append(time.perf_counter() - t0)
            viol.append(nv.last_violation)
        out["naive_qpsolvers"] = {**_stats(ts), "max_row_violation": float(max(viol)),
                                  "steps_violating_1e-5": int(sum(v > 1e-5 for v in viol))}
    out["reference_daqp"] = accuracy(full_filter()[0], others, states, ref_every)
    scale = []
    base_spheres = 8
    for target in scaling:
        k = max(1, math.ceil(target / base_spheres) - 2)  # the scene already has 2 obstacles
        f, clear = full_filter(obstacles=k)
        sub = states[: min(len(states), 800)]
        s, info = time_filter(f, sub)
        tail, tinfo = time_filter(full_filter(obstacles=k, warm_active_set=False)[0], sub[:300])
        entry = {"clearance_rows": clear, "total_rows": f.m, **s, **info,
                 "tail_forced_osqp": {**tail, "paths": tinfo["paths"], "status": tinfo["status"]}}
        if f.qp_screen is not None:  # the same tail without screening: OSQP on all rows
            full_osqp = full_filter(obstacles=k, warm_active_set=False, screen_rows=1, screen_capacity=f.m)[0]
            tail, tinfo = time_filter(full_osqp, sub[:300])
            entry["tail_full_osqp"] = {**tail, "paths": tinfo["paths"], "status": tinfo["status"]}
        scale.append(entry)
    out["scaling"] = scale
    load1 = os.getloadavg()
    out["load_avg_1min"] = [round(load0[0], 2), round(load1[0], 2)]  # start, end
    out["load_avg_5min"] = [round(load0[1], 2), round(load1[1], 2)]
    out["cpu_count"] = os.cpu_count()
    return out
