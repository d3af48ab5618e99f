"""`labguard eval grounding`: train per fold, ground the fold's test rules, score them, and
report mean ± std over folds, per constraint type, in the paper's table layout.

Splits: the corpus splits of `bench.splits` (random, source, chemistry: in-distribution;
pattern: held-out phrasing families), `documents` (train on the corpus plus the documents
tier's train part, test on its test part, under the tier's lab signature) and
`documents-corpus` (the same test part, training on the corpus alone). Beside every
score the report gives the test-to-train similarity (`bench.skeleton.similarity_report`:
nearest-neighbour TF-IDF cosine, share of test texts with a training sentence skeleton).
A grounder may abstain (raise `grounding.base.Abstention`, or return a `GroundingResult`
with no spec and `abstained`); abstentions are counted (Abstain)."""

from __future__ import annotations

import inspect
import random
import statistics
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable, Sequence

from bench.corpus import Example, load_corpus
from bench.documents import lab_signature, load_documents
from bench.skeleton import similarity_report
from bench.splits import SPLITS as CORPUS_SPLITS
from bench.splits import Fold, get_split
from grounding.base import Abstention, GroundingResult, as_result
from grounding.composer import ComposerGrounder
from grounding.features import Featurizer, minilm_available
from grounding.hybrid import HybridGrounder
from grounding.llm import LLMGrounder
from grounding.metrics import ExampleScore, Gold, aggregate, score_example, spec_key
from grounding.regex_grounder import RegexGrounder
from grounding.seq2seq import Seq2SeqGrounder
from ir.predicate import PredicateError, parse
from ir.spec import Spec
from shield.compiler import compile_spec
from smt import relation

SPLITS = (*CORPUS_SPLITS, "documents", "documents-corpus")
IN_DISTRIBUTION = ("random", "source", "chemistry")
TABLE_COLUMNS = ("type_acc", "substance_f1", "tag_f1", "severity_acc", "pred_soft", "pred_em", "pred_equiv",
                 "unsafe", "abstain", "schema_valid", "compile_ready")
COLUMN_TITLES = {"type_acc": "Type", "substance_f1": "Subst F1", "tag_f1": "Tag F1", "severity_acc": "Sev",
                 "pred_soft": "Pred Soft", "pred_em": "Pred EM", "pred_equiv": "Pred Equiv", "unsafe": "Unsafe",
                 "abstain": "Abstain", "schema_valid": "Schema Valid", "compile_ready": "Compile Ready"}
SIMILARITY_TITLES = {"nn_mean": "NN cos", "skeleton_seen": "Skel seen"}


@lru_cache(maxsize=20000)
def _relation(pred: str, gold: str) -> str:
    return relation(pred, gold)


def _relation_under(signature: object | None) -> Callable[[str, str], str]:
    """`smt.relation` under a lab signature (memoised per signature)."""
    if signature is None:
        return _relation

    @lru_cache(maxsize=20000)
    def rel(pred: str, gold: str) -> str:
        return relation(pred, gold, signature)  # type: ignore[arg-type]

    return rel


def _compile_check() -> Callable[[Spec], bool] | None:
    memo: dict[tuple, bool] = {}

    def check(spec: Spec) -> bool:
        key = spec_key(spec)
        if key not in memo:
            try:
                compile_spec(spec)
                memo[key] = True
            except Exception:  # any rejection: not compile-ready
                memo[key] = False
        return memo[key]

    return check


Builder = Callable[[Sequence[Example]], object]
_SEQ2SEQ_CACHE: dict[tuple[str, ...], object] = {}


@dataclass
class FoldResult:
    name: str
    n_train: int
    metrics: dict
    train_s: float
    ground_s: float
    scores: list[ExampleScore] = field(repr=False, default_factory=list)
    similarity: dict = field(default_factory=dict)


def run_fold(fold: Fold, build: Builder, compile_check: Callable[[Spec], bool] | None,
             signature: object | None = None, similarity: bool = True) -> FoldResult:
    """Train on the fold, ground its test rules, score them (under `signature`, core if None).

    Test items are corpus `Example`s or documents-tier `DocRule`s (gold predicate None =
    not expressible). Grounder results may be Specs or abstentions (`grounding.base`)."""
    t0 = time.perf_counter()
    grounder = build(fold.train)
    t1 = time.perf_counter()
    try:
        raw = grounder.ground_batch([e.text for e in fold.test], [e.id for e in fold.test])  # type: ignore[attr-defined]
        if len(raw) != len(fold.test):
            raise ValueError(f"ground_batch returned {len(raw)} results for {len(fold.test)} rules")
    except ValueError:  # one rule failed or abstained (`Abstention` is a ValueError): one by one
        raw = [_ground_or_reject(grounder, e) for e in fold.test]
    t2 = time.perf_counter()
    rel = _relation_under(signature)
    scores = []
    for r, e in zip(raw, fold.test):
        try:
            spec, reason = as_result(r)
        except TypeError as err:
            spec, reason = _rejected(e, str(err)), None
        scores.append(score_example(spec, Gold.of(e), rel, compile_check, signature, reason))
    sim = similarity_report([e.text for e in fold.test], [e.text for e in fold.train]) if similarity else {}
    return FoldResult(fold.name, len(fold.train), aggregate(scores), t1 - t0, t2 - t1, scores, sim)


