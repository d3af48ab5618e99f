"""`labguard eval grounding`: train per fold, ground the fold's test rules, score them, and
report mean ± std over folds, per constraint type, in the paper's table layout."""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable, Sequence

from bench.corpus import Example, load_corpus
from bench.splits import Fold, get_split
from grounding.metrics import ExampleScore, aggregate, score_example
from ir.spec import Spec

TABLE_COLUMNS = ("type_acc", "substance_f1", "tag_f1", "pred_soft", "pred_em", "pred_equiv", "schema_valid",
                 "compile_ready")
COLUMN_TITLES = {"type_acc": "Type", "substance_f1": "Subst F1", "tag_f1": "Tag F1", "pred_soft": "Pred Soft",
                 "pred_em": "Pred EM", "pred_equiv": "Pred Equiv", "schema_valid": "Schema Valid",
                 "compile_ready": "Compile Ready"}


@lru_cache(maxsize=20000)
def _relation(pred: str, gold: str) -> str:
    from smt import relation

    return relation(pred, gold)


def _compile_check() -> Callable[[Spec], bool] | None:
    try:
        from shield.compiler import compile_spec
    except ImportError:
        return None

    from grounding.metrics import spec_key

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


def run_fold(fold: Fold, build: Builder, compile_check: Callable[[Spec], bool] | None) -> FoldResult:
    t0 = time.perf_counter()
    grounder = build(fold.train)
    t1 = time.perf_counter()
    try:
        preds = grounder.ground_batch([e.text for e in fold.test], [e.id for e in fold.test])  # type: ignore[attr-defined]
    except ValueError:  # one rule failed (e.g. an llm answer rejected): ground one by one
        preds = [_ground_or_reject(grounder, e) for e in fold.test]
    t2 = time.perf_counter()
    scores = [score_example(p, e.to_spec(), _relation, compile_check) for p, e in zip(preds, fold.test)]
    return FoldResult(fold.name, len(fold.train), aggregate(scores), t1 - t0, t2 - t1, scores)


def _ground_or_reject(grounder: object, e: Example) -> Spec:
    """The grounder's spec, or a rejection placeholder that scores as invalid."""
    try:
        return grounder.ground(e.text, e.id)  # type: ignore[attr-defined]
    except ValueError as err:
        return Spec(id=e.id, text=e.text, constraint_type="equipment_check", substances=[], scope=["move"],
                    predicate=f"<rejected: {str(err)[:80]}>", severity="low", intervention="log")


def summarize(results: list[FoldResult]) -> dict:
    """mean / std over folds of each column, plus per-type rows over the pooled test sets."""
    cols = [c for c in TABLE_COLUMNS if all(c in r.metrics for r in results)]
    extra = ["severity_acc", "intervention_acc"]
    mean = {c: statistics.fmean(r.metrics[c] for r in results) for c in cols + extra}
    std = {c: (statistics.stdev(r.metrics[c] for r in results) if len(results) > 1 else 0.0) for c in cols + extra}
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
        "em_misses": len(misses), "em_misses_equivalent": sum(s.relation == "equivalent" for s in misses),
        "folds": [{"name": r.name, "n_train": r.n_train, "n_test": r.metrics.get("n", 0), "train_s": round(r.train_s, 2),
                   "ground_s": round(r.ground_s, 2), **{c: r.metrics.get(c) for c in cols},
                   "relations": r.metrics.get("relations")} for r in results],
    }


def builder(name: str, **opts: object) -> Builder:
    """How to obtain a grounder for a fold: learned ones train on the fold's training set."""
    if name == "regex":
        from grounding.regex_grounder import RegexGrounder

        return lambda train: RegexGrounder()
    if name in ("hybrid", "composer"):
        from grounding.composer import ComposerGrounder

        lab = opts.get("lab")
        return lambda train: ComposerGrounder(lab)  # type: ignore[arg-type]  # rule-based: nothing to train
    if name == "template":
        from grounding.features import Featurizer, minilm_available
        from grounding.hybrid import HybridGrounder

        use = opts.get("use_minilm")
        feat = Featurizer(minilm_available() if use is None else bool(use))
        return lambda train: HybridGrounder.train(list(train), featurizer=feat)
    if name.startswith("seq2seq"):
        from grounding.seq2seq import Seq2SeqGrounder

        constrained = name != "seq2seq-greedy"

        def build(train: Sequence[Example]) -> object:
            key = tuple(e.id for e in train)
            if key not in _SEQ2SEQ_CACHE:  # greedy and constrained rows share one trained decoder
                _SEQ2SEQ_CACHE[key] = Seq2SeqGrounder.train(list(train))
            return _SEQ2SEQ_CACHE[key].with_constraints(constrained)  # type: ignore[attr-defined]

        return build
    if name == "llm":
        from grounding.llm import LLMGrounder

        return lambda train: LLMGrounder.from_env(**opts)  # type: ignore[arg-type]
    raise ValueError(f"unknown grounder {name!r}; expected regex, hybrid, template, seq2seq, seq2seq-greedy or llm")


def evaluate(grounder: str, split: str, examples: list[Example] | None = None, **opts: object) -> dict:
    examples = examples if examples is not None else load_corpus()
    folds = get_split(split, examples)
    build = builder(grounder, **opts)
    check = _compile_check()
    results = [run_fold(f, build, check) for f in folds]
    out = summarize(results)
    out.update({"grounder": grounder, "split": split})
    return out


def markdown_table(reports: list[dict]) -> str:
    """Rows grounder x split, columns as in the paper (mean ± std over folds)."""
    cols = list(TABLE_COLUMNS)
    head = "| Grounder | Split | " + " | ".join(COLUMN_TITLES[c] for c in cols) + " |"
    sep = "|" + "---|" * (len(cols) + 2)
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
        lines.append(f"| {r['grounder']} | {r['split']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def per_type_table(report: dict) -> str:
    cols = [c for c in TABLE_COLUMNS if c in report["mean"]]
    lines = ["| Constraint type | n | " + " | ".join(COLUMN_TITLES[c] for c in cols) + " |",
             "|" + "---|" * (len(cols) + 2)]
    for ctype, row in report["per_type"].items():
        lines.append(f"| {ctype} | {row['n']} | " + " | ".join(f"{row.get(c, 0):.1f}" for c in cols) + " |")
    return "\n".join(lines)
