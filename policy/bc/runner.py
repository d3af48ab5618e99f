"""BCPolicy: a trained BC-MLP as a step-wise policy (observation spec -> normalise -> MLP ->
denormalise -> binary gripper latch where the checkpoint asks for one)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from policy.bc.checkpoint import LoadedBC, load_checkpoint
from policy.gripper import latch_from_meta
from policy.obs import ObsHistory, ObsSpec, featurize


class BCPolicy:
    name = "bc"

    def __init__(self, loaded: LoadedBC) -> None:
        self.loaded = loaded
        self.model = loaded.model.eval()
        self.norm = loaded.normalizer
        self.spec = ObsSpec.from_meta(loaded.meta)
        self.history = ObsHistory(self.spec) if self.spec is not None and self.spec.motion else None
        self.latch, self.gripper_dim = latch_from_meta(loaded.meta)

    @classmethod
    def from_checkpoint(cls, path: str | Path) -> "BCPolicy":
        return cls(load_checkpoint(path))

    @property
    def meta(self) -> dict[str, Any]:
        return self.loaded.meta

    def reset(self, seed: int | None = None) -> None:
        if self.history is not None:
            self.history.reset()
        if self.latch is not None:
            self.latch.reset()

    @torch.no_grad()
    def act(self, obs: Any, info: dict | None = None) -> np.ndarray:
        state = featurize(obs, self.spec, self.history)
        if state.shape[0] != self.loaded.cfg.state_dim:
            raise ValueError(f"state has {state.shape[0]} dims, the policy expects {self.loaded.cfg.state_dim}")
        a = self.norm.denorm_act(self.model(torch.from_numpy(self.norm.norm_obs(state))[None])[0].numpy()
                                 .astype(np.float64))
        return self.latch.apply(a, self.gripper_dim) if self.latch is not None else a
