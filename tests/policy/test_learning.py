"""The learning pipeline: object-centric observation, normaliser floors/clipping, the gripper
latch, DART demos (labels clean), BC-MLP end to end, old checkpoints still loading."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest
import torch

from policy.act.data import Episode, Normalizer, synthetic_episodes
from policy.demonstrations import dart_action, record_with_expert
from policy.envs_adapter import register_env
from policy.gripper import GripperLatch, latch_from_meta
from policy.obs import CLIP, KEYS, OBJECT, ObsHistory, ObsSpec, featurize
from tests.policy.toy_reach import ToyReachEnv, ToyReachExpert, expert_action

CK_DIR = Path(__file__).resolve().parents[2] / "policy" / "checkpoints"


def _obs(beaker=(0.1, 0.0, 0.85), pad=(0.0, -0.1, 0.8), chem=(40.0, 22.0, 0.4, 0.0, 22.0, 0.0, 0.0)) -> dict:
    return {"robot0_eef_pos": np.array([0.0, 0.0, 1.0]), "robot0_eef_quat": np.array([1.0, 0.0, 0.0, 0.0]),
            "robot0_gripper_qpos": np.array([0.03, -0.03]), "robot0_joint_pos": np.zeros(7),
            "beaker_pos": np.array(beaker), "beaker_quat": np.array([0.0, 0.0, 0.0, 1.0]),
            "target_pad_pos": np.array(pad), "chem_state": np.array(chem), "grasped": np.array([1.0])}


def test_object_centric_spec_and_object_move_moves_its_features() -> None:
    spec = ObsSpec.object_centric(_obs())
    assert spec.kind == OBJECT and spec.objects == ("beaker",) and spec.fixtures == ("target_pad",)
    assert spec.n_containers == 1 and spec.extras == ()
    names, floors = spec.feature_names_and_floors()
    x0, x1 = spec.build(_obs()), spec.build(_obs(beaker=(0.11, 0.0, 0.85)))
    assert x0.shape == (len(names),) == floors.shape
    moved = {names[i] for i in np.flatnonzero(np.abs(x1 - x0) > 1e-12)}
    # the beaker's position, beaker - eef and pad - beaker move, by the 1 cm, nothing else
    assert moved == {"beaker.pos[0]", "beaker-eef[0]", "target_pad-beaker[0]"}
    d = (x1 - x0)[[names.index(n) for n in sorted(moved)]]
    assert np.allclose(np.abs(d), 0.01)
    # grasped flag and gripper opening are read; chemistry as fractions
    assert x0[names.index("grasped")] == 1.0 and x0[names.index("gripper_opening")] == pytest.approx(0.06)
    assert x0[names.index("container0.share")] == pytest.approx(1.0)
    x2 = spec.build(_obs(chem=(30.0, 22.0, 0.3, 0.0, 22.0, 0.0, 10.0)))  # 10 mL of 40 spilled
    assert x2[names.index("spilled_share")] == pytest.approx(0.25)


def test_spec_round_trip_and_bad_input() -> None:
    spec = ObsSpec.object_centric(_obs())
    assert ObsSpec.from_dict(json.loads(json.dumps(spec.to_dict()))) == spec
    assert ObsSpec.from_meta({"obs_spec": spec.to_dict()}) == spec
    legacy = ObsSpec.from_meta({"obs_keys": ["chem_state", "robot0_eef_pos"]})
    assert legacy.kind == KEYS and legacy.build(_obs()).shape == (10,)
    assert ObsSpec.from_meta({}) is None
    for bad in ({"kind": "pickle"}, {"kind": OBJECT, "objects": ["a b"]}, {"kind": OBJECT, "evil": 1},
                {"kind": OBJECT, "objects": ["a", "a"]}, {"kind": OBJECT, "n_containers": -1}):
        with pytest.raises(ValueError):
            ObsSpec.from_dict(bad)
    o = _obs()
    del o["beaker_quat"], o["target_pad_pos"]
    with pytest.raises(ValueError, match="lacks keys"):
        spec.build(o)
    with pytest.raises(ValueError):
        featurize(_obs(), None)
    o = _obs()
    o["beaker_pos"] = np.array([np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="non-finite"):
        spec.build(o)


def test_motion_features_match_between_training_rows_and_the_run_time_history() -> None:
    spec = ObsSpec.object_centric(_obs(), motion=True)
    assert spec.motion and ObsSpec.from_dict(json.loads(json.dumps(spec.to_dict()))) == spec
    assert "motion" not in ObsSpec.object_centric(_obs()).to_dict()  # earlier specs are written as before
    names, floors = spec.feature_names_and_floors()
    assert names[-6:] == ["eef_step[0]", "eef_step[1]", "eef_step[2]", "beaker.moved[0]", "beaker.moved[1]",
                          "beaker.moved[2]"]
    # one episode: the arm swings in y with the beaker in hand
    ys = [0.0, 0.01, 0.03, 0.02, -0.01]
    episode = []
    for y in ys:
        o = _obs(beaker=(0.1, y, 0.9))
        o["robot0_eef_pos"] = np.array([0.1, y, 1.0])
        episode.append(o)
    rows = spec.build_batch({k: np.stack([o[k] for o in episode]) for k in spec.required_keys()})
    hist = ObsHistory(spec)
    live = np.stack([featurize(o, spec, hist) for o in episode])
    assert np.allclose(rows, live)
    step_y, moved_y = names.index("eef_step[1]"), names.index("beaker.moved[1]")
    assert np.allclose(live[:, step_y], [0.0, 0.01, 0.02, -0.01, -0.03])  # the direction of the swing
    assert np.allclose(live[:, moved_y], ys)                             # where it is from its start
    hist.reset()  # a new episode starts from no motion
    assert np.allclose(featurize(episode[3], spec, hist)[-6:], 0.0)
    with pytest.raises(ValueError, match="ObsHistory"):
        featurize(episode[0], spec)
    with pytest.raises(ValueError, match="motion"):
        ObsSpec.from_dict({**spec.to_dict(), "motion": 1})


def test_normaliser_floors_and_clipping() -> None:
    spec = ObsSpec.object_centric(_obs())
    names, floors = spec.feature_names_and_floors()
    # demos in which the spilled share and the beaker's up axis never change
    rng = np.random.default_rng(0)
    eps = [Episode(np.stack([spec.build(_obs(beaker=(0.1 + rng.normal(0, 0.02), 0.0, 0.85))) for _ in range(20)]),
                   rng.normal(size=(20, 7))) for _ in range(3)]
    norm = Normalizer.fit(eps, obs_floor=floors, obs_clip=CLIP)
    i_sp, i_up = names.index("spilled_share"), names.index("beaker.up[0]")
    assert norm.obs_std[i_sp] == pytest.approx(0.02) and norm.obs_std[i_up] == pytest.approx(0.05)
    # a 1 mL spill of 40 (2.5 %) reads 1.25 units, not 100 sigma; a large one is clipped
    small = spec.build(_obs(chem=(39.0, 22.0, 0.39, 0.0, 22.0, 0.0, 1.0)))
    assert norm.norm_obs(small)[i_sp] == pytest.approx(1.25, rel=1e-5)
    big = spec.build(_obs(chem=(0.0, 22.0, 0.0, 0.0, 22.0, 0.0, 40.0)))
    assert norm.norm_obs(big)[i_sp] == pytest.approx(CLIP)
    assert np.abs(norm.norm_obs(big)).max() <= CLIP
    # round trip keeps the clip; the legacy normaliser (no clip) is unchanged
    back = Normalizer.from_dict(json.loads(json.dumps(norm.to_dict())))
    assert back.obs_clip == CLIP and np.allclose(back.norm_obs(big), norm.norm_obs(big))
    legacy = Normalizer.fit(eps)
    assert legacy.obs_clip is None and legacy.obs_std[i_sp] == pytest.approx(0.01)
    assert legacy.norm_obs(big)[i_sp] == pytest.approx(100.0, rel=1e-4)
    with pytest.raises(ValueError):
        Normalizer.fit(eps, obs_floor=0.0)


def test_gripper_latch_hysteresis() -> None:
    g = GripperLatch(threshold=0.5)
    assert [g(v) for v in (-0.005, 0.3, 0.6, 0.2, -0.4, -0.6, 0.0, float("nan"))] == \
        [-1.0, -1.0, 1.0, 1.0, 1.0, -1.0, -1.0, -1.0]
    g.state = 1.0
    assert g(float("nan")) == 1.0  # a NaN never toggles
    g.reset()
    assert g.state == -1.0
    a = g.apply(np.array([0.1, 0, 0, 0, 0, 0, 0.9]), 6)
    assert a[6] == 1.0 and a[0] == 0.1
    with pytest.raises(ValueError):
        GripperLatch(threshold=1.5)
    assert latch_from_meta({})[0] is None
    latch, dim = latch_from_meta({"action": {"gripper": "binary", "gripper_dim": 6, "hysteresis": 0.3}})
    assert dim == 6 and latch.threshold == 0.3


def test_dart_action_noises_motion_only() -> None:
    rng = np.random.default_rng(0)
    clean = np.array([0.5, -0.2, 0.0, 0.0, 0.1, 0.0, 1.0])
    x = dart_action(clean, 0.1, rng)
    assert not np.allclose(x[:6], clean[:6]) and x[6] == 1.0 and np.abs(x).max() <= 1.0
    assert np.array_equal(dart_action(clean, 0.0, rng), clean)


@pytest.fixture()
def toy_demos(tmp_path: Path) -> Path:
    register_env("ToyReach", ToyReachEnv, ToyReachExpert)
    out = tmp_path / "reach.hdf5"
    r = record_with_expert("ToyReach", 30, out, seed=0, progress=False, dart_sigma=0.3)
    assert r["demos"] == 30 and r["dart_sigma"] == 0.3
    return out


def test_dart_demos_keep_the_experts_clean_labels(toy_demos: Path) -> None:
    with h5py.File(toy_demos, "r") as f:
        assert f["data"].attrs["dart_sigma"] == 0.3
        spec = ObsSpec.from_dict(json.loads(f["data"].attrs["obs_spec"]))
        assert spec.objects == ("cube",)
        differs = 0
        for name in f["data"]:
            g = f["data"][name]
            obs = {k: np.asarray(g["obs"][k]) for k in g["obs"]}
            labels, executed = np.asarray(g["actions"]), np.asarray(g["executed_actions"])
            for t in range(len(labels)):
                o = {k: v[t] for k, v in obs.items()}
                # the label is the expert's action at the recorded (perturbed) state
                assert np.allclose(labels[t], expert_action(o), atol=1e-6)
            differs += int(np.abs(executed[:, :6] - labels[:, :6]).max() > 1e-3)
            assert np.array_equal(executed[:, 6], labels[:, 6])
            assert int(g.attrs["seed"]) >= 100_000  # disjoint from the evaluation seeds
        assert differs == len(f["data"])


def test_bc_mlp_trains_on_toy_demos_and_solves_the_task(toy_demos: Path, tmp_path: Path) -> None:
    from policy.bc.checkpoint import load_checkpoint
    from policy.learn_eval import evaluate
    from policy.training import TrainRequest, run_training

    r = run_training(TrainRequest(task="ToyReach", algo="bc", demos=toy_demos, steps=1500, lr=1e-3,
                                  batch_size=64, out=tmp_path / "bc", progress=False))
    hist = json.loads(Path(r["history"]).read_text())
    assert Path(r["plot"]).is_file() and hist["summary"]["algo"] == "bc"
    first, last = hist["history"][0], hist["history"][-1]
    assert last["l2"] < 0.2 * first["l2"] and last["val_l1"] < first["val_l1"]
    assert r["dart_sigma"] == 0.3 and r["val_episodes"] == 3 and r["epochs"] > 0
    loaded = load_checkpoint(r["checkpoint"])
    assert loaded.meta["obs_spec"]["kind"] == OBJECT and loaded.normalizer.obs_clip == CLIP
    assert loaded.meta["action"]["gripper"] == "binary"
    res = evaluate("ToyReach", [r["checkpoint"]], seeds=[0, 1], episodes=5)["results"][r["checkpoint"]]
    assert res["sr_mean"] >= 80.0, res["sr_per_seed"]


def test_bc_checkpoint_rejects_mismatched_weights(tmp_path: Path) -> None:
    from policy.bc.checkpoint import load_checkpoint, save_checkpoint
    from policy.bc.model import BCConfig, BCMLP
    from policy.bc.train import train_bc

    eps = synthetic_episodes(4, length=10)
    res = train_bc(eps, BCConfig(state_dim=6, action_dim=3, hidden=(8,), steps=5), out=tmp_path / "b.pt")
    assert load_checkpoint(tmp_path / "b.pt").cfg.hidden == (8,)
    blob = torch.load(tmp_path / "b.pt", weights_only=True)
    blob["state_dict"]["net.0.weight"] = torch.zeros(9, 6)
    torch.save(blob, tmp_path / "bad.pt")
    with pytest.raises(ValueError, match="does not match"):
        load_checkpoint(tmp_path / "bad.pt")
    save_checkpoint(tmp_path / "c.pt", BCMLP(BCConfig(state_dim=6, action_dim=3, hidden=(8,))), res.normalizer)
    (tmp_path / "junk.pt").write_bytes(b"junk")
    with pytest.raises(ValueError):
        load_checkpoint(tmp_path / "junk.pt")


def test_act_pipeline_records_spec_and_committed_checkpoints_still_load(toy_demos: Path, tmp_path: Path) -> None:
    from policy.learned import load_policy
    from policy.training import TrainRequest, output_path, run_training

    r = run_training(TrainRequest(task="ToyReach", demos=toy_demos, steps=4, batch_size=8, hidden_dim=32,
                                  ff_dim=32, chunk_size=4, out=tmp_path / "act.pt", progress=False))
    pol = load_policy(r["checkpoint"])
    assert pol.name == "act" and pol.spec.kind == OBJECT and pol.latch is not None
    pol.reset()
    a = pol.act(ToyReachEnv(0).reset())
    assert a.shape == (7,) and a[6] in (-1.0, 1.0)
    assert json.loads(Path(r["history"]).read_text())["history"][0]["epoch"] > 0
    # a committed (legacy, key-list) checkpoint loads and runs on its own observation keys
    old = sorted(CK_DIR.glob("act_*.pt"))
    if old:
        legacy = load_policy(old[0])
        assert legacy.spec is None or legacy.spec.kind == KEYS
        assert legacy.latch is None  # legacy checkpoints keep their regressed gripper
    # the committed checkpoints are never overwritten without --force
    if (CK_DIR / "act_Pick.pt").is_file():
        with pytest.raises(ValueError, match="--force"):
            output_path(TrainRequest(task="Pick", out=CK_DIR))


def test_v2_bc_checkpoint_runs_through_the_runtime_episode() -> None:
    """The committed BC-MLP checkpoint goes through `policy.episode` (format dispatch) on the
    real env, unshielded, a few steps: the observation spec it recorded matches the env's."""
    ck = CK_DIR / "v2" / "bc_Pick.pt"
    if not ck.is_file():
        pytest.skip("no v2 checkpoint")
    pytest.importorskip("robosuite")
    from policy.episode import run_episode

    res = run_episode({"task": "Pick", "config": "none", "seed": 0, "episode": 0, "policy": "act",
                       "checkpoint": str(ck), "max_steps": 5})
    assert res.error is None and res.steps == 5 and res.policy


