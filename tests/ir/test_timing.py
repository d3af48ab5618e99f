import math

import numpy as np
import pytest

from ir.timing import deadline_seconds, interleaved_rounds, load_average, machine, sample_stats, time_calls


def test_deadline_seconds_takes_positive_finite_reals_or_none() -> None:
    assert deadline_seconds(None) is None
    assert deadline_seconds(2) == 2.0 and deadline_seconds(np.float32(0.5)) == 0.5
    for bad in (0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="deadline_s"):
            deadline_seconds(bad)
    for bad in (True, np.bool_(True), "1", [1.0]):
        with pytest.raises(TypeError, match="deadline_s"):
            deadline_seconds(bad)


def test_sample_stats_orders_and_counts() -> None:
    st = sample_stats([5.0, 1.0, 3.0, 100.0], unit="us")
    assert st["n"] == 4 and st["max_us"] == 100.0 and st["median_us"] == 4.0
    assert st["p99_us"] == 100.0


def test_sample_stats_empty_is_none() -> None:
    assert sample_stats([], unit="ms") == {"median_ms": None, "p99_ms": None, "max_ms": None, "n": 0}


def test_time_calls_runs_warmup_and_calls() -> None:
    seen: list[int] = []
    xs = time_calls(seen.append, calls=5, warmup=2)
    assert len(xs) == 5 and seen == [0, 1, 0, 1, 2, 3, 4] and all(x >= 0 for x in xs)


def test_interleaved_rounds_splits_calls() -> None:
    out = interleaved_rounds({"a": lambda i: None, "b": lambda i: None}, {"a": 10, "b": 4}, rounds=2)
    assert len(out["a"]) == 10 and len(out["b"]) == 4


def test_machine_and_load() -> None:
    m = machine(osqp="1.0")
    assert m["osqp"] == "1.0" and m["cores"] >= 1 and m["cpu"]
    la = load_average()
    assert la is None or len(la) == 3
