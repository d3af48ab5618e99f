"""`labguard ground`, `labguard eval grounding`, `labguard bench-data ...`, `labguard train
grounder`, `labguard bench ground`: the corpus and the grounders (docs/grounding.md)."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import typer

from grounding.factory import GROUNDERS
from labguard_cli.apps import add_group, app, bench_app, eval_app, train_app
from labguard_cli.common import FORCE_OPTION, JSON_OPTION, BadInput, check_out, emit, guarded, read_text_file, write_out

data_app = add_group("bench-data", "LabGuard-Bench, the grounding corpus.")

SPLITS = ("random", "source", "chemistry", "pattern", "documents", "documents-corpus")  # = grounding.benchmark.SPLITS
MAX_RULES = 100_000
EVAL_ALL_GROUNDERS = ("regex", "hybrid", "template", "seq2seq-greedy", "seq2seq")  # --grounder all


def get_grounder(name: str, **opts: Any) -> Any:
    """`grounding.get_grounder`, with an unavailable grounder as bad input (exit 2)."""
    from grounding.factory import GrounderUnavailable  # lazy: the grounders' pydantic/lark stack
    from grounding.factory import get_grounder as make  # lazy: the grounders' pydantic/lark stack

    try:
        return make(name, **opts)
    except GrounderUnavailable as e:
        raise BadInput(str(e)) from None


def _rules_from_file(path: str) -> list[tuple[int, str]]:
    """(line number, rule) for every non-blank, non-comment line."""
    text = read_text_file(path)
    rules = [(n, ln.strip()) for n, ln in enumerate(text.splitlines(), 1)
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not rules:
        raise BadInput(f"{path} holds no rules (one rule per line)")
    if len(rules) > MAX_RULES:
        raise BadInput(f"{path} holds {len(rules)} rules, over the {MAX_RULES} limit")
    return rules


def ground_all(g: Any, rules: list[str]) -> list[Any]:
    """One `grounding.base.GroundingResult` per rule: a rule that fails or abstains gets a
    result with the reason, the others are grounded as usual."""
    from grounding.base import Abstention, GroundingResult  # lazy: the grounders' pydantic/lark stack

    if hasattr(g, "ground_results") and getattr(g, "name", "") == "hybrid":
        return g.ground_results(rules)
    try:
        return [GroundingResult(s) for s in g.ground_batch(rules, progress=len(rules) > 20)]
    except ValueError:  # one rule failed: ground one by one so the others still come out
        out = []
        for r in rules:
            try:
                out.append(GroundingResult(g.ground(r)))
            except Abstention as e:
                out.append(GroundingResult(None, str(e), abstained=True))
            except ValueError as e:
                out.append(GroundingResult(None, f"error: {e}"))
        return out


def _lab_vocabulary(path: str) -> Any:
    from grounding.vocabulary import LabVocabulary  # lazy: the grounders' pydantic/lark stack

    try:
        return LabVocabulary.load(path)
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: {e}") from None
    except Exception as e:  # yaml errors and the like
        raise BadInput(f"{path}: cannot parse ({type(e).__name__}): {e}") from None


# the llm grounder's endpoint (its own defaults: LABGUARD_LLM_URL, LABGUARD_LLM_MODEL)
_URL_OPTION = typer.Option(None, "--url", help="llm: OpenAI-compatible base URL (or LABGUARD_LLM_URL)")
_MODEL_OPTION = typer.Option(None, "--model", help="llm: model name (or LABGUARD_LLM_MODEL)")


def _llm_options(url: str | None, model: str | None) -> dict[str, Any]:
    """The llm grounder's options from `--url`, `--model` (only those given)."""
    return {k: v for k, v in (("url", url), ("model", model)) if v}


def _grounder_options(lab: str | None, url: str | None, model: str | None) -> dict[str, Any]:
    """`get_grounder` keyword options from `--lab`, `--url`, `--model` (only those given)."""
    opts = _llm_options(url, model)
    if lab:
        opts["lab"] = _lab_vocabulary(lab)
    return opts


def _record(line: int, rule: str, res: Any, numbered: bool) -> dict[str, Any]:
    """One output record; a rule left ungrounded also carries its text (and line number)."""
    rec = res.to_dict()
    if res.spec is None:
        rec = {"text": rule, **({"line": line} if numbered else {}), **rec}
    return rec


