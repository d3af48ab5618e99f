"""The learned part of the hybrid grounder: a small torch network over text features with five
heads (constraint type, predicate template, action tags, severity, intervention).

Loss = CE(type) + CE(template; seeds outside the catalogue ignored) + BCE(tags, 17 labels)
     + CE(severity) + CE(intervention). Adam, full-corpus minibatches, fixed seed: a few
seconds per model on 2 CPU cores.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from bench.templates import TEMPLATE_IDS
from ir.enums import ActionTag, ConstraintType, Intervention, Severity

TYPES = tuple(t.value for t in ConstraintType)
TAGS = tuple(t.value for t in ActionTag)
SEVERITIES = tuple(s.value for s in Severity)
INTERVENTIONS = tuple(i.value for i in Intervention)


class HeadsNet(nn.Module):
    """features -> dropout -> Linear(hidden) -> GELU -> five linear heads."""

    def __init__(self, in_dim: int, hidden: int = 128, dropout: float = 0.2) -> None:
        super().__init__()
        self.trunk = nn.Sequential(nn.Dropout(dropout), nn.Linear(in_dim, hidden), nn.GELU(), nn.Dropout(dropout))
        self.head_type = nn.Linear(hidden, len(TYPES))
        self.head_template = nn.Linear(hidden, len(TEMPLATE_IDS))
        self.head_tags = nn.Linear(hidden, len(TAGS))
        self.head_severity = nn.Linear(hidden, len(SEVERITIES))
        self.head_intervention = nn.Linear(hidden, len(INTERVENTIONS))

    def forward(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        h = self.trunk(x)
        return {"type": self.head_type(h), "template": self.head_template(h), "tags": self.head_tags(h),
                "severity": self.head_severity(h), "intervention": self.head_intervention(h)}


@dataclass
class Targets:
    type: np.ndarray  # (n,) int
    template: np.ndarray  # (n,) int, -1 = outside the catalogue
    tags: np.ndarray  # (n, 17) float 0/1
    severity: np.ndarray
    intervention: np.ndarray


@dataclass(frozen=True)
class TrainConfig:
    hidden: int = 128
    epochs: int = 60
    batch_size: int = 32
    lr: float = 2e-3
    weight_decay: float = 1e-4
    dropout: float = 0.2
    seed: int = 0


def train_heads(x: np.ndarray, y: Targets, cfg: TrainConfig = TrainConfig()) -> HeadsNet:
    """Fit the five heads on features x (n, d)."""
    torch.set_num_threads(1)  # tiny matrices: more threads only contend on a shared 2-core box
    torch.manual_seed(cfg.seed)
    g = torch.Generator().manual_seed(cfg.seed)
    net = HeadsNet(x.shape[1], cfg.hidden, cfg.dropout)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    X = torch.from_numpy(np.asarray(x, dtype=np.float32))
    T = {k: torch.from_numpy(np.asarray(getattr(y, k))) for k in ("type", "template", "severity", "intervention")}
    tags = torch.from_numpy(np.asarray(y.tags, dtype=np.float32))
    ce = nn.CrossEntropyLoss()
    ce_tpl = nn.CrossEntropyLoss(ignore_index=-1)
    bce = nn.BCEWithLogitsLoss()
    n = X.shape[0]
    net.train()
    for _ in range(cfg.epochs):
        perm = torch.randperm(n, generator=g)
        for i in range(0, n, cfg.batch_size):
            idx = perm[i:i + cfg.batch_size]
            out = net(X[idx])
            loss = (ce(out["type"], T["type"][idx]) + bce(out["tags"], tags[idx])
                    + ce(out["severity"], T["severity"][idx]) + ce(out["intervention"], T["intervention"][idx]))
            tpl = T["template"][idx]
            if bool((tpl >= 0).any()):
                loss = loss + ce_tpl(out["template"], tpl)
            opt.zero_grad()
            loss.backward()
            opt.step()
    net.eval()
    return net


def predict(net: HeadsNet, x: np.ndarray) -> dict[str, np.ndarray]:
    """Probabilities per head: softmax for single-label heads, sigmoid for tags."""
    torch.set_num_threads(1)
    with torch.inference_mode():
        out = net(torch.from_numpy(np.asarray(x, dtype=np.float32)))
    return {k: (torch.sigmoid(v) if k == "tags" else torch.softmax(v, dim=-1)).numpy() for k, v in out.items()}
