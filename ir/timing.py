"""Shared pieces of every timing harness (`labguard bench ...`): the machine, its load, sample statistics.

One place so that the shield, QP, SMT and environment harnesses report the same fields the same way.
Timings are never asserted in tests; these helpers only measure and describe.
"""
from __future__ import annotations

import math
import numbers
import os
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["deadline_seconds", "machine", "load_average", "sample_stats", "time_calls", "interleaved_rounds"]


def deadline_seconds(deadline_s: object) -> float | None:
    """A per-call budget (s) checked: a positive, finite real number (not a bool), or None."""
    if deadline_s is None:
        return None
    if isinstance(deadline_s, bool) or not isinstance(deadline_s, numbers.Real):
        raise TypeError(f"deadline_s must be a number of seconds or None, got {type(deadline_s).__name__} "
                        f"{deadline_s!r}")
    x = float(deadline_s)
    if not (x > 0 and math.isfinite(x)):
        raise ValueError(f"deadline_s must be a positive, finite number of seconds, got {deadline_s!r}")
    return x


def _cpu_model() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return cpu


def machine(**versions: str) -> dict[str, Any]:
    """The machine a figure was taken on: CPU model, cores, platform, Python, plus any `versions` given."""
    out: dict[str, Any] = {"cpu": _cpu_model(), "cores": os.cpu_count(), "platform": platform.platform(),
                           "python": platform.python_version()}
    out.update(versions)
    return out


def load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages (None where the OS has none)."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def _percentile(sorted_xs: Sequence[float], q: float) -> float:
    """Nearest-rank percentile of already sorted samples, q in [0, 1]."""
    i = min(len(sorted_xs) - 1, max(0, int(round(q * (len(sorted_xs) - 1)))))
    return float(sorted_xs[i])


def sample_stats(xs: Sequence[float], unit: str = "us", digits: int = 2) -> dict[str, float | int | None]:
    """Median, p99, max and count of samples already in `unit` (keys `median_<unit>`, ...)."""
    if not xs:
        return {f"median_{unit}": None, f"p99_{unit}": None, f"max_{unit}": None, "n": 0}
    s = sorted(float(x) for x in xs)
    return {f"median_{unit}": round(statistics.median(s), digits), f"p99_{unit}": round(_percentile(s, 0.99), digits),
            f"max_{unit}": round(s[-1], digits), "n": len(s)}


def time_calls(fn: Callable[[int], Any], calls: int, warmup: int = 0) -> list[float]:
    """Per-call wall latencies in microseconds of fn(i) for i in range(calls), after `warmup` untimed calls."""
    clock = time.perf_counter_ns
    for i in range(warmup):
        fn(i)
    out: list[float] = []
    for i in range(calls):
        t = clock()
        fn(i)
        out.append((clock() - t) / 1000.0)
    return out


def interleaved_rounds(fns: dict[str, Callable[[int], Any]], calls: dict[str, int],
                       rounds: int) -> dict[str, list[float]]:
    """Per-call latencies (us) of each fn, its calls spread over interleaved rounds.

    Interleaving puts every path under the same drift of load and clock, so ratios between paths
    taken in one run are comparable even when absolute times are not.
    """
    out: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            out[k].extend(time_calls(fn, max(1, calls[k] // rounds)))
    return out
