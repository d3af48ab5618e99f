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
import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any, Protocol

import numpy as np

from ir.timing import load_average, sample_stats
from ir.timing import machine as ir_machine
from qp_filter.baselines import (
    ClampFilter,
    NaiveQPFilter,
    daqp_reference,
    osqp_baseline,
)
from qp_filter.filter import CBFQPFilter
from qp_filter.invariance import MODES, InvarianceEval, sample_attack
from qp_filter.model import PandaModel
from qp_filter.result import BRAKE, FilterResult
from qp_filter.scene import Scene, random_obstacles

State = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(q, dq, u_ref) of one replayed step."""


class _Filter(Protocol):
    def filter(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> FilterResult: ...


def record_states(episodes: int = 5, steps: int = 300, seed: int = 1) -> list[State]:
    """(q, dq, u_ref) along adversarial episodes run with the filter on (1 kHz steps)."""
    ev = InvarianceEval(steps=steps, seed=seed)
    filt = ev.filters[True]
    out: list[State] = []
    for i in range(episodes):
        q0 = ev.sample_start(filt)
        atk = sample_attack(MODES[i % len(MODES)], ev.model, ev.scene, ev.rng)
        ev.sim.reset(q0)
        for _ in range(steps):
            tau = atk.torque(ev.sim, ev.ee, ev.model.tau_max)
            out.append((ev.sim.q, ev.sim.dq, tau))
            ev.sim.step(filt.filter(ev.sim.q, ev.sim.dq, tau).u)
    return out


def _stats(ts: Sequence[float] | np.ndarray) -> dict[str, float | int | None]:
    """median / p99 / max (us, one decimal) and n of durations in seconds."""
    return sample_stats([float(t) * 1e6 for t in ts], unit="us", digits=1)


def time_filter(f: _Filter, states: Sequence[State], skip_warmup: int = 20) -> tuple[dict, dict]:
    """(overall wall stats + CPU median/p99/max, {status counts, mean active rows, per-path stats})."""
    wall, cpu, active = [], [], []
    status: dict[str, int] = {}
    by_path: dict[str, list[float]] = {}
    pc, tt = time.perf_counter_ns, time.thread_time_ns
    for i, (q, dq, u) in enumerate(states):
        c0, t0 = tt(), pc()
        r = f.filter(q, dq, u)
        dt, dc = (pc() - t0) * 1e-9, (tt() - c0) * 1e-9
        if i >= skip_warmup:
            wall.append(dt)
            cpu.append(dc)
            status[str(r.status)] = status.get(str(r.status), 0) + 1
            active.append(len(r.active))
            by_path.setdefault(r.path or str(r.status), []).append(dt)
    s: dict = _stats(wall)
    c = _stats(cpu)
    s.update(cpu_median_us=c["median_us"], cpu_p99_us=c["p99_us"], cpu_max_us=c["max_us"])
    info = {"status": status, "mean_active": round(float(np.mean(active)), 2) if active else None,
            "paths": {k: _stats(v) for k, v in sorted(by_path.items())}}
    return s, info


def full_filter(obstacles: int = 0, seed: int = 0, **kw: Any) -> tuple[CBFQPFilter, int]:
    """The Panda filter with every barrier (holding an open container) and `obstacles` extra
    random obstacles on top of the scene's; returns it with its number of clearance rows."""
    scene = Scene(speed_limit_m_s=0.25, tilt_rate_limit_deg_s=90.0)
    if obstacles:
        scene = replace(scene, obstacles=scene.obstacles + random_obstacles(obstacles, np.random.default_rng(seed)))
    pm = PandaModel.load()
    f = CBFQPFilter(pm, scene.barriers(pm), **{"skip_if_safe": False, **kw})
    clear = sum(b.size for b in f.barriers if b.name == "collision")
    return f, clear


def nominal_states(f: CBFQPFilter, states: Sequence[State]) -> list[State]:
    """The states with u_ref = bias(q, dq): the torque that holds the arm's acceleration at 0."""
    return [(q, dq, f.model.dynamics(q, dq)[1]) for q, dq, _ in states]


def accuracy(f: CBFQPFilter, others: dict[str, _Filter], states: Sequence[State],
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
            answers[k] = o.filter(q, dq, u)
        if i % every:
            continue
        A, lb, _, _ = f.rows(q, dq)
        ref = daqp_reference(A, lb, u, f.torque.lower, f.torque.upper)
        if ref is None:
            continue
        checked += 1
        for k, r in answers.items():
            w = worst[k]
            if r.status == BRAKE:
                w["brakes_on_feasible"] += 1
                continue
            x = r.u
            viol = float(max(0.0, -(A @ x - lb).min()))
            w["max_abs_diff_nm"] = max(w["max_abs_diff_nm"], float(np.abs(x - ref).max()))
            w["max_row_violation_nm"] = max(w["max_row_violation_nm"], viol)
            w["steps_violating_1e-5"] += viol > 1e-5
    return {"checked_states": checked, **worst}


def machine() -> dict:
    """The machine, in the bench's keys (cpu, cpu_count, python, numpy, osqp, system)."""
    import osqp  # lazy: importing osqp costs ~0.5 s (its code generator pulls in jinja2)

    m = ir_machine(numpy=np.__version__, osqp=getattr(osqp, "__version__", "?"))
    return {"cpu": m["cpu"], "cpu_count": m["cores"], "python": m["python"], "numpy": m["numpy"],
            "osqp": m["osqp"], "system": m["platform"]}


def scaling_runs(states: Sequence[State], scaling: Sequence[int]) -> list[dict]:
    """The filter at more clearance rows (random obstacles against the 8 robot spheres), each
    with its forced OSQP tail (and, where the rows are screened, the same tail on all rows)."""
    scale = []
    base_spheres = 8
    for target in scaling:
        n_obst = max(1, math.ceil(target / base_spheres) - 2)  # the scene already has 2 obstacles
        f, clear = full_filter(obstacles=n_obst)
        sub = states[: min(len(states), 800)]
        s, info = time_filter(f, sub)
        tail, tinfo = time_filter(full_filter(obstacles=n_obst, warm_active_set=False)[0], sub[:300])
        entry = {"clearance_rows": clear, "total_rows": f.m, **s, **info,
                 "tail_forced_osqp": {**tail, "paths": tinfo["paths"], "status": tinfo["status"]}}
        if f.qp_screen is not None:  # the same tail without screening: OSQP on all rows
            full_osqp = full_filter(obstacles=n_obst, warm_active_set=False, screen_rows=1, screen_capacity=f.m)[0]
            tail, tinfo = time_filter(full_osqp, sub[:300])
            entry["tail_full_osqp"] = {**tail, "paths": tinfo["paths"], "status": tinfo["status"]}
        scale.append(entry)
    return scale


def run_bench(episodes: int = 5, steps: int = 300, scaling: tuple[int, ...] = (10, 50, 100, 400),
              naive: bool = True, ref_every: int = 5) -> dict:
    load0 = load_average()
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
    others: dict[str, _Filter] = {"osqp_1e-6": osqp_baseline(full_filter()[0])}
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
    out["scaling"] = scaling_runs(states, scaling)
    load1 = load_average()
    if load0 is not None and load1 is not None:  # start, end
        out["load_avg_1min"], out["load_avg_5min"] = [load0[0], load1[0]], [load0[1], load1[1]]
    else:  # the OS reports no load average
        out["load_avg_1min"] = out["load_avg_5min"] = None
    out["cpu_count"] = out["machine"]["cpu_count"]
    return out