@app.command("ground")
@guarded
def ground_cmd(
    text: str = typer.Argument(None, help="one rule in natural language"),
    file: str = typer.Option(None, "--file", help="rules, one per line"),
    grounder: str = typer.Option("hybrid", "--grounder",
                                 help="hybrid (the composer) | template | regex | seq2seq | seq2seq-greedy | llm"),
    lab: str = typer.Option(None, "--lab", help="lab config whose extra_terms, zones and devices join the vocabulary"),
    out: str = typer.Option(None, "--out", help="write the grounded specs here (.jsonl; failed rules are left out)"),
    force: bool = FORCE_OPTION,
    url: str = _URL_OPTION,
    model: str = _MODEL_OPTION,
    as_json: bool = JSON_OPTION,
) -> int:
    """Ground rule text into LabGuard-IR spec(s). A rule the grounder cannot express gives
    {"spec": null, "reason": "not expressible: ..."}; a rule that fails gives its error
    record. Exit 1 when any rule was not grounded (failed or abstained)."""
    if (text is None) == (file is None):
        raise BadInput("give exactly one of TEXT or --file")
    lines = [(0, text)] if text is not None else _rules_from_file(file)
    check_out(out, force)
    g = get_grounder(grounder, **_grounder_options(lab, url, model))
    results = ground_all(g, [r for _, r in lines])
    records = [_record(n, rule, res, numbered=file is not None) for (n, rule), res in zip(lines, results, strict=True)]
    if out:
        write_out(out, "".join(json.dumps(r, ensure_ascii=False) + "\n" for r, res in zip(records, results, strict=True)
                               if res.spec is not None), force)
    if text is not None:
        emit(records[0], as_json)
    else:
        emit(records, as_json, lambda d: "\n".join(json.dumps(x, ensure_ascii=False) for x in d))
    return 0 if all(r.spec is not None for r in results) else 1


@eval_app.command("grounding")
@guarded
def eval_grounding_cmd(
    grounder: str = typer.Option("hybrid", "--grounder",
                                 help="regex | hybrid | template | seq2seq | seq2seq-greedy | llm | all | comma list"),
    split: str = typer.Option("source", "--split", help="random | source | chemistry (in-distribution) | pattern "
                              "(held-out phrasing families, 5 folds) | documents (hand-written tier's test part; train on "
                              "corpus + tier train) | documents-corpus (same test, corpus training only) | "
                              "all | comma list"),
    minilm: bool = typer.Option(True, "--minilm/--no-minilm", help="template: add MiniLM sentence embeddings"),
    lab: str = typer.Option(None, "--lab", help="hybrid: lab config whose vocabulary the composer uses "
                            "(default for the documents splits: the tier's own lab)"),
    train_size: int = typer.Option(0, "--train-size", min=0, help="size control: cut each fold's training part "
                                   "to N examples (0: all), --train-repeats random draws"),
    train_repeats: int = typer.Option(3, "--train-repeats", min=1, max=10, help="draws per fold with --train-size"),
    markdown: str = typer.Option(None, "--markdown", help="write the markdown tables to this file"),
    force: bool = FORCE_OPTION,
    url: str = _URL_OPTION,
    model: str = _MODEL_OPTION,
    as_json: bool = JSON_OPTION,
) -> int:
    """Train per fold, ground the held-out rules, score them (paper's table, mean ± std over folds)."""
    from grounding.benchmark import evaluate, markdown_table  # lazy: the grounders' numpy/torch stack

    check_out(markdown, force, "--markdown")
    names = _choices(grounder, EVAL_ALL_GROUNDERS, tuple(GROUNDERS), "grounder")
    splits = _choices(split, SPLITS, SPLITS, "split")
    reports = []
    for s in splits:
        for n in names:
            opts = _eval_options(n, s, minilm, lab, url, model)
            try:
                reports.append(evaluate(n, s, train_size=train_size, train_repeats=train_repeats, **opts))
            except ValueError as e:
                if train_size:
                    raise BadInput(str(e)) from None
                raise
    for r in reports:
        r.pop("per_type_scores", None)
    md = markdown_table(reports)
    if markdown:
        write_out(markdown, _markdown_report(reports, md), force, "--markdown")
    emit(reports if len(reports) > 1 else reports[0], as_json, lambda _: md)
    return 0


def _choices(value: str, every: tuple[str, ...], known: tuple[str, ...], what: str) -> list[str]:
    """A comma list (or `all`) of names, each one of `known`; BadInput names the first unknown one."""
    chosen = list(every) if value == "all" else value.split(",")
    for c in chosen:
        if c not in known:
            raise BadInput(f"unknown {what} {c!r}; expected one of: {', '.join(known)}, all")
    return chosen


