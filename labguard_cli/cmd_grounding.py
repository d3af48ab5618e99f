"""`labguard ground`, `labguard eval grounding`, `labguard bench-data ...`, `labguard train
grounder`, `labguard bench ground`: the corpus and the grounders (docs/grounding.md)."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import typer

from labguard_cli.common import JSON_OPTION, BadInput, emit, guarded, read_text_file

from grounding.factory import GROUNDERS
SPLITS = ("random", "source", "chemistry", "pattern", "documents", "documents-corpus")  # = grounding.evaluate.SPLITS
MAX_RULES = 100_000


def get_grounder(name: str, **opts: Any) -> Any:
    """`grounding.get_grounder`, with an unavailable grounder as bad input (exit 2)."""
    from grounding.factory import GrounderUnavailable
    from grounding.factory import get_grounder as make

    try:
        return make(name, **opts)
    except GrounderUnavailable as e:
        raise BadInput(str(e)) from None


def _rules_from_file(path: str) -> list[str]:
    text = read_text_file(path)
    rules = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not rules:
        raise BadInput(f"{path} holds no rules (one rule per line)")
    if len(rules) > MAX_RULES:
        raise BadInput(f"{path} holds {len(rules)} rules, over the {MAX_RULES} limit")
    return rules


def register(app: typer.Typer, eval_app: typer.Typer, bench_app: typer.Typer, train_app: typer.Typer,
             **_: typer.Typer) -> None:
    data_app = typer.Typer(help="LabGuard-Bench, the grounding corpus.", no_args_is_help=True)
    app.add_typer(data_app, name="bench-data")

    @app.command("ground")
    @guarded
    def ground_cmd(
        text: str = typer.Argument(None, help="one rule in natural language"),
        file: str = typer.Option(None, "--file", help="rules, one per line"),
        grounder: str = typer.Option("hybrid", "--grounder", help="regex | hybrid | seq2seq | seq2seq-greedy | llm"),
        out: str = typer.Option(None, "--out", help="write the specs here (.jsonl)"),
        url: str = typer.Option(None, "--url", help="llm: OpenAI-compatible base URL (or LABGUARD_LLM_URL)"),
        model: str = typer.Option(None, "--model", help="llm: model name (or LABGUARD_LLM_MODEL)"),
        as_json: bool = JSON_OPTION,
    ) -> int:
        """Ground rule text into LabGuard-IR spec(s)."""
        if (text is None) == (file is None):
            raise BadInput("give exactly one of TEXT or --file")
        rules = [text] if text is not None else _rules_from_file(file)
        g = get_grounder(grounder, **({"url": url} if url else {}), **({"model": model} if model else {}))
        specs = g.ground_batch(rules, progress=len(rules) > 20 and not as_json)
        dumped = [s.model_dump(mode="json", exclude_none=True) for s in specs]
        if out:
            Path(out).write_text("".join(json.dumps(d, ensure_ascii=False) + "\n" for d in dumped), encoding="utf-8")
        if text is not None:
            emit(dumped[0], as_json)
        else:
            emit(dumped, as_json, lambda d: "\n".join(json.dumps(x, ensure_ascii=False) for x in d))
        return 0

    @eval_app.command("grounding")
    @guarded
    def eval_grounding_cmd(
        grounder: str = typer.Option("hybrid", "--grounder", help="regex | hybrid | seq2seq | seq2seq-greedy | llm | all"),
        split: str = typer.Option("source", "--split", help="random | source | chemistry (in-distribution) | pattern "
                                  "(held-out phrasing families, 5 folds) | documents (hand-written tier's test part; train on "
                                  "corpus + tier train) | documents-corpus (same test, corpus training only) | "
                                  "all | comma list"),
        minilm: bool = typer.Option(True, "--minilm/--no-minilm", help="hybrid: add MiniLM sentence embeddings"),
        train_size: int = typer.Option(0, "--train-size", min=0, help="size control: cut each fold's training part "
                                       "to N examples (0: all), --train-repeats random draws"),
        train_repeats: int = typer.Option(3, "--train-repeats", min=1, max=10, help="draws per fold with --train-size"),
        markdown: str = typer.Option(None, "--markdown", help="write the markdown tables to this file"),
        url: str = typer.Option(None, "--url", help="llm: OpenAI-compatible base URL"),
        model: str = typer.Option(None, "--model", help="llm: model name"),
        as_json: bool = JSON_OPTION,
    ) -> int:
        """Train per fold, ground the held-out rules, score them (paper's table, mean ± std over folds)."""
        from grounding.evaluate import evaluate, markdown_table, per_type_table
        from grounding.features import minilm_available

        names = ["regex", "hybrid", "seq2seq-greedy", "seq2seq"] if grounder == "all" else grounder.split(",")
        splits = list(SPLITS) if split == "all" else split.split(",")
        for n in names:
            if n not in GROUNDERS:
                raise BadInput(f"unknown grounder {n!r}; expected one of: {', '.join(GROUNDERS)}, all")
        for s in splits:
            if s not in SPLITS:
                raise BadInput(f"unknown split {s!r}; expected one of: {', '.join(SPLITS)}, all")
        reports = []
        for s in splits:
            for n in names:
                opts: dict[str, Any] = {}
                if n == "hybrid":
                    opts["use_minilm"] = minilm and minilm_available()
                if n == "llm":
                    opts.update({k: v for k, v in (("url", url), ("model", model)) if v})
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
            parts = ["# LabGuard-Bench grounding results", "", md, ""]
            for r in reports:
                parts += [f"## {r['grounder']} / {r['split']}: per constraint type", "", per_type_table(r), "",
                          f"Relations of predicted to gold predicates: {json.dumps(r['relations'])}; "
                          f"of {r['em_misses']} exact-match misses, {r['em_misses_equivalent']} are Z3-equivalent. "
                          f"Rules {r['counts']['n']}, answered {r['counts']['n_answered']}, abstained "
                          f"{r['counts']['n_abstained']}, gold expressible {r['counts']['n_expressible']}; "
                          f"severity acc {r['mean']['severity_acc']:.1f}, intervention acc "
                          f"{r['mean'].get('intervention_acc', 0):.1f}; test-to-train similarity "
                          f"{json.dumps(r['similarity'])}.", ""]
            Path(markdown).write_text("\n".join(parts), encoding="utf-8")
        emit(reports if len(reports) > 1 else reports[0], as_json, lambda _: md)
        return 0

    @data_app.command("stats")
    @guarded
    def stats_cmd(as_json: bool = JSON_OPTION) -> int:
        """Counts of the corpus per constraint type, source family and difficulty."""
        from bench.corpus import load_corpus, stats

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
        from bench.build import CORPUS_PATH, build_examples, render_jsonl

        text = render_jsonl(build_examples())
        if check:
            same = CORPUS_PATH.read_text(encoding="utf-8") == text
            emit({"up_to_date": same}, as_json, "corpus is up to date" if same else "corpus differs from the seeds")
            return 0 if same else 1
        CORPUS_PATH.write_text(text, encoding="utf-8")
        emit({"examples": text.count("\n"), "path": str(CORPUS_PATH)}, as_json)
        return 0

    @data_app.command("validate")
    @guarded
    def validate_corpus_cmd(as_json: bool = JSON_OPTION) -> int:
        """Validate and compile every gold spec of the corpus (exit 1 on any failure)."""
        from bench.corpus import load_corpus
        from ir.spec import SpecValidationError, validate_spec

        try:
            from shield.compiler import compile_spec
        except ImportError:
            compile_spec = None
        bad: list[dict[str, str]] = []
        examples = load_corpus()
        for e in examples:
            try:
                validate_spec(e.to_spec())
                if compile_spec is not None:
                    compile_spec(e.to_spec())
            except (SpecValidationError, ValueError) as err:
                bad.append({"id": e.id, "error": str(err)})
        out = {"examples": len(examples), "invalid": len(bad), "compiled": compile_spec is not None, "errors": bad[:50]}
        emit(out, as_json, lambda o: f"{o['examples']} examples, {o['invalid']} invalid"
             + "".join(f"\n  {x['id']}: {x['error']}" for x in o["errors"]))
        return 1 if bad else 0

    @train_app.command("grounder")
    @guarded
    def train_cmd(
        grounder: str = typer.Option("hybrid", "--grounder", help="hybrid | seq2seq"),
        minilm: bool = typer.Option(True, "--minilm/--no-minilm", help="hybrid: add MiniLM sentence embeddings"),
        epochs: int = typer.Option(0, "--epochs", help="override the default number of epochs"),
        as_json: bool = JSON_OPTION,
    ) -> int:
        """Train a grounder on the whole corpus and write its weights to grounding/models/."""
        from bench.corpus import load_corpus

        examples = load_corpus()
        t0 = time.perf_counter()
        if grounder == "hybrid":
            from grounding.features import minilm_available
            from grounding.hybrid import HybridGrounder

            g = HybridGrounder.train(examples, use_minilm=minilm and minilm_available(), epochs=epochs or None)
            path = g.save()
        elif grounder == "seq2seq":
            from grounding.seq2seq import Seq2SeqGrounder

            g = Seq2SeqGrounder.train(examples, epochs=epochs or None)
            path = g.save()
        else:
            raise BadInput(f"cannot train {grounder!r}; expected hybrid or seq2seq")
        out = {"grounder": grounder, "examples": len(examples), "seconds": round(time.perf_counter() - t0, 1),
               "weights": str(path), "bytes": Path(path).stat().st_size}
        emit(out, as_json, lambda o: f"trained {o['grounder']} on {o['examples']} examples in {o['seconds']} s "
                                     f"-> {o['weights']} ({o['bytes']} bytes)")
        return 0

    @bench_app.command("ground")
    @guarded
    def bench_ground_cmd(
        grounder: str = typer.Option("hybrid", "--grounder", help="regex | hybrid | seq2seq | seq2seq-greedy"),
        repeat: int = typer.Option(3, "--repeat", min=1, max=50, help="passes over the corpus"),
        as_json: bool = JSON_OPTION,
    ) -> int:
        """Grounding throughput in rules per second over the corpus texts (batch and one-by-one)."""
        from bench.corpus import load_corpus

        texts = [e.text for e in load_corpus()]
        g = get_grounder(grounder)
        g.ground_batch(texts[:8])  # warm-up (model load, caches excluded below)
        feat = getattr(g, "featurizer", None)
        batch_rates, single_rates = [], []
        for _ in range(repeat):
            if feat is not None:
                feat._cache.clear()
            t0 = time.perf_counter()
            g.ground_batch(texts)
            batch_rates.append(len(texts) / (time.perf_counter() - t0))
        sample = texts[:100]
        if feat is not None:
            feat._cache.clear()
        t0 = time.perf_counter()
        for t in sample:
            g.ground(t)
        single_rates.append(len(sample) / (time.perf_counter() - t0))
        out = {"grounder": grounder, "rules": len(texts), "repeat": repeat,
               "batch_rules_per_s": round(max(batch_rates), 1), "batch_rules_per_s_median": round(sorted(batch_rates)[len(batch_rates) // 2], 1),
               "single_rules_per_s": round(single_rates[0], 1)}
        emit(out, as_json, lambda o: f"{o['grounder']}: {o['batch_rules_per_s']} rules/s batched "
                                     f"(median {o['batch_rules_per_s_median']}), {o['single_rules_per_s']} rules/s one at a time")
        return 0
