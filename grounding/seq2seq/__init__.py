"""The seq2seq grounder (issue 6): spec as a token sequence, frozen MiniLM encoder, GRU
attention decoder trained by NLL, greedy or grammar-constrained decoding. See docs/seq2seq.md."""

from __future__ import annotations

from typing import Any

__all__ = ["Seq2SeqGrounder"]


def __getattr__(name: str) -> Any:
    if name == "Seq2SeqGrounder":
        from grounding.seq2seq.grounder import Seq2SeqGrounder  # lazy: the package import stays cheap (numpy, pydantic)

        return Seq2SeqGrounder
    raise AttributeError(name)