def _eval_options(name: str, split: str, minilm: bool, lab: str | None, url: str | None,
                  model: str | None) -> dict[str, Any]:
    """`grounding.benchmark.evaluate` options for one grounder on one split."""
    opts: dict[str, Any] = {}
    if name == "template":
        from grounding.features import minilm_available  # lazy: probes sentence-transformers

        opts["use_minilm"] = minilm and minilm_available()
    if name == "hybrid" and (lab or split.startswith("documents")):
        from bench.documents import LAB_PATH  # lazy: pydantic models (CLI start-up)

        opts["lab"] = _lab_vocabulary(lab or str(LAB_PATH))  # the lab whose declared terms it scores under
    if name == "llm":
        opts.update(_llm_options(url, model))
    return opts


def _markdown_report(reports: list[dict[str, Any]], table: str) -> str:
    """The --markdown file: the summary table, then each report's per-type table and notes."""
    from grounding.benchmark import per_type_table  # lazy: the grounders' numpy/torch stack

    parts = ["# LabGuard-Bench grounding results", "", table, ""]
    for r in reports:
        c, m = r["counts"], r["mean"]
        parts += [f"## {r['grounder']} / {r['split']}: per constraint type", "", per_type_table(r), "",
                  f"Relations of predicted to gold predicates: {json.dumps(r['relations'])}; "
                  f"of {r['em_misses']} exact-match misses, {r['em_misses_equivalent']} are Z3-equivalent. "
                  f"Rules {c['n']}, answered {c['n_answered']}, abstained "
                  f"{c['n_abstained']}, gold expressible {c['n_expressible']}; "
                  f"severity acc {m['severity_acc']:.1f}, intervention acc "
                  f"{m.get('intervention_acc', 0):.1f}; test-to-train similarity "
                  f"{json.dumps(r['similarity'])}.", ""]
    return "\n".join(parts)


@data_app.command("stats")
@guarded
def stats_cmd(as_json: bool = JSON_OPTION) -> int:
    """Counts of the corpus per constraint type, source family and difficulty."""
    from bench.corpus import load_corpus, stats  # lazy: corpus models: pydantic, lark

    st = stats(load_corpus())

    def human(s: dict) -> str:
        lines = [f"examples {s['examples']}  seeds {s['seeds']}  paraphrases/seed "
                 f"{s['paraphrases_per_seed']['min']}-{s['paraphrases_per_seed']['max']}"]
        for key in ("by_type", "by_source", "by_difficulty"):
            lines.append(key.replace("_", " ") + ":")
            lines += [f"  {k:28s} {v}" for k, v in s[key].items()]
        return "\n".join(lines)

    emit(st, as_json, human)
    return 0


@data_app.command("build")
@guarded
def build_cmd(check: bool = typer.Option(False, "--check", help="only check the shipped corpus is current"),
              as_json: bool = JSON_OPTION) -> int:
    """Regenerate bench/data/corpus.jsonl from the seed tables (deterministic)."""
    from bench.build import CORPUS_PATH, build_examples, render_jsonl  # lazy: corpus models: pydantic, lark

    text = render_jsonl(build_examples())
    if check:
        same = CORPUS_PATH.read_text(encoding="utf-8") == text
        emit({"up_to_date": same}, as_json, "corpus is up to date" if same else "corpus differs from the seeds")
        return 0 if same else 1
    write_out(CORPUS_PATH, text, force=True)  # the shipped corpus, regenerated in place
    emit({"examples": text.count("\n"), "path": str(CORPUS_PATH)}, as_json)
    return 0


@data_app.command("validate")
@guarded
def validate_corpus_cmd(as_json: bool = JSON_OPTION) -> int:
    """Validate and compile every gold spec of the corpus (exit 1 on any failure)."""
    from bench.corpus import load_corpus  # lazy: corpus models: pydantic, lark
    from ir.spec import SpecValidationError, validate_spec  # lazy: pydantic, lark
    from shield.compiler import compile_spec  # lazy: the shield's numpy/pydantic stack

    bad: list[dict[str, str]] = []
    examples = load_corpus()
    for e in examples:
        try:
            validate_spec(e.to_spec())
            compile_spec(e.to_spec())
        except (SpecValidationError, ValueError) as err:
            bad.append({"id": e.id, "error": str(err)})
    out = {"examples": len(examples), "invalid": len(bad), "compiled": True, "errors": bad[:50]}
    emit(out, as_json, lambda o: f"{o['examples']} examples, {o['invalid']} invalid"
         + "".join(f"\n  {x['id']}: {x['error']}" for x in o["errors"]))
    return 1 if bad else 0


