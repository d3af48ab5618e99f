"""grounding.described: a declared number term found by the words of its description."""

from __future__ import annotations

from bench.documents import LAB_PATH, lab_signature
from grounding.composer import ComposerGrounder
from grounding.described import described_term
from grounding.vocabulary import LabVocabulary


def _decls():
    return [t.decl for t in LabVocabulary.load(LAB_PATH).terms]


def test_the_description_word_picks_the_term():
    d = described_term("THF is discarded no later than a year after opening.", "time", _decls())
    assert d is not None and d.name == "held.days_since_opened"
    d = described_term("Containers may collect waste for 60 days at most.", "time", _decls())
    assert d is not None and d.name == "dest.days_accumulating"


def test_no_shared_word_no_term():
    assert described_term("Purge the line for more than 5 minutes.", "time", _decls()) is None
    assert described_term("Keep below 5 kPa.", "acidity", _decls()) is None
    assert lab_signature() is not None


def test_grounded_through_the_description():
    g = ComposerGrounder(LabVocabulary.load(LAB_PATH))
    p = g.ground("Dioxane bottles are never kept longer than 6 months after opening.").predicate
    assert p.endswith("held.days_since_opened <= 180")