def test_every_checkpoint_reader_shares_the_bounded_weights_only_read(tmp_path) -> None:
    """ACT, BC-MLP and the format dispatch read through one bounded, weights-only reader: a
    file without a format tag, a BC file without config, and an archive that unpacks past the
    size limit are refused with the project's CheckpointError."""
    import zipfile

    import pytest
    import torch

    from policy.act.checkpoint import MAX_CHECKPOINT_BYTES, CheckpointError
    from policy.bc.checkpoint import FORMAT as BC_FORMAT
    from policy.bc.checkpoint import load_checkpoint as load_bc
    from policy.learned import checkpoint_format

    untagged = tmp_path / "untagged.pt"
    torch.save({"weights": torch.zeros(2)}, untagged)
    with pytest.raises(CheckpointError, match="format tag"):
        checkpoint_format(untagged)
    no_cfg = tmp_path / "nocfg.pt"
    torch.save({"format": BC_FORMAT, "state_dict": {}}, no_cfg)
    with pytest.raises(CheckpointError, match="mappings"):
        load_bc(no_cfg)
    bomb = tmp_path / "bomb.pt"
    with zipfile.ZipFile(bomb, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr("archive/data.pkl", b"\0" * (MAX_CHECKPOINT_BYTES + 1))
    assert bomb.stat().st_size < MAX_CHECKPOINT_BYTES
    for read in (checkpoint_format, load_bc):
        with pytest.raises(CheckpointError, match="unpacks"):
            read(bomb)


def _three_beakers(fills=(0.0, 80.0, 0.0)) -> dict:
    o = _obs()
    del o["beaker_pos"], o["beaker_quat"]
    for n, x in zip(("beaker_small", "beaker_medium", "beaker_large"), (0.1, 0.0, -0.1)):
        o[f"{n}_pos"], o[f"{n}_quat"] = np.array([x, 0.2, 0.85]), np.array([0.0, 0.0, 0.0, 1.0])
    o["chem_state"] = np.array([v for f in fills for v in (f, 22.0, f / 160.0)] + [1.0, 22.0, 90.0, 0.0])
    return o


def test_focus_features_follow_the_liquid_holding_container() -> None:
    order = ["beaker_small", "beaker_medium", "beaker_large"]  # chem_state order, not the sorted one
    spec = ObsSpec.object_centric(_three_beakers(), containers=order)
    assert spec.objects == ("beaker_large", "beaker_medium", "beaker_small") and spec.containers == tuple(order)
    assert ObsSpec.from_dict(json.loads(json.dumps(spec.to_dict()))) == spec
    assert "containers" not in ObsSpec.object_centric(_three_beakers()).to_dict()  # off unless asked
    names, floors = spec.feature_names_and_floors()
    assert len(names) == len(floors) == spec.build(_three_beakers()).shape[0]
    i = names.index("focus.pos[0]")
    for fills, x in (((0.0, 80.0, 0.0), 0.0), ((80.0, 0.0, 0.0), 0.1), ((0.0, 0.0, 80.0), -0.1)):
        v = spec.build(_three_beakers(fills))
        assert v[i] == pytest.approx(x, abs=1e-4)            # the full beaker's x, whichever it is
        assert v[names.index("focus-eef[0]")] == pytest.approx(x, abs=1e-4)  # the eef is at x = 0
        assert v[names.index("target_pad-focus[1]")] == pytest.approx(-0.3, abs=1e-6)
    assert spec.build(_three_beakers((0.0, 0.0, 0.0)))[i] == pytest.approx(0.0)  # all empty: their mean
    with pytest.raises(ValueError, match="chem_state has 3"):
        ObsSpec.object_centric(_three_beakers(), containers=order[:2])
    with pytest.raises(ValueError, match="none is an object"):
        ObsSpec.object_centric(_three_beakers(), containers=["a", "b", "c"])
    with pytest.raises(ValueError):
        ObsSpec.from_dict({**spec.to_dict(), "containers": ["beaker_small", "beaker_small", "x y"]})


def test_focus_observation_needs_demos_that_name_their_containers(toy_demos: Path, tmp_path: Path) -> None:
    from policy.training import TrainRequest, run_training

    with h5py.File(toy_demos, "r") as f:
        assert json.loads(f["data"].attrs["containers"]) == []  # the toy env has no containers
    with pytest.raises(ValueError, match="name the env's containers"):
        run_training(TrainRequest(task="ToyReach", demos=toy_demos, obs="focus", steps=2, out=tmp_path / "f",
                                  progress=False))


def test_the_shields_80_degree_setpoint_is_not_an_outlier_to_demos_at_90() -> None:
    spec = ObsSpec.object_centric(_obs())
    names, floors = spec.feature_names_and_floors()
    i = names.index("hotplate.setpoint")
    demo = _obs(chem=(40.0, 22.0, 0.4, 1.0, 90.0, 90.0, 0.0))
    norm = Normalizer.fit([Episode(np.stack([spec.build(demo)] * 5), np.zeros((5, 7)))], obs_floor=floors, obs_clip=CLIP)
    capped = spec.build(_obs(chem=(40.0, 22.0, 0.4, 1.0, 90.0, 80.0, 0.0)))  # sop-06's repair: the plate at 80
    assert norm.norm_obs(capped)[i] == pytest.approx(-1.0)


def test_act_warm_start_keeps_the_checkpoints_sizes_normaliser_and_weights(toy_demos: Path, tmp_path: Path) -> None:
    from policy.act.checkpoint import load_checkpoint
    from policy.training import TrainRequest, run_training

    first = run_training(TrainRequest(task="ToyReach", demos=toy_demos, steps=30, batch_size=8, hidden_dim=32,
                                      ff_dim=32, chunk_size=4, out=tmp_path / "a.pt", progress=False))
    base = load_checkpoint(first["checkpoint"])
    # sizes that differ from the checkpoint's are refused; lr ~ 0 keeps its weights
    with pytest.raises(ValueError, match="hidden_dim"):
        run_training(TrainRequest(task="ToyReach", demos=toy_demos, steps=2, batch_size=8, hidden_dim=64, ff_dim=32,
                                  chunk_size=4, init=Path(first["checkpoint"]), out=tmp_path / "x.pt", progress=False))
    warm = run_training(TrainRequest(task="ToyReach", demos=toy_demos, steps=2, batch_size=8, hidden_dim=32, ff_dim=32,
                                     chunk_size=4, lr=1e-9, init=Path(first["checkpoint"]), out=tmp_path / "b.pt",
                                     progress=False))
    ck = load_checkpoint(warm["checkpoint"])
    assert ck.cfg.hidden_dim == 32 and ck.cfg.chunk_size == 4 and ck.meta["init_from"] == first["checkpoint"]
    assert ck.normalizer.to_dict() == base.normalizer.to_dict() and ck.meta["obs_spec"] == base.meta["obs_spec"]
    sd0, sd1 = base.model.state_dict(), ck.model.state_dict()
    assert all(torch.allclose(sd0[k], sd1[k], atol=1e-6) for k in sd0)
    with pytest.raises(ValueError, match="warm-starts"):
        run_training(TrainRequest(task="ToyReach", algo="bc", demos=toy_demos, steps=2,
                                  init=Path(first["checkpoint"]), out=tmp_path / "c.pt", progress=False))
