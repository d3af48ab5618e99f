"""The decoder network: a GRU with Luong (bilinear) attention over the encoder memory.

Memory m_j = W_e s_j + S[slot_j] for the frozen MiniLM states s_j, and m_j = W_h (sum of
E[token] over the hint's bag + Q[quantity]) for hint entries. With h_t the GRU state after
reading y_<t (teacher forcing):

    a_t = softmax_j (m_j . W_a h_t)   (masked),   c_t = sum_j a_t,j m_j
    p(y_t | y_<t, x) = softmax(W_o tanh(W_c [h_t ; c_t]))

h_0 = tanh(W_0 mean(s)). Pointer tokens get an extra score (W_p h_t) . k_j / sqrt(d), with
k_j the mean text memory over the word pieces of slot j plus slot j's hint entry, so SUB_k /
NUM_k are chosen by what their mention says, not by their index. Trained by the NLL of the
gold sequence.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np
import torch
from torch import nn

from grounding.seq2seq.memory import MINILM_DIM, N_SLOTS, QUANTITIES, Encoded
from grounding.seq2seq.vocab import MAX_NUMS, MAX_SUBS, default_vocab, num_token, sub_token


@dataclass(frozen=True)
class NetConfig:
    vocab_size: int
    emb: int = 64
    hidden: int = 160
    mem: int = 160
    dropout: float = 0.2

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class Batch:
    states: torch.Tensor  # (B, L, 384)
    slots: torch.Tensor  # (B, L)
    mask: torch.Tensor  # (B, L) bool
    pooled: torch.Tensor  # (B, 384)
    hint_tokens: torch.Tensor  # (B, H, K)
    hint_qty: torch.Tensor  # (B, H)
    hint_mask: torch.Tensor  # (B, H) bool


def collate(items: Sequence[Encoded]) -> Batch:
    """Pad a list of encoder inputs into tensors."""
    b = len(items)
    L = max(len(e.states) for e in items)
    H = max(1, max(len(e.hint_qty) for e in items))
    K = items[0].hint_tokens.shape[1] if len(items[0].hint_tokens.shape) == 2 else 3
    states = np.zeros((b, L, MINILM_DIM), np.float32)
    slots = np.zeros((b, L), np.int64)
    mask = np.zeros((b, L), bool)
    ht = np.zeros((b, H, K), np.int64)
    hq = np.zeros((b, H), np.int64)
    hm = np.zeros((b, H), bool)
    for i, e in enumerate(items):
        n = len(e.states)
        states[i, :n], slots[i, :n], mask[i, :n] = e.states, e.slots, True
        h = len(e.hint_qty)
        if h:
            ht[i, :h], hq[i, :h], hm[i, :h] = e.hint_tokens, e.hint_qty, True
    pooled = np.stack([e.pooled for e in items]).astype(np.float32)
    t = torch.from_numpy
    return Batch(t(states), t(slots), t(mask), t(pooled), t(ht), t(hq), t(hm))


def pointer_token_ids() -> list[int]:
    """Vocabulary ids of SUB_0.., NUM_0.., in slot order (slot id 1 + position)."""
    v = default_vocab()
    return [v.id(sub_token(k)) for k in range(MAX_SUBS)] + [v.id(num_token(k)) for k in range(MAX_NUMS)]


class Seq2SeqNet(nn.Module):
    ptr_onehot: torch.Tensor  # buffers (register_buffer), typed for the readers below
    ptr_ids: torch.Tensor

    def __init__(self, cfg: NetConfig) -> None:
        super().__init__()
        self.cfg = cfg
        ptr = pointer_token_ids()
        onehot = torch.zeros(len(ptr), cfg.vocab_size)
        onehot[torch.arange(len(ptr)), torch.tensor(ptr)] = 1.0
        self.register_buffer("ptr_onehot", onehot, persistent=False)
        self.register_buffer("ptr_ids", torch.tensor(ptr), persistent=False)
        self.ptr_query = nn.Linear(cfg.hidden, cfg.mem, bias=False)
        self.ptr_gate = nn.Parameter(torch.zeros(1))  # starts as a plain readout, learns how much to point
        self.tok = nn.Embedding(cfg.vocab_size, cfg.emb, padding_idx=0)
        self.qty = nn.Embedding(len(QUANTITIES) + 1, cfg.emb, padding_idx=0)
        self.enc_proj = nn.Linear(MINILM_DIM, cfg.mem)
        self.slot = nn.Embedding(N_SLOTS, cfg.mem)
        self.hint_proj = nn.Linear(cfg.emb, cfg.mem)
        self.init = nn.Linear(MINILM_DIM, cfg.hidden)
        self.gru = nn.GRU(cfg.emb, cfg.hidden, batch_first=True)
        self.attn = nn.Linear(cfg.hidden, cfg.mem, bias=False)
        self.comb = nn.Linear(cfg.hidden + cfg.mem, cfg.hidden)
        self.out = nn.Linear(cfg.hidden, cfg.vocab_size)
        self.drop = nn.Dropout(cfg.dropout)

    def memory(self, b: Batch) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(memory (B, L+H, mem), mask (B, L+H), h0 (1, B, hidden)); the pointer keys ride
        along as the memory's last S = MAX_SUBS + MAX_NUMS rows (masked out of attention)."""
        text = self.enc_proj(self.drop(b.states)) + self.slot(b.slots)
        bag = self.tok(b.hint_tokens).sum(2) + self.qty(b.hint_qty)
        hint = self.hint_proj(bag)
        # pointer keys: mean text memory over the word pieces of each slot + its hint entry
        S = self.ptr_ids.numel()
        member = torch.nn.functional.one_hot(b.slots, S + 1)[..., 1:].float() * b.mask.unsqueeze(-1)
        keys = torch.einsum("bls,blm->bsm", member, text) / member.sum(1).clamp(min=1.0).unsqueeze(-1)
        owns = (b.hint_tokens[:, :, :1] == self.ptr_ids.view(1, 1, -1)).float() * b.hint_mask.unsqueeze(-1)
        keys = keys + torch.einsum("bhs,bhm->bsm", owns, hint)
        mem = torch.cat([text, hint, keys], dim=1)
        mask = torch.cat([b.mask, b.hint_mask, torch.zeros(keys.shape[:2], dtype=torch.bool)], dim=1)
        h0 = torch.tanh(self.init(b.pooled)).unsqueeze(0)
        return mem, mask, h0

    def _readout(self, h: torch.Tensor, mem: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """Vocabulary logits plus, on SUB_k / NUM_k, the pointer score (W_p h_t) . key_k."""
        S = self.ptr_ids.numel()
        keys, mem, mask = mem[:, -S:], mem[:, :-S], mask[:, :-S]
        score = torch.einsum("btm,blm->btl", self.attn(h), mem)
        score = score.masked_fill(~mask.unsqueeze(1), float("-inf"))
        ctx = torch.einsum("btl,blm->btm", torch.softmax(score, dim=-1), mem)
        logits = self.out(self.drop(torch.tanh(self.comb(torch.cat([h, ctx], dim=-1)))))
        ptr = torch.einsum("btm,bsm->bts", self.ptr_query(h), keys) / float(self.cfg.mem) ** 0.5
        return logits + (self.ptr_gate * ptr) @ self.ptr_onehot

    def forward(self, b: Batch, y_in: torch.Tensor) -> torch.Tensor:
        """Teacher-forced logits (B, T, V) for inputs y_in (B, T)."""
        mem, mask, h0 = self.memory(b)
        h, _ = self.gru(self.drop(self.tok(y_in)), h0)
        return self._readout(h, mem, mask)

    @torch.no_grad()
    def step(self, prev: torch.Tensor, hidden: torch.Tensor, mem: torch.Tensor,
             mask: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One decoding step: prev (B,) token ids -> (log-probs (B, V), new hidden)."""
        h, hidden = self.gru(self.tok(prev).unsqueeze(1), hidden)
        return torch.log_softmax(self._readout(h, mem, mask)[:, 0], dim=-1), hidden