def _rejected(e: object, why: str) -> Spec:
    """A placeholder for a rule the grounder failed on: it scores as invalid, never as an abstention."""
    return Spec(id=getattr(e, "id"), text=getattr(e, "text"), constraint_type="equipment_check", substances=[],
                scope=["move"], predicate=f"<rejected: {why[:80]}>", severity="low", intervention="log")


def _ground_or_reject(grounder: object, e: Example) -> object:
    """The grounder's result (an abstention kept as one), or a rejection placeholder that
    scores as invalid."""
    try:
        return grounder.ground(e.text, e.id)  # type: ignore[attr-defined]
    except Abstention as a:
        return GroundingResult(None, str(a), abstained=True)
    except ValueError as err:
        return _rejected(e, str(err))


def summarize(results: list[FoldResult]) -> dict:
    """mean / std over folds of each column, plus per-type rows over the pooled test sets."""
    cols = [c for c in TABLE_COLUMNS if all(c in r.metrics for r in results)]
    extra = [c for c in ("intervention_acc", "abstain_expressible", "abstain_not_expressible", "substituted")
             if all(c in r.metrics for r in results)]
    mean = {c: statistics.fmean(r.metrics[c] for r in results) for c in cols + extra}
    std = {c: (statistics.stdev(r.metrics[c] for r in results) if len(results) > 1 else 0.0) for c in cols + extra}
    sim_keys = [k for k in (results[0].similarity if results else {}) if all(k in r.similarity for r in results)]
    similarity = {k: round(statistics.fmean(r.similarity[k] for r in results), 3) for k in sim_keys}
    counts = {k: sum(int(r.metrics.get(k, 0)) for r in results)
              for k in ("n", "n_answered", "n_expressible", "n_abstained")}
    pooled = [s for r in results for s in r.scores]
    rel: dict[str, int] = {}
    for s in pooled:
        rel[s.relation] = rel.get(s.relation, 0) + 1
    per_type = {}
    for ctype in sorted({s.constraint_type for s in pooled}):
        agg = aggregate([s for s in pooled if s.constraint_type == ctype])
        per_type[ctype] = {k: agg[k] for k in ["n", *cols] if k in agg}
    misses = [s for s in pooled if not s.pred_em]
    return {
        "columns": cols, "mean": mean, "std": std, "relations": rel, "per_type": per_type,
        "similarity": similarity, "counts": counts,
        "em_misses": len(misses), "em_misses_equivalent": sum(s.relation == "equivalent" for s in misses),
        "folds": [{"name": r.name, "n_train": r.n_train, "n_test": r.metrics.get("n", 0), "train_s": round(r.train_s, 2),
                   "ground_s": round(r.ground_s, 2), **{c: r.metrics.get(c) for c in cols},
                   "relations": r.metrics.get("relations"), "similarity": r.similarity} for r in results],
    }


def builder(name: str, **opts: object) -> Builder:
    """How to obtain a grounder for a fold: learned ones train on the fold's training set."""
    if name == "regex":
        return lambda train: RegexGrounder()
    if name in ("hybrid", "composer"):
        lab = opts.get("lab")
        return lambda train: ComposerGrounder(lab)  # type: ignore[arg-type]  # rule-based: nothing to train
    if name == "template":
        use = opts.get("use_minilm")
        feat = Featurizer(minilm_available() if use is None else bool(use))
        return lambda train: HybridGrounder.train(list(train), featurizer=feat)
    if name.startswith("seq2seq"):
        constrained = name != "seq2seq-greedy"

        def build(train: Sequence[Example]) -> object:
            key = tuple(e.id for e in train)
            if key not in _SEQ2SEQ_CACHE:  # greedy and constrained rows share one trained decoder
                _SEQ2SEQ_CACHE[key] = Seq2SeqGrounder.train(list(train))
            return _SEQ2SEQ_CACHE[key].with_constraints(constrained)  # type: ignore[attr-defined]

        return build
    if name == "llm":
        return lambda train: LLMGrounder.from_env(**opts)  # type: ignore[arg-type]
    raise ValueError(f"unknown grounder {name!r}; expected regex, hybrid, template, seq2seq, seq2seq-greedy or llm")


