"""Teacher-forced NLL training of the decoder on corpus examples.

loss = - (1/N) sum over gold tokens y_t of log p(y_t | y_<t, x), N the number of gold tokens
(<bos> excluded, <eos> included). AdamW, linear learning-rate decay, gradient-norm clip 1.
Examples whose gold cannot be written in the closed vocabulary for their text are skipped
(and counted).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np

from grounding.seq2seq.codec import Untokenisable, encode_spec
from grounding.seq2seq.memory import Encoded, encode_texts
from grounding.seq2seq.vocab import Vocab, default_vocab

log = logging.getLogger("labguard.grounding.seq2seq")


@dataclass(frozen=True)
class TrainConfig:
    epochs: int = 24
    batch_size: int = 32
    lr: float = 3e-3
    weight_decay: float = 1e-4
    seed: int = 0
    max_seconds: float = 240.0  # wall-clock cap; training stops after the epoch that crosses it
    threads: int = 1  # torch threads; on shared cores more threads only contend

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class TrainData:
    encoded: list[Encoded]
    targets: list[list[int]]
    skipped: int


def prepare(examples: Sequence[object], vocab: Vocab | None = None) -> TrainData:
    """Encoder inputs and gold token ids of the tokenisable examples."""
    vocab = vocab or default_vocab()
    texts = [e.text for e in examples]  # type: ignore[attr-defined]
    encoded = encode_texts(texts, vocab)
    keep_enc: list[Encoded] = []
    targets: list[list[int]] = []
    skipped = 0
    for e, enc in zip(examples, encoded):
        try:
            toks = encode_spec(e.to_spec(), enc.pointers, vocab)  # type: ignore[attr-defined]
        except Untokenisable:
            skipped += 1
            continue
        keep_enc.append(enc)
        targets.append(vocab.ids(toks))
    return TrainData(keep_enc, targets, skipped)


def fit(data: TrainData, vocab: Vocab, cfg: TrainConfig, net_cfg: object | None = None) -> tuple[object, dict]:
    """Train a Seq2SeqNet; returns (net in eval mode, training log). Each epoch's NLL is logged
    (INFO, logger `labguard.grounding.seq2seq`)."""
    import torch  # lazy: optional heavy dependency

    from grounding.seq2seq.model import NetConfig, Seq2SeqNet, collate  # lazy: torch

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(max(1, cfg.threads))
    rng = np.random.default_rng(cfg.seed)
    net = Seq2SeqNet(net_cfg if isinstance(net_cfg, NetConfig) else NetConfig(len(vocab)))
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    n = len(data.targets)
    steps_per_epoch = max(1, math.ceil(n / cfg.batch_size))
    total = steps_per_epoch * cfg.epochs
    sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda k: max(0.05, 1.0 - k / max(1, total)))
    loss_fn = torch.nn.CrossEntropyLoss(ignore_index=0)
    t0 = time.perf_counter()
    history: list[float] = []
    net.train()
    for epoch in range(cfg.epochs):
        order = rng.permutation(n)
        run, count = 0.0, 0
        for i in range(0, n, cfg.batch_size):
            idx = order[i:i + cfg.batch_size]
            batch = collate([data.encoded[j] for j in idx])
            T = max(len(data.targets[j]) for j in idx)
            y = torch.zeros((len(idx), T), dtype=torch.long)
            for r, j in enumerate(idx):
                y[r, :len(data.targets[j])] = torch.tensor(data.targets[j])
            logits = net(batch, y[:, :-1])
            loss = loss_fn(logits.reshape(-1, logits.shape[-1]), y[:, 1:].reshape(-1))
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
            opt.step()
            sched.step()
            run += float(loss.detach()) * len(idx)
            count += len(idx)
        history.append(run / max(1, count))
        log.info("epoch %d/%d: NLL %.4f", epoch + 1, cfg.epochs, history[-1])
        if time.perf_counter() - t0 > cfg.max_seconds:
            break
    net.eval()
    return net, {"epochs_run": len(history), "loss_history": [round(x, 5) for x in history],
                 "train_s": round(time.perf_counter() - t0, 2), "n_train": n, "skipped": data.skipped}
