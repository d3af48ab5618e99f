"""ACT: shapes, loss decrease, temporal ensembling math, checkpoint round-trip."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from policy.act.checkpoint import load_checkpoint, save_checkpoint
from policy.act.config import ACTConfig
from policy.act.data import Episode, Normalizer, make_windows, synthetic_episodes
from policy.act.ensemble import TemporalEnsembler
from policy.act.model import ACT, act_loss
from policy.act.runner import ACTPolicy
from policy.act.train import lr_at, train_act, val_subset

TINY = dict(chunk_size=5, hidden_dim=32, ff_dim=64, n_heads=2, enc_layers=1, dec_layers=1,
            vae_enc_layers=1, latent_dim=8, dropout=0.0)


def test_forward_shapes_train_and_inference() -> None:
    cfg = ACTConfig(state_dim=6, action_dim=3, **TINY)
    m = ACT(cfg)
    s = torch.randn(4, 6)
    a = torch.randn(4, 5, 3)
    pad = torch.zeros(4, 5, dtype=torch.bool)
    pad[0, 3:] = True
    a_hat, mu, logvar = m(s, a, pad)
    assert a_hat.shape == (4, 5, 3) and mu.shape == (4, 8) and logvar.shape == (4, 8)
    m.eval()
    a_inf, mu0, _ = m(s)
    assert a_inf.shape == (4, 5, 3) and mu0 is None


def test_image_input_shapes() -> None:
    cfg = ACTConfig(state_dim=6, action_dim=3, image_shape=(3, 32, 32), **TINY)
    m = ACT(cfg).eval()
    out, _, _ = m(torch.randn(2, 6), image=torch.rand(2, 3, 32, 32))
    assert out.shape == (2, 5, 3)
    with pytest.raises(ValueError):
        m(torch.randn(2, 6))


def test_loss_masks_padding_and_kl_is_zero_at_prior() -> None:
    a = torch.zeros(1, 4, 2)
    a_hat = torch.zeros(1, 4, 2)
    a_hat[0, 3] = 100.0  # error only on a padded step
    pad = torch.tensor([[False, False, False, True]])
    loss, st = act_loss(a_hat, a, pad, torch.zeros(1, 3), torch.zeros(1, 3), kl_weight=10.0)
    assert st["l1"] == pytest.approx(0.0) and st["kl"] == pytest.approx(0.0)
    _, st2 = act_loss(a_hat, a, pad, torch.ones(1, 3), torch.zeros(1, 3), kl_weight=1.0)
    assert st2["kl"] == pytest.approx(1.5)  # 0.5 * sum(mu^2)


def test_windows_pad_with_last_action() -> None:
    ep = Episode(np.arange(3)[:, None].repeat(2, 1), np.arange(3)[:, None].astype(float))
    norm = Normalizer(np.zeros(2), np.ones(2), np.zeros(1), np.ones(1))
    s, c, p = make_windows([ep], 4, norm)
    assert s.shape == (3, 2) and c.shape == (3, 4, 1)
    assert c[1, :, 0].tolist() == [1, 2, 2, 2] and p[1].tolist() == [False, False, True, True]


def test_cvae_loss_decreases_on_synthetic_demos() -> None:
    eps = synthetic_episodes(8, length=30, seed=1)
    cfg = ACTConfig(state_dim=6, action_dim=3, steps=150, batch_size=32, lr=1e-3, warmup_steps=10,
                    kl_weight=1.0, **TINY)
    res = train_act(eps, cfg, seed=0, progress=False)
    first, last = res.history[0]["l1"], res.history[-1]["l1"]
    assert last < 0.6 * first


def test_training_is_seeded() -> None:
    eps = synthetic_episodes(3, length=10, seed=2)
    cfg = ACTConfig(state_dim=6, action_dim=3, steps=5, batch_size=8, **TINY)
    r1 = train_act(eps, cfg, seed=3, progress=False)
    r2 = train_act(eps, cfg, seed=3, progress=False)
    for (k, v1), v2 in zip(r1.model.state_dict().items(), r2.model.state_dict().values()):
        assert torch.equal(v1, v2), k


def test_cosine_schedule() -> None:
    cfg = ACTConfig(state_dim=1, action_dim=1, lr=1e-3, steps=100, warmup_steps=10)
    assert lr_at(0, cfg) == pytest.approx(1e-4, rel=0.05)
    assert lr_at(50, cfg) == pytest.approx(5e-4, rel=0.05)
    assert lr_at(99, cfg) == pytest.approx(1e-5)


def test_temporal_ensembling_hand_example() -> None:
    k = 0.5
    ens = TemporalEnsembler(chunk_size=3, k=k)
    a0 = ens.push(np.array([[1.0], [2.0], [3.0]]))  # predicted at t=0 for t=0,1,2
    assert a0[0] == pytest.approx(1.0)
    a1 = ens.push(np.array([[10.0], [20.0], [30.0]]))  # t=1: preds 2 (oldest), 10
    w = np.exp(-k * np.arange(2)); w /= w.sum()
    assert a1[0] == pytest.approx(w[0] * 2.0 + w[1] * 10.0)
    a2 = ens.push(np.array([[100.0], [0.0], [0.0]]))  # t=2: preds 3, 20, 100
    w = np.exp(-k * np.arange(3)); w /= w.sum()
    assert a2[0] == pytest.approx(w @ np.array([3.0, 20.0, 100.0]))
    a3 = ens.push(np.array([[7.0], [0.0], [0.0]]))  # t=3: chunk from t=0 expired: 30, 0, 7
    w = np.exp(-k * np.arange(3)); w /= w.sum()
    assert a3[0] == pytest.approx(w @ np.array([30.0, 0.0, 7.0]))
    with pytest.raises(ValueError):
        ens.push(np.zeros((2, 1)))


def test_checkpoint_round_trip_weights_only(tmp_path) -> None:
    eps = synthetic_episodes(2, length=10, seed=4)
    cfg = ACTConfig(state_dim=6, action_dim=3, steps=3, batch_size=4, **TINY)
    res = train_act(eps, cfg, seed=0, progress=False, out=tmp_path / "a.pt", meta={"task": "Toy"})
    blob = torch.load(tmp_path / "a.pt", weights_only=True)  # must not need pickle of classes
    assert blob["format"] == "labguard-act/1"
    loaded = load_checkpoint(tmp_path / "a.pt")
    assert loaded.meta["task"] == "Toy" and loaded.cfg == cfg
    x = torch.randn(2, 6)
    assert torch.allclose(loaded.model(x)[0], res.model(x)[0])
    pol = ACTPolicy(loaded)
    pol.reset()
    act = pol.act(eps[0].obs[0])
    assert act.shape == (3,) and np.isfinite(act).all()
    raw = ACTPolicy(loaded, ensemble=False)
    raw.reset()
    assert np.allclose(raw.act(eps[0].obs[0]), pol.predict_chunk(eps[0].obs[0])[0])


def test_bad_checkpoints_are_rejected(tmp_path) -> None:
    (tmp_path / "x.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError):
        load_checkpoint(tmp_path / "x.pt")
    torch.save({"format": "other"}, tmp_path / "y.pt")
    with pytest.raises(ValueError):
        load_checkpoint(tmp_path / "y.pt")
    with pytest.raises(ValueError):
        load_checkpoint(tmp_path / "missing.pt")


def test_hdf5_and_npz_demos_round_trip(tmp_path) -> None:
    import h5py

    from policy.act.data import flatten_obs, load_demos

    with h5py.File(tmp_path / "d.hdf5", "w") as f:
        for i in range(2):
            g = f.create_group(f"data/demo_{i}")
            g["actions"] = np.full((4, 7), float(i))
            g["obs/robot0_eef_pos"] = np.ones((4, 3)) * i
            g["obs/chem_state"] = np.zeros((4, 2))
            g["obs/agentview_image"] = np.zeros((4, 8, 8, 3), dtype=np.uint8)
    eps, keys = load_demos(tmp_path / "d.hdf5")
    assert keys == ["chem_state", "robot0_eef_pos"] and len(eps) == 2
    assert eps[1].obs.shape == (4, 5) and eps[1].obs[0, 2:].tolist() == [1.0, 1.0, 1.0]
    obs = {"robot0_eef_pos": np.ones(3), "chem_state": np.zeros(2), "agentview_image": np.zeros(3)}
    assert flatten_obs(obs, keys).tolist() == [0, 0, 1, 1, 1]
    with pytest.raises(ValueError):
        flatten_obs({"chem_state": np.zeros(2)}, keys)
    np.savez(tmp_path / "d.npz", obs=np.zeros((5, 2)), actions=np.ones((5, 1)), episode_ends=np.array([2, 5]))
    eps2, keys2 = load_demos(tmp_path / "d.npz")
    assert [len(e.obs) for e in eps2] == [2, 3] and keys2 == []


# ----- untrusted checkpoints: bounded config, weights checked before the model is built -----
def _tiny_blob(**cfg_over):
    from policy.act.checkpoint import FORMAT

    cfg = ACTConfig(state_dim=6, action_dim=3, **TINY)
    m = ACT(cfg)
    norm = Normalizer(np.zeros(6), np.ones(6), np.zeros(3), np.ones(3))
    return {"format": FORMAT, "config": {**cfg.model_dump(mode="json"), **cfg_over},
            "normalizer": norm.to_dict(), "meta": {},
            "state_dict": {k: v.detach().clone() for k, v in m.state_dict().items()}}


@pytest.fixture
def no_real_build(monkeypatch):
    """Fails the test if an ACT is constructed off the meta device (a real allocation)."""
    import policy.act.checkpoint as C

    real = C.ACT

    def guarded(cfg):
        if torch.empty(0).device.type != "meta":
            pytest.fail("the model was built before the checkpoint was checked")
        return real(cfg)

    monkeypatch.setattr(C, "ACT", guarded)


def test_huge_image_shape_is_refused_before_any_allocation(tmp_path, no_real_build) -> None:
    """Regression: a 2.5 MB file whose config said image_shape (3, 30000, 30000) built the
    model (peak RSS 325 MB -> 1.3 GB) before the weights were looked at."""
    import resource

    from policy.act.checkpoint import CheckpointError

    p = tmp_path / "bomb.pt"
    torch.save(_tiny_blob(image_shape=[3, 30000, 30000]), p)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(CheckpointError, match="image_shape"):
        load_checkpoint(p)
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 200_000  # KiB: loosely, no GB spike


@pytest.mark.parametrize("over, why", [
    (dict(hidden_dim=1024, ff_dim=8192, enc_layers=16, dec_layers=16), "weights do not match|shape"),
    (dict(image_shape=[3, 64, 64]), "weights do not match"),
    (dict(chunk_size=7), "queries has shape"),
    (dict(state_dim=True), "bool"),
    (dict(lr=float("nan")), "finite"),
    (dict(n_heads=3), "multiple of n_heads"),
    (dict(steps=10**12), "steps"),
])
def test_config_out_of_bounds_or_disagreeing_with_the_weights(tmp_path, no_real_build, over, why) -> None:
    from policy.act.checkpoint import CheckpointError

    p = tmp_path / "c.pt"
    torch.save(_tiny_blob(**over), p)
    with pytest.raises(CheckpointError, match=why):
        load_checkpoint(p)


def test_tampered_weights_and_normalizer_are_refused(tmp_path, no_real_build) -> None:
    from policy.act.checkpoint import CheckpointError

    cases = []
    b = _tiny_blob()
    b["state_dict"]["action_head.weight"] = torch.zeros(3, 33)
    cases.append((b, "action_head.weight has shape"))
    b = _tiny_blob()
    b["state_dict"]["action_head.weight"] = b["state_dict"]["action_head.weight"].to(torch.int64)
    cases.append((b, "dtype"))
    b = _tiny_blob()
    b["state_dict"]["extra.weight"] = torch.zeros(1)
    cases.append((b, "unexpected"))
    b = _tiny_blob()
    b["normalizer"]["obs_std"] = [0.0] * 6
    cases.append((b, "obs_std"))
    b = _tiny_blob()
    b["normalizer"]["act_mean"] = [0.0] * 2
    cases.append((b, "act_mean"))
    for i, (blob, why) in enumerate(cases):
        p = tmp_path / f"t{i}.pt"
        torch.save(blob, p)
        with pytest.raises(CheckpointError, match=why):
            load_checkpoint(p)


def test_a_good_crafted_checkpoint_still_loads(tmp_path) -> None:
    p = tmp_path / "ok.pt"
    torch.save(_tiny_blob(), p)
    assert load_checkpoint(p).cfg.hidden_dim == 32


def test_held_out_windows_are_strided_to_the_cap() -> None:
    a, b = np.arange(10), np.arange(10) * 2
    sa, sb = val_subset(a, b, cap=4)  # k = ceil(10 / 4) = 3
    assert sa.tolist() == [0, 3, 6, 9] and sb.tolist() == [0, 6, 12, 18]
    assert val_subset(a, cap=10)[0].tolist() == a.tolist()
