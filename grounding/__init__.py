"""Grounding: natural-language lab rules -> LabGuard-IR specs (docs/grounding.md).

Grounders: `regex_grounder.RegexGrounder` (baseline), `composer.ComposerGrounder` (the
`hybrid` grounder: clause structure + pint quantities + concept lexicon + the lab's
vocabulary; abstains on what the vocabulary cannot express), `hybrid.HybridGrounder` (the
`template` grounder: learned heads + rule-based slots + one of 43 templates),
`seq2seq.Seq2SeqGrounder`, `llm.LLMGrounder`; `evaluate.evaluate(grounder, split)` scores them
on LabGuard-Bench (bench/). `get_grounder(name, lab=None)` returns a ready grounder by name."""

from grounding.factory import GROUNDERS, GrounderUnavailable, get_grounder

__all__ = ["GROUNDERS", "GrounderUnavailable", "get_grounder"]