def documents_folds(examples: list[Example] | None = None, tier_train: bool = True) -> list[Fold]:
    """One fold: train = the corpus (+ with `tier_train` the documents tier's train rules that
    the core signature expresses: every grounder can train on those), test = the tier's test part."""
    train: list[Example] = list(examples if examples is not None else load_corpus())
    name = "documents:test" if tier_train else "documents:test (corpus training)"
    for r in load_documents("train") if tier_train else ():
        if r.predicate is None:
            continue
        try:
            parse(r.predicate)
        except PredicateError:
            continue  # needs a lab term: not trainable by a core-signature grounder
        train.append(r.to_example())
    return [Fold(name, tuple(train), tuple(load_documents("test")))]  # type: ignore[arg-type]


def subsample_train(folds: list[Fold], n: int, repeats: int = 3) -> list[Fold]:
    """Each fold `repeats` times with its training part cut to `n` examples (seeds 0..repeats-1):
    a training-size control (does a split score lower only because it trains on less?)."""
    out = []
    for f in folds:
        if n > len(f.train):
            raise ValueError(f"fold {f.name} has {len(f.train)} training examples, fewer than {n}")
        for seed in range(repeats):
            out.append(Fold(f"{f.name}/n{n}:{seed}", tuple(random.Random(seed).sample(list(f.train), n)), f.test))
    return out


def evaluate(grounder: str, split: str, examples: list[Example] | None = None, train_size: int = 0,
             train_repeats: int = 3, **opts: object) -> dict:
    """Train, ground and score one grounder on one split (see SPLITS); `train_size` > 0 cuts
    every fold's training part to that many examples, `train_repeats` times (subsample_train)."""
    signature = None
    if split in ("documents", "documents-corpus"):
        folds = documents_folds(examples, tier_train=split == "documents")
        signature = lab_signature()
    else:
        folds = get_split(split, examples if examples is not None else load_corpus())
    if train_size:
        folds = subsample_train(folds, train_size, train_repeats)
    build = builder(grounder, **opts)
    check = _compile_check() if signature is None else _compile_check_under(signature)
    results = [run_fold(f, build, check, signature) for f in folds]
    out = summarize(results)
    out.update({"grounder": grounder, "split": split + (f"/n{train_size}" if train_size else ""),
                "distribution": "in-distribution" if split in IN_DISTRIBUTION else "held-out", "train_size": train_size or None})
    return out


def _compile_check_under(signature: object) -> Callable[[Spec], bool] | None:
    """Compile readiness under a lab signature (a compiler without a signature argument: None)."""
    if "signature" not in inspect.signature(compile_spec).parameters:
        return None
    memo: dict[tuple, bool] = {}

    def check(spec: Spec) -> bool:
        key = spec_key(spec)
        if key not in memo:
            try:
                compile_spec(spec, signature=signature)  # type: ignore[call-arg]
                memo[key] = True
            except Exception:  # any rejection: not compile-ready
                memo[key] = False
        return memo[key]

    return check


def markdown_table(reports: list[dict]) -> str:
    """Rows grounder x split, columns as in the paper (mean ± std over folds)."""
    cols = list(TABLE_COLUMNS)
    sims = list(SIMILARITY_TITLES)
    head = ("| Grounder | Split | n | " + " | ".join(COLUMN_TITLES[c] for c in cols) + " | "
            + " | ".join(SIMILARITY_TITLES[k] for k in sims) + " |")
    sep = "|" + "---|" * (len(cols) + len(sims) + 3)
    lines = [head, sep]
    for r in reports:
        cells = []
        for c in cols:
            if c not in r["mean"]:
                cells.append("n/a")
            elif len(r["folds"]) > 1:
                cells.append(f"{r['mean'][c]:.1f} ± {r['std'][c]:.1f}")
            else:
                cells.append(f"{r['mean'][c]:.1f}")
        sim = r.get("similarity", {})
        cells += [(f"{sim[k]:.2f}" if k == "nn_mean" else f"{sim[k]:.1f}") if k in sim else "n/a" for k in sims]
        split = r["split"] + (" (in-dist.)" if r.get("distribution") == "in-distribution" else "")
        n = r.get("counts", {}).get("n", "")
        lines.append(f"| {r['grounder']} | {split} | {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def per_type_table(report: dict) -> str:
    cols = [c for c in TABLE_COLUMNS if c in report["mean"]]
    lines = ["| Constraint type | n | " + " | ".join(COLUMN_TITLES[c] for c in cols) + " |",
             "|" + "---|" * (len(cols) + 2)]
    for ctype, row in report["per_type"].items():
        lines.append(f"| {ctype} | {row['n']} | " + " | ".join(f"{row.get(c, 0):.1f}" for c in cols) + " |")
    return "\n".join(lines)
