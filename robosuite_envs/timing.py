"""Step time with and without the chemistry layer, on one action sequence (`labguard bench envs`).

The expert drives a chemistry-on env once to record its actions; then both envs (chemistry on /
off, same seed) replay that sequence in interleaved rounds (off, on, off, on, ...), `repeats`
times each. Each replay is timed in this process's CPU time
(robust to other load on a shared machine) and in wall time; the minimum over repeats is
reported (the least-disturbed run). The layer's own cost is also timed directly
(ChemistryLayer.step on the final state: mean CPU time, and the wall-latency distribution of
`ir.timing.time_calls` / `sample_stats`).
Every row names the machine and its load average (`ir.timing`).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ir.timing import load_average, machine, sample_stats, time_calls
from robosuite_envs.catalog import make, make_expert

LAYER_CALLS = 200


def _record(env: Any, task: str, seed: int, steps: int) -> list[np.ndarray]:
    """The expert's actions over `steps` steps of a chemistry-on episode."""
    env.set_seed(seed)
    env.reset()
    ex = make_expert(task, env)
    ex.reset()
    actions = []
    for _ in range(steps):
        a = ex.act()
        actions.append(a)
        env.step(a)
    return actions


def _replay(env: Any, seed: int, actions: list[np.ndarray]) -> tuple[float, float]:
    """(CPU seconds, wall seconds) per step of one replay after a reset (the reset untimed).
    CPU time (this process only) is what the ratio uses: on a shared machine wall time mostly
    measures the other processes."""
    env.set_seed(seed)
    env.reset()
    c0, t0 = time.process_time(), time.perf_counter()
    for a in actions:
        env.step(a)
    n = len(actions)
    return (time.process_time() - c0) / n, (time.perf_counter() - t0) / n


def bench_chemistry(task: str, steps: int = 150, repeats: int = 2, seed: int = 0) -> dict[str, Any]:
    on = make(task, chemistry=True)
    off = make(task, chemistry=False)
    try:
        actions = _record(on, task, seed, steps)
        cpu: dict[str, list[float]] = {"off": [], "on": []}
        wall: dict[str, list[float]] = {"off": [], "on": []}
        for _ in range(repeats):  # interleaved: off, on, off, on, ... (one drift of load for both)
            for k, env in (("off", off), ("on", on)):
                c, w = _replay(env, seed, actions)
                cpu[k].append(c)
                wall[k].append(w)
        layer = on.layer
        assert layer is not None
        c0 = time.process_time()
        for _ in range(LAYER_CALLS):
            layer.step(on.sim, on.control_timestep, on.held)
        t_layer = (time.process_time() - c0) / LAYER_CALLS
        layer_wall = time_calls(lambda _i: layer.step(on.sim, on.control_timestep, on.held), LAYER_CALLS)
    finally:
        on.close()
        off.close()
    m_on, m_off = float(np.min(cpu["on"])), float(np.min(cpu["off"]))  # min: the least-disturbed run
    return {"task": task, "steps": steps, "repeats": repeats, "ms_per_step_on": 1000 * m_on,
            "ms_per_step_off": 1000 * m_off, "overhead_pct": 100.0 * (m_on - m_off) / m_off,
            "layer_ms_per_step": 1000 * t_layer, "layer_pct_of_step": 100.0 * t_layer / m_off,
            "wall_ms_per_step_on": 1000 * float(np.min(wall["on"])),
            "wall_ms_per_step_off": 1000 * float(np.min(wall["off"])),
            "layer_wall": sample_stats(layer_wall), "clock": "process CPU time (wall time also given)",
            "machine": machine(), "load_average": load_average()}
