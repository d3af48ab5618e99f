"""The training-size control of `labguard eval grounding --train-size N`."""

from __future__ import annotations

import pytest

from bench.corpus import load_corpus
from bench.splits import get_split
from grounding.benchmark import subsample_train


def test_subsample_train_is_fixed_and_keeps_the_test_part():
    (f,) = get_split("random", load_corpus())
    a = subsample_train([f], 100, repeats=2)
    b = subsample_train([f], 100, repeats=2)
    assert [x.name for x in a] == ["random/n100:0", "random/n100:1"]
    assert all(len(x.train) == 100 and x.test == f.test for x in a)
    assert [e.id for e in a[0].train] == [e.id for e in b[0].train]
    assert [e.id for e in a[0].train] != [e.id for e in a[1].train]
    assert {e.id for e in a[0].train} <= {e.id for e in f.train}
    with pytest.raises(ValueError):
        subsample_train([f], len(f.train) + 1)
