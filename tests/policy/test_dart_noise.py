"""Structured DART noise (policy.dart_noise): bursts of a held offset on the executed motion,
labels still the expert's clean actions; demo files from parallel recordings merged."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from policy.dart_noise import DriftNoise, NoiseProcess, noise_from_attrs
from policy.demonstrations import dart_action, merge_demo_files, record_with_expert
from policy.envs_adapter import register_env
from tests.policy.toy_reach import ToyReachEnv, ToyReachExpert, expert_action


def test_white_only_process_draws_what_dart_action_draws() -> None:
    clean = np.array([0.5, -0.2, 0.0, 0.0, 0.1, 0.0, 1.0])
    proc = NoiseProcess(DriftNoise(sigma=0.1), np.random.default_rng(3))
    rng = np.random.default_rng(3)
    for _ in range(20):
        assert np.array_equal(proc.step(clean), dart_action(clean, 0.1, rng))
    assert proc.burst_steps == 0
    assert np.array_equal(NoiseProcess(DriftNoise(), np.random.default_rng(0)).step(clean), clean)


def test_bursts_hold_one_offset_for_their_length_and_leave_the_gripper() -> None:
    noise = DriftNoise(sigma=0.0, pos_sigma=0.2, rot_sigma=0.3, burst_p=0.1, burst_min=4, burst_max=6)
    proc = NoiseProcess(noise, np.random.default_rng(1))
    clean = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0])
    offsets = [proc.step(clean) for _ in range(2000)]
    x = np.stack(offsets)
    assert np.all(x[:, 6] == -1.0) and np.abs(x[:, :6]).max() <= 1.0
    on = np.any(x[:, :6] != 0.0, axis=1)
    runs, n = [], 0
    for i, v in enumerate(on):
        if v:
            n += 1
            if i + 1 < len(on) and not np.array_equal(x[i + 1, :6], x[i, :6]):
                runs.append(n)
                n = 0
        elif n:
            runs.append(n)
            n = 0
    assert runs and min(runs) >= 4 and max(runs) <= 12  # two bursts may abut: <= 2 * 6
    frac = on.mean()  # about p L / (1 + p L) = 0.5 / 1.5 with L = 5
    assert 0.2 < frac < 0.45 and proc.burst_steps == int(on.sum())
    # rotation offsets larger than the position ones (stds 0.3 vs 0.2)
    assert np.std(x[on, 3:6]) > np.std(x[on, :3])


def test_bad_noise_parameters_are_refused() -> None:
    for bad in ({"sigma": -0.1}, {"rot_sigma": 2.0}, {"pos_sigma": float("nan")}, {"burst_p": 1.5},
                {"burst_min": 0}, {"burst_min": 8, "burst_max": 4}, {"sigma": True}):
        with pytest.raises(ValueError):
            DriftNoise(**bad)  # type: ignore[arg-type]  # deliberately bad input
    n = DriftNoise(0.05, 0.3, 0.3, 0.03)
    assert noise_from_attrs(n.to_attrs()) == n
    assert noise_from_attrs({"dart_sigma": 0.05}) == DriftNoise(sigma=0.05)


def _record(tmp_path: Path, seed: int, noise: DriftNoise, n: int = 6) -> Path:
    register_env("ToyReach", ToyReachEnv, ToyReachExpert)
    out = tmp_path / f"reach_s{seed}.hdf5"
    record_with_expert("ToyReach", n, out, seed=seed, progress=False, noise=noise)
    return out


def test_burst_demos_keep_clean_labels_and_record_the_noise(tmp_path: Path) -> None:
    noise = DriftNoise(0.05, 0.4, 0.4, 0.2)
    out = _record(tmp_path, 0, noise)
    with h5py.File(out, "r") as f:
        assert noise_from_attrs(dict(f["data"].attrs)) == noise
        moved = 0
        for name in f["data"]:
            g = f["data"][name]
            obs = {k: np.asarray(g["obs"][k]) for k in g["obs"]}
            labels, executed = np.asarray(g["actions"]), np.asarray(g["executed_actions"])
            for t in range(len(labels)):
                assert np.allclose(labels[t], expert_action({k: v[t] for k, v in obs.items()}), atol=1e-6)
            moved += int(np.abs(executed[:, :6] - labels[:, :6]).max() > 0.2)
        assert moved >= 1


def test_merge_concatenates_seeds_and_refuses_mismatches(tmp_path: Path) -> None:
    noise = DriftNoise(0.05, 0.3, 0.3, 0.1)
    a, b = _record(tmp_path, 0, noise), _record(tmp_path, 1, noise, n=4)
    r = merge_demo_files([a, b], tmp_path / "both.hdf5")
    assert r["demos"] == 10
    with h5py.File(tmp_path / "both.hdf5", "r") as f, h5py.File(b, "r") as fb:
        assert sorted(f["data"].keys(), key=lambda s: int(s.split("_")[1])) == [f"demo_{i}" for i in range(10)]
        assert np.array_equal(np.asarray(f["data/demo_6/actions"]), np.asarray(fb["data/demo_0/actions"]))
        assert noise_from_attrs(dict(f["data"].attrs)) == noise
    with pytest.raises(ValueError, match="seed"):
        merge_demo_files([a, a], tmp_path / "twice.hdf5")
    other = _record(tmp_path / "o", 2, DriftNoise(0.05))
    with pytest.raises(ValueError, match="differ"):
        merge_demo_files([a, other], tmp_path / "mixed.hdf5")
    assert not (tmp_path / "mixed.hdf5").exists() and not (tmp_path / "twice.hdf5").exists()



def test_a_wall_clock_budget_stops_recording_and_says_so(tmp_path: Path) -> None:
    register_env("ToyReach", ToyReachEnv, ToyReachExpert)
    with pytest.raises(ValueError, match="max_wall_s"):
        record_with_expert("ToyReach", 5, tmp_path / "none.hdf5", progress=False, max_wall_s=0.0)
    assert not (tmp_path / "none.hdf5").exists()
    r = record_with_expert("ToyReach", 5, tmp_path / "all.hdf5", progress=False, max_wall_s=1e6)
    assert r["demos"] == r["requested"] == 5 and r["stopped_on_time"] is False
