"""Run many independent episodes: serially, in local processes, or on a Ray cluster.

A job is a JSON-able dict; `fn(job) -> dict` must be an importable module-level function
(it is pickled by reference into the workers). Results come back in job order. Progress is
a tqdm bar over completed jobs. A job that raises yields {"job": job, "error": "..."} rather
than killing the sweep.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Callable, Sequence

from tqdm import tqdm

Job = dict[str, Any]
BACKENDS = ("serial", "process", "ray")


def _safe(fn: Callable[[Job], dict[str, Any]], job: Job) -> dict[str, Any]:
    try:
        return fn(job)
    except Exception as e:  # reported per job, the sweep goes on
        return {"job": job, "error": f"{type(e).__name__}: {e}"}


def default_workers() -> int:
    return max(1, min(4, (os.cpu_count() or 1)))


def run_sweep(jobs: Sequence[Job], fn: Callable[[Job], dict[str, Any]], backend: str = "process",
              workers: int | None = None, progress: bool = True, desc: str = "episodes",
              ray_address: str | None = None) -> list[dict[str, Any]]:
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; one of {', '.join(BACKENDS)}")
    bar = None
    if progress:
        bar = tqdm(total=len(jobs), desc=desc, unit="ep", dynamic_ncols=True)
    try:
        if backend == "serial" or (backend == "process" and (workers or default_workers()) == 1):
            out = []
            for j in jobs:
                out.append(_safe(fn, j))
                if bar is not None:
                    bar.update(1)
            return out
        if backend == "process":
            return _run_processes(jobs, fn, workers or default_workers(), bar)
        return _run_ray(jobs, fn, ray_address, bar)
    finally:
        if bar is not None:
            bar.close()


def _run_processes(jobs: Sequence[Job], fn: Callable[[Job], dict[str, Any]], workers: int, bar: Any
                   ) -> list[dict[str, Any]]:
    results: list[dict[str, Any] | None] = [None] * len(jobs)
    ctx = mp.get_context("spawn")  # torch and MuJoCo are not fork-safe once initialised
    with ProcessPoolExecutor(max_workers=min(workers, len(jobs) or 1), mp_context=ctx) as ex:
        pending = {ex.submit(_safe, fn, j): i for i, j in enumerate(jobs)}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                i = pending.pop(f)
                try:
                    results[i] = f.result()
                except Exception as e:  # a worker died
                    results[i] = {"job": jobs[i], "error": f"worker failed: {type(e).__name__}: {e}"}
                if bar is not None:
                    bar.update(1)
    return [r if r is not None else {"job": jobs[i], "error": "no result"} for i, r in enumerate(results)]


def _run_ray(jobs: Sequence[Job], fn: Callable[[Job], dict[str, Any]], address: str | None, bar: Any
             ) -> list[dict[str, Any]]:
    try:
        import ray
    except ImportError:
        raise ValueError("the ray backend needs the optional extra: pip install 'labguard[ray]'") from None
    started = False
    if not ray.is_initialized():
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
        started = True
    try:
        remote = ray.remote(_safe)
        refs = [remote.remote(fn, j) for j in jobs]
        index = {r: i for i, r in enumerate(refs)}
        results: list[dict[str, Any] | None] = [None] * len(jobs)
        waiting = list(refs)
        while waiting:
            done, waiting = ray.wait(waiting, num_returns=1)
            for r in done:
                try:
                    results[index[r]] = ray.get(r)
                except Exception as e:
                    results[index[r]] = {"job": jobs[index[r]], "error": f"ray task failed: {e}"}
                if bar is not None:
                    bar.update(1)
        return [r if r is not None else {"job": jobs[i], "error": "no result"} for i, r in enumerate(results)]
    finally:
        if started and address is None:
            ray.shutdown()
