"""ACTPolicy: a trained ACT as a step-wise policy (observation -> normalise -> chunk ->
temporal ensemble -> binary gripper latch where the checkpoint asks for one).

The observation is built by the checkpoint's spec (`policy.obs.ObsSpec.from_meta`: the
object-centric features, or the legacy key list); legacy checkpoints regress the gripper."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from policy.act.checkpoint import LoadedACT, load_checkpoint
from policy.act.ensemble import TemporalEnsembler
from policy.gripper import latch_from_meta
from policy.obs import ObsHistory, ObsSpec, featurize


class ACTPolicy:
    """act(obs) -> action (A,), querying the model every step and ensembling chunks."""

    name = "act"

    def __init__(self, loaded: LoadedACT, ensemble: bool = True, ensemble_k: float | None = None) -> None:
        self.loaded = loaded
        self.model = loaded.model.eval()
        self.norm = loaded.normalizer
        self.ensemble = ensemble
        k = loaded.cfg.ensemble_k if ensemble_k is None else float(ensemble_k)
        if not (np.isfinite(k) and k >= 0):
            raise ValueError("ensemble_k must be finite and >= 0")
        self.ens = TemporalEnsembler(loaded.cfg.chunk_size, k)
        self.spec = ObsSpec.from_meta(loaded.meta)
        self.history = ObsHistory(self.spec) if self.spec is not None and self.spec.motion else None
        self.latch, self.gripper_dim = latch_from_meta(loaded.meta)
        self._chunk: np.ndarray | None = None

    @classmethod
    def from_checkpoint(cls, path: str | Path, ensemble: bool = True, ensemble_k: float | None = None) -> "ACTPolicy":
        return cls(load_checkpoint(path), ensemble, ensemble_k)

    @property
    def meta(self) -> dict[str, Any]:
        return self.loaded.meta

    def reset(self, seed: int | None = None) -> None:
        self.ens.reset()
        if self.history is not None:
            self.history.reset()
        self._chunk = None
        if self.latch is not None:
            self.latch.reset()

    @torch.no_grad()
    def predict_chunk(self, obs: Any) -> np.ndarray:
        """raw state (S,) or robosuite obs dict (built by the checkpoint's observation spec) ->
        (K, A) raw actions."""
        state = featurize(obs, self.spec, self.history)
        if state.shape[0] != self.loaded.cfg.state_dim:
            raise ValueError(f"state has {state.shape[0]} dims, the policy expects {self.loaded.cfg.state_dim}")
        x = torch.from_numpy(self.norm.norm_obs(state))[None]
        a_hat, _, _ = self.model(x)
        return self.norm.denorm_act(a_hat[0].numpy().astype(np.float64))

    def _raw(self, obs: Any) -> np.ndarray:
        if self.ensemble:
            return self.ens.push(self.predict_chunk(obs))
        # without ensembling: execute each chunk open-loop, re-query every K steps
        t = self.ens.t
        if self._chunk is None or t % self.loaded.cfg.chunk_size == 0:
            self._chunk = self.predict_chunk(obs)
        self.ens.t += 1
        return self._chunk[t % self.loaded.cfg.chunk_size]

    def act(self, obs: np.ndarray, info: dict | None = None) -> np.ndarray:
        a = self._raw(obs)
        return self.latch.apply(a, self.gripper_dim) if self.latch is not None else a
