"""The BC-MLP network (robomimic's BC: an MLP actor, ReLU, L2 loss; robomimic's default
(1024, 1024) hidden layers are cut to (256, 256) for low-dim state on a small CPU).

    a_hat = W_L relu(... relu(W_1 x + b_1) ...) + b_L,     L = mean ||a_hat - a||^2
(x, a normalised per dimension)."""

from __future__ import annotations

import torch
from pydantic import BaseModel, ConfigDict, Field
from torch import Tensor, nn


class BCConfig(BaseModel):
    model_config = ConfigDict(extra="forbid")

    state_dim: int = Field(gt=0, le=4096)
    action_dim: int = Field(gt=0, le=256)
    hidden: tuple[int, ...] = Field((256, 256), min_length=1, max_length=8)
    dropout: float = Field(0.0, ge=0.0, lt=1.0)
    lr: float = Field(1e-4, gt=0.0, le=1.0)
    weight_decay: float = Field(1e-4, ge=0.0, le=1.0)
    batch_size: int = Field(100, gt=0, le=65536)
    steps: int = Field(2000, gt=0, le=10_000_000)
    warmup_steps: int = Field(100, ge=0, le=1_000_000)
    grad_clip: float = Field(10.0, gt=0.0)

    def model_post_init(self, _ctx: object) -> None:
        if any(not 0 < h <= 4096 for h in self.hidden):
            raise ValueError("BC hidden sizes must lie in (0, 4096]")


class BCMLP(nn.Module):
    def __init__(self, cfg: BCConfig) -> None:
        super().__init__()
        self.cfg = cfg
        layers: list[nn.Module] = []
        d = cfg.state_dim
        for h in cfg.hidden:
            layers += [nn.Linear(d, h), nn.ReLU()]
            if cfg.dropout:
                layers.append(nn.Dropout(cfg.dropout))
            d = h
        layers.append(nn.Linear(d, cfg.action_dim))
        self.net = nn.Sequential(*layers)

    def forward(self, state: Tensor) -> Tensor:
        return self.net(state)


def bc_loss(a_hat: Tensor, a: Tensor) -> tuple[Tensor, dict[str, float]]:
    l2 = ((a_hat - a) ** 2).mean()
    with torch.no_grad():
        l1 = (a_hat - a).abs().mean()
    return l2, {"loss": float(l2.detach()), "l2": float(l2.detach()), "l1": float(l1)}
