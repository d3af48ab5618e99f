"""Grounders by name: `get_grounder("regex" | "hybrid" | "template" | "seq2seq" | "seq2seq-greedy" | "llm")`.

`hybrid` is the composer (grounding.composer: clause structure, units, concept lexicon, the
lab's vocabulary; no learned weights); `template` is the earlier learned-heads grounder that
picks one of 43 predicate templates (grounding.hybrid), kept for comparison; `regex` is the
paper's baseline. `composer` is another name for `hybrid`."""

from __future__ import annotations

from typing import Any

GROUNDERS = ("regex", "hybrid", "template", "seq2seq", "seq2seq-greedy", "llm")
ALIASES = {"composer": "hybrid"}


class GrounderUnavailable(ValueError):
    """The named grounder does not exist or cannot be loaded (the message says why)."""


def get_grounder(name: str, lab: Any = None, **opts: Any) -> Any:
    """A ready grounder by name (learned ones load their shipped weights). `lab`: a
    `grounding.vocabulary.LabVocabulary` (or a lab file path) whose declared terms, zones and
    devices join the vocabulary; only the composer (`hybrid`) reads it."""
    name = ALIASES.get(name, name)
    if lab is not None and not hasattr(lab, "signature"):
        from grounding.vocabulary import LabVocabulary  # lazy: `labguard --help` imports factory; this adds ~0.4 s

        try:
            lab = LabVocabulary.load(lab)
        except (OSError, ValueError) as e:
            raise GrounderUnavailable(f"lab {lab}: {e}") from None
    if lab is not None and name != "hybrid":
        raise GrounderUnavailable(f"a lab vocabulary applies to the hybrid (composer) grounder, not {name!r}")
    if name == "regex":
        from grounding.regex_grounder import RegexGrounder  # lazy: `labguard --help` imports factory; this adds ~0.4 s

        return RegexGrounder()
    if name == "hybrid":
        from grounding.composer import ComposerGrounder  # lazy: `labguard --help` imports factory; this adds ~0.4 s

        return ComposerGrounder(lab)
    if name == "template":
        from grounding.hybrid import HybridGrounder  # lazy: `labguard --help` imports factory; this adds ~0.4 s

        try:
            g = HybridGrounder.load()
        except (FileNotFoundError, RuntimeError, ValueError) as e:
            raise GrounderUnavailable(str(e)) from None
        g.name = "template"
        return g
    if name in ("seq2seq", "seq2seq-greedy"):
        try:
            from grounding.seq2seq import Seq2SeqGrounder  # lazy: `labguard --help` imports factory; this adds ~0.4 s
        except ImportError as e:
            raise GrounderUnavailable(f"the seq2seq grounder is not available: {e}") from None
        try:
            return Seq2SeqGrounder.load(constrained=name == "seq2seq")
        except (FileNotFoundError, RuntimeError, ValueError) as e:
            raise GrounderUnavailable(str(e)) from None
    if name == "llm":
        from grounding.llm import LLMGrounder  # lazy: `labguard --help` imports factory; this adds ~0.4 s

        try:
            return LLMGrounder.from_env(**opts)
        except ValueError as e:
            raise GrounderUnavailable(str(e)) from None
    raise GrounderUnavailable(f"unknown grounder {name!r}; expected one of: {', '.join(GROUNDERS)}")
