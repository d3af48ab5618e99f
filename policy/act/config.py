"""ACT hyper-parameters as a pydantic model (the checkpoint stores `model_dump()`).

Defaults are sized for low-dimensional state on a small CPU: hidden 128, ff 256, chunk 20, 1 CVAE-encoder layer, 2 encoder
layers, 1 decoder layer (the original code builds 7 but uses only the first), latent 32.
Reference points: original ACT (chunk 100, hidden 512, ff 3200, KL 10, lr 1e-5) and
LabUtopia's config (hidden 256, ff 2048, KL 0.1, lr 1e-4 cosine, batch 64).
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

MAX_IMAGE_CHANNELS = 4
MAX_IMAGE_SIDE = 512  # px; 512 x 512 gives 4096 image tokens


class ACTConfig(BaseModel):
    """Model shape (fixed at construction) and training schedule. Every field is bounded (a
    checkpoint's config is untrusted input: it sizes the model before any weight is read);
    bools are not numbers here, floats must be finite."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    state_dim: int = Field(gt=0, le=4096)
    action_dim: int = Field(gt=0, le=256)
    chunk_size: int = Field(20, gt=0, le=512)
    hidden_dim: int = Field(128, gt=0, le=1024)
    ff_dim: int = Field(256, gt=0, le=8192)
    n_heads: int = Field(4, gt=0, le=32)
    enc_layers: int = Field(2, gt=0, le=16)
    dec_layers: int = Field(1, gt=0, le=16)
    vae_enc_layers: int = Field(1, gt=0, le=16)
    latent_dim: int = Field(32, gt=0, le=256)
    dropout: float = Field(0.1, ge=0.0, lt=1.0)
    # optional camera input: (C, H, W) of one image, None for low-dimensional state only
    image_shape: tuple[int, int, int] | None = None
    # training
    kl_weight: float = Field(10.0, ge=0.0, le=1e4)
    lr: float = Field(1e-4, gt=0.0, le=1.0)
    weight_decay: float = Field(1e-4, ge=0.0, le=1.0)
    batch_size: int = Field(64, gt=0, le=65536)
    steps: int = Field(2000, gt=0, le=10_000_000)
    warmup_steps: int = Field(100, ge=0, le=10_000_000)
    grad_clip: float = Field(10.0, gt=0.0, le=1e6)
    # inference: temporal-ensemble weights exp(-k i), i = 0 the oldest prediction
    ensemble_k: float = Field(0.01, ge=0.0, le=100.0)

    @model_validator(mode="before")
    @classmethod
    def _no_bools(cls, data: Any) -> Any:
        if isinstance(data, dict):
            for k, v in data.items():
                vals = v if isinstance(v, (list, tuple)) else (v,)
                if any(isinstance(x, bool) for x in vals):
                    raise ValueError(f"{k}: a bool is not a number ({v!r})")
        return data

    @field_validator("image_shape")
    @classmethod
    def _image(cls, v: tuple[int, int, int] | None) -> tuple[int, int, int] | None:
        if v is None:
            return v
        c, h, w = v
        if not 1 <= c <= MAX_IMAGE_CHANNELS:
            raise ValueError(f"image channels must be 1..{MAX_IMAGE_CHANNELS}, got {c}")
        if not (8 <= h <= MAX_IMAGE_SIDE and 8 <= w <= MAX_IMAGE_SIDE):
            raise ValueError(f"image height and width must be 8..{MAX_IMAGE_SIDE} px, got {h} x {w}")
        return v

    @model_validator(mode="after")
    def _consistent(self) -> "ACTConfig":
        if self.hidden_dim % self.n_heads:
            raise ValueError(f"hidden_dim {self.hidden_dim} is not a multiple of n_heads {self.n_heads}")
        if self.hidden_dim % 2:
            raise ValueError(f"hidden_dim must be even (sinusoidal positions), got {self.hidden_dim}")
        return self
