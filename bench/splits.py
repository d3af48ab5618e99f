"""The corpus splits: random 80/20, source-held-out (4 folds), chemistry-held-out.

- random: examples shuffled with a fixed seed, 20% test (paraphrases of one seed may sit on
  both sides: the paper's in-distribution setting).
- source: one fold per source family; every seed of the held-out family (with all its
  paraphrases) is test, the other three families train.
- chemistry: every seed whose gold mentions hydrochloric acid (7647-01-0) is test.
- pattern (5 folds): the phrasing patterns of bench/seeds/phrasings.py grouped into families
  (patterns whose masked texts share a frame: TF-IDF cosine >= 0.4 over word 1-3 grams, or
  the same first three words); each fold holds out whole families. Training drops every
  example of a seed that has a test example (its paraphrases carry the same gold) and every
  example with a masked sentence skeleton (bench.skeleton) that a test text has. Hand-written
  texts (no pattern) form one family per seed; GHS lead sentences one family.
The random, source and chemistry splits are in-distribution (their test texts reuse
training sentence patterns); pattern is the held-out-phrasing split.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass
from functools import lru_cache

from bench.corpus import Example
from bench.seeds.phrasings import PHRASINGS
from bench.skeleton import skeletons
from ir.enums import SourceFamily

SPLITS = ("random", "source", "chemistry", "pattern")
PATTERN_FOLDS = 5
FAMILY_COSINE = 0.4
RANDOM_SEED = 20240601
HELD_OUT_CAS = "7647-01-0"  # hydrochloric acid


@dataclass(frozen=True)
class Fold:
    name: str
    train: tuple[Example, ...]
    test: tuple[Example, ...]


def random_split(examples: list[Example], test_fraction: float = 0.2, seed: int = RANDOM_SEED) -> list[Fold]:
    order = sorted(examples, key=lambda e: e.id)
    random.Random(seed).shuffle(order)
    n_test = round(len(order) * test_fraction)
    return [Fold("random", tuple(order[n_test:]), tuple(order[:n_test]))]


def source_split(examples: list[Example]) -> list[Fold]:
    return [Fold(f"source:{fam.value}", tuple(e for e in examples if e.source_family != fam),
                 tuple(e for e in examples if e.source_family == fam)) for fam in SourceFamily]


def mentions(example: Example, cas: str) -> bool:
    return cas in example.substances or cas in example.predicate


def chemistry_split(examples: list[Example], cas: str = HELD_OUT_CAS) -> list[Fold]:
    held = {e.seed_id for e in examples if mentions(e, cas)}
    return [Fold(f"chemistry:{cas}", tuple(e for e in examples if e.seed_id not in held),
                 tuple(e for e in examples if e.seed_id in held))]


_SLOT_MASK = {"s0": "<sub>", "S0": "<sub>", "s1": "<sub>", "S1": "<sub>", "n": "<num>", "cmp": "<cmp>", "ctx": "",
              "ctx0": "<act>", "ctx0c": "<act>", "ctx0p": "<act>", "flags": "<slot>", "Flags": "<slot>",
              "steps": "<slot>", "zone": "<slot>", "kind": "<slot>", "material": "<slot>"}


def _masked_pattern(text: str) -> str:
    filled = re.sub(r"\{(\w+)\}", lambda m: f" {_SLOT_MASK[m.group(1)]} ", text).lower()
    return " ".join(re.findall(r"<\w+>|\w+", filled))


@lru_cache(maxsize=1)
def pattern_families() -> dict[str, str]:
    """Pattern id (`TEMPLATE#K`) -> family id (the family's first pattern id, in catalogue order)."""
    from sklearn.feature_extraction.text import TfidfVectorizer

    ids = [f"{t}#{k}" for t, pats in PHRASINGS.items() for k in range(len(pats))]
    texts = [_masked_pattern(p[0]) for pats in PHRASINGS.values() for p in pats]
    x = TfidfVectorizer(ngram_range=(1, 3), token_pattern=r"<\w+>|\b\w+\b").fit_transform(texts)
    sim = (x @ x.T).toarray()
    parent = list(range(len(ids)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(ids)):
        for j in range(i + 1, len(ids)):
            if sim[i, j] >= FAMILY_COSINE or texts[i].split()[:3] == texts[j].split()[:3]:
                a, b = sorted((find(i), find(j)))
                parent[b] = a
    return {pid: ids[find(i)] for i, pid in enumerate(ids)}


def family_of(example: Example) -> str:
    """The phrasing-pattern family of an example's text."""
    if example.pattern is None:
        return f"free:{example.seed_id}"
    if "#" not in example.pattern:
        return example.pattern
    fam = pattern_families().get(example.pattern)
    if fam is None:
        raise ValueError(f"{example.id}: unknown pattern {example.pattern!r}; rebuild the corpus")
    return fam


def _balanced(groups: dict[str, list[Example]], k: int) -> dict[str, int]:
    """Family -> fold: largest family first into the least loaded fold (ties: lowest index)."""
    load = [0] * k
    fold_of: dict[str, int] = {}
    for fam in sorted(groups, key=lambda f: (-len(groups[f]), f)):
        i = min(range(k), key=lambda j: (load[j], j))
        fold_of[fam] = i
        load[i] += len(groups[fam])
    return fold_of


def _held_out(i: int, examples: list[Example], fold_of: dict[str, int], sk: dict[str, frozenset[str]]) -> Fold:
    """Fold i: its families as test; train without their seeds or sentence skeletons."""
    test = [e for e in examples if fold_of[family_of(e)] == i]
    test_seeds = {e.seed_id for e in test}
    test_sk: set[str] = set().union(*(sk[e.id] for e in test)) if test else set()
    train = [e for e in examples if fold_of[family_of(e)] != i and e.seed_id not in test_seeds
             and not sk[e.id] & test_sk]
    return Fold(f"pattern:{i}", tuple(train), tuple(test))


def pattern_split(examples: list[Example], k: int = PATTERN_FOLDS) -> list[Fold]:
    """k folds holding out whole pattern families (see the module docstring)."""
    if any(e.pattern is None and e.template is not None for e in examples):
        raise ValueError("the corpus has templated examples without a pattern id; rebuild it (python -m bench.build)")
    groups: dict[str, list[Example]] = {}
    for e in sorted(examples, key=lambda e: e.id):
        groups.setdefault(family_of(e), []).append(e)
    fold_of = _balanced(groups, k)
    sk = {e.id: skeletons(e.text) for e in examples}
    return [_held_out(i, examples, fold_of, sk) for i in range(k)]


def get_split(name: str, examples: list[Example]) -> list[Fold]:
    """The folds of a split by name (random | source | chemistry | pattern)."""
    if name == "random":
        return random_split(examples)
    if name == "source":
        return source_split(examples)
    if name == "chemistry":
        return chemistry_split(examples)
    if name == "pattern":
        return pattern_split(examples)
    raise ValueError(f"unknown split {name!r}; expected one of: {', '.join(SPLITS)}")
