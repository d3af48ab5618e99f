"""The paper's ablation rows: seq2seq trained without constraints (greedy), + constrained
decoding, beside hybrid, on one split, in `grounding.benchmark`'s table layout. Optional row
`seq2seq-types3`: constrained decoding of the 3 likeliest types, the likeliest sequence wins.

The decoder is trained once per fold; both decodings use that one network, so the two rows
differ only in decoding.
"""

from __future__ import annotations

import json
from enum import Enum
from pathlib import Path
from typing import Optional, Sequence

import typer
from tqdm import tqdm

from bench.corpus import Example, load_corpus
from bench.splits import get_split
from grounding.benchmark import _compile_check, builder, markdown_table, run_fold, summarize
from grounding.seq2seq.grounder import Seq2SeqGrounder
from ir.entry import run_app
from ir.logs import configure_logging, progress_enabled

ROWS = ("seq2seq-greedy", "seq2seq", "hybrid")


def ablation(split: str = "source", folds: Sequence[int] | None = None, rows: Sequence[str] = ROWS,
             examples: list[Example] | None = None, epochs: int | None = None,
             progress: bool = False) -> list[dict]:
    """One report per row (grounding.benchmark.summarize's dict, plus grounder and split);
    `progress`: a tqdm bar over each row's folds (on a terminal only)."""
    examples = examples if examples is not None else load_corpus()
    all_folds = get_split(split, examples)
    chosen = [all_folds[i] for i in folds] if folds is not None else all_folds
    check = _compile_check()
    trained: dict[str, Seq2SeqGrounder] = {}

    def seq2seq(constrained: bool, type_beam: int = 1):  # type: ignore[no-untyped-def]
        def build(train: Sequence[Example]) -> Seq2SeqGrounder:
            key = ",".join(e.id for e in train)
            if key not in trained:
                trained[key] = Seq2SeqGrounder.train(list(train), epochs=epochs)
            return trained[key].with_constraints(constrained, type_beam)
        return build

    builders = {"seq2seq-greedy": seq2seq(False), "seq2seq": seq2seq(True), "seq2seq-types3": seq2seq(True, 3)}
    reports = []
    for row in rows:
        inner = builders.get(row) or builder(row)
        preds: list[dict] = []

        def build(train: Sequence[Example], inner=inner, preds=preds):  # type: ignore[no-untyped-def]
            return _Recording(inner(train), preds)

        folds_bar = tqdm(chosen, desc=f"ablation[{row}]", unit="fold", disable=not progress_enabled(progress))
        results = [run_fold(f, build, check) for f in folds_bar]
        rep = summarize(results)
        rep.update({"grounder": row, "split": split if folds is None else f"{split}[{','.join(map(str, folds))}]"})
        rep["predictions"] = preds
        reports.append(rep)
    return reports


class _Recording:
    """A grounder that also keeps what it predicted (for --dump)."""

    def __init__(self, inner: object, sink: list[dict]) -> None:
        self.inner, self.sink = inner, sink

    def ground_batch(self, texts, ids=None, progress=False):  # type: ignore[no-untyped-def]
        out = self.inner.ground_batch(texts, ids)  # type: ignore[attr-defined]
        self.sink.extend(s.model_dump(mode="json", exclude_none=True) for s in out)
        return out

    def ground(self, text, id=None):  # type: ignore[no-untyped-def]
        """One rule (run_fold's one-by-one fallback after an abstention in a batch)."""
        spec = self.inner.ground(text, id)  # type: ignore[attr-defined]
        self.sink.append(spec.model_dump(mode="json", exclude_none=True))
        return spec


class Split(str, Enum):
    RANDOM = "random"
    SOURCE = "source"
    CHEMISTRY = "chemistry"


app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)


@app.command(help=__doc__)
def run(
    split: Split = typer.Option(Split.SOURCE, "--split", help="the corpus split whose folds are trained and scored"),
    folds: Optional[str] = typer.Option(None, "--folds", help="comma-separated fold indices (default: all)"),
    rows: str = typer.Option(",".join(ROWS), "--rows", help="comma-separated rows (also: seq2seq-types3, or a "
                             "grounding.benchmark grounder name)"),
    epochs: Optional[int] = typer.Option(None, "--epochs", min=1, help="epochs per fold (default: the config's)"),
    as_json: bool = typer.Option(False, "--json", help="one JSON array of the reports"),
    verbose: bool = typer.Option(False, "--verbose", help="log each training epoch (NLL) on stderr"),
    dump: Optional[Path] = typer.Option(None, "--dump", help="write each row's predictions to DIR/<row>.jsonl"),
) -> None:
    configure_logging(1 if verbose else 0)
    try:
        chosen = [int(x) for x in folds.split(",")] if folds else None
    except ValueError:
        raise typer.BadParameter(f"--folds wants comma-separated integers, got {folds!r}") from None
    reports = ablation(split.value, chosen, rows.split(","), epochs=epochs, progress=True)
    if dump:
        dump.mkdir(parents=True, exist_ok=True)
        for r in reports:
            (dump / f"{r['grounder']}.jsonl").write_text(
                "".join(json.dumps(p) + "\n" for p in r["predictions"]), encoding="utf-8")
    for r in reports:
        r.pop("predictions", None)
    if as_json:
        typer.echo(json.dumps([{k: v for k, v in r.items() if k != "per_type"} for r in reports], indent=1))
        return
    typer.echo(markdown_table(reports))
    for r in reports:
        typer.echo(f"{r['grounder']}: relations {r['relations']}; EM misses {r['em_misses']}, "
                   f"of which SMT-equivalent {r['em_misses_equivalent']}")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command on `argv` (default: sys.argv[1:]); returns the exit code."""
    return run_app(app, argv, "python -m grounding.seq2seq.ablation")


if __name__ == "__main__":
    raise SystemExit(main())