@train_app.command("grounder")
@guarded
def train_cmd(
    grounder: str = typer.Option("template", "--grounder", help="template | seq2seq"),
    minilm: bool = typer.Option(True, "--minilm/--no-minilm", help="template: add MiniLM sentence embeddings"),
    epochs: int = typer.Option(0, "--epochs", min=0, max=10_000,
                               help="override the default number of epochs (0: the default)"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Train a grounder on the whole corpus and write its weights to grounding/models/."""
    from bench.corpus import load_corpus  # lazy: corpus models: pydantic, lark

    examples = load_corpus()
    t0 = time.perf_counter()
    if grounder == "hybrid":
        raise BadInput("the hybrid grounder (the composer) has no weights to train; the learned-heads "
                       "grounder is `--grounder template`")
    if grounder == "template":
        from grounding.features import minilm_available  # lazy: probes sentence-transformers
        from grounding.hybrid import HybridGrounder  # lazy: torch, sentence-transformers

        g = HybridGrounder.train(examples, use_minilm=minilm and minilm_available(), epochs=epochs or None)
        path = g.save()
    elif grounder == "seq2seq":
        from grounding.seq2seq import Seq2SeqGrounder  # lazy: torch

        g = Seq2SeqGrounder.train(examples, epochs=epochs or None)
        path = g.save()
    else:
        raise BadInput(f"cannot train {grounder!r}; expected template or seq2seq")
    out = {"grounder": grounder, "examples": len(examples), "seconds": round(time.perf_counter() - t0, 1),
           "weights": str(path), "bytes": Path(path).stat().st_size}
    emit(out, as_json, lambda o: f"trained {o['grounder']} on {o['examples']} examples in {o['seconds']} s "
                                 f"-> {o['weights']} ({o['bytes']} bytes)")
    return 0


@bench_app.command("ground")
@guarded
def bench_ground_cmd(
    grounder: str = typer.Option("hybrid", "--grounder", help="regex | hybrid | template | seq2seq | seq2seq-greedy"),
    repeat: int = typer.Option(3, "--repeat", min=1, max=50, help="passes over the corpus"),
    source: str = typer.Option("corpus", "--source", help="corpus (the 844 corpus rules) | documents (the documents "
                               "tier's train part: long rules, grounded with its lab)"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Grounding throughput in rules per second over the corpus texts, or the documents tier's
    train part (`--source documents`), batched and one at a time; every pass with cold memo caches."""
    from grounding.memo import clear as clear_memos  # lazy: the grounders' pydantic/lark stack

    texts, opts = _bench_texts(source, grounder)
    g = get_grounder(grounder, **opts)
    run = (lambda ts: ground_all(g, ts)) if grounder == "hybrid" else g.ground_batch
    run(texts[:8])  # warm-up (model load, caches excluded below)
    feat = getattr(g, "featurizer", None)

    def cold() -> None:  # every pass grounds text it has not seen: no cache hits are timed
        clear_memos()
        if feat is not None:
            feat._cache.clear()

    batch_rates, single_rates = [], []
    for _ in range(repeat):
        cold()
        t0 = time.perf_counter()
        run(texts)
        batch_rates.append(len(texts) / (time.perf_counter() - t0))
    sample = texts[:100]
    cold()
    t0 = time.perf_counter()
    for t in sample:
        run([t])
    single_rates.append(len(sample) / (time.perf_counter() - t0))
    out = {"grounder": grounder, "rules": len(texts), "repeat": repeat,
           "batch_rules_per_s": round(max(batch_rates), 1), "batch_rules_per_s_median": round(sorted(batch_rates)[len(batch_rates) // 2], 1),
           "single_rules_per_s": round(single_rates[0], 1)}
    if source != "corpus":
        out = {"source": source, **out}
    emit(out, as_json, lambda o: f"{o['grounder']}{' (' + source + ')' if source != 'corpus' else ''}: "
                                 f"{o['batch_rules_per_s']} rules/s batched "
                                 f"(median {o['batch_rules_per_s_median']}), {o['single_rules_per_s']} rules/s one at a time")
    return 0


def _bench_texts(source: str, grounder: str) -> tuple[list[str], dict[str, Any]]:
    """`labguard bench ground`'s rule texts and grounder options for `--source`: the corpus,
    or the documents tier's train part (never its test part) with the tier's lab (hybrid only)."""
    if source == "corpus":
        from bench.corpus import load_corpus  # lazy: corpus models: pydantic, lark

        return [e.text for e in load_corpus()], {}
    if source == "documents":
        from bench.documents import LAB_PATH, load_documents  # lazy: corpus models: pydantic, lark

        return [r.text for r in load_documents("train")], ({"lab": _lab_vocabulary(str(LAB_PATH))} if grounder == "hybrid" else {})
    raise BadInput(f"unknown --source {source!r}; expected corpus or documents")
