"""`python -m grounding.seq2seq.train`: train the seq2seq grounder on the whole corpus and
write grounding/models/seq2seq.pt (float16 state_dict) + seq2seq.json (config, vocabulary,
training log). Prints one JSON line: examples, epochs, time, final NLL, the weights file."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional, Sequence

import typer

from bench.corpus import load_corpus
from grounding.seq2seq.grounder import MODEL_DIR, MODEL_NAME, Seq2SeqGrounder
from ir.entry import run_app
from ir.logs import configure_logging

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)


@app.command(help=__doc__)
def train(
    epochs: Optional[int] = typer.Option(None, "--epochs", min=1, help="epochs (default: the training config's)"),
    seed: int = typer.Option(0, "--seed"),
    max_seconds: Optional[float] = typer.Option(None, "--max-seconds", help="stop after this much training time"),
    out: Path = typer.Option(MODEL_DIR, "--out", help="folder for <name>.pt and <name>.json"),
    name: str = typer.Option(MODEL_NAME, "--name"),
    verbose: bool = typer.Option(False, "--verbose", help="log one line per epoch (NLL) on stderr"),
) -> None:
    configure_logging(1 if verbose else 0)
    g = Seq2SeqGrounder.train(load_corpus(), seed=seed, epochs=epochs, max_seconds=max_seconds)
    path = g.save(out, name)
    info = {k: g.meta[k] for k in ("n_train", "skipped", "epochs_run", "train_s")}
    info.update({"final_nll": g.meta["loss_history"][-1], "path": str(path), "bytes": path.stat().st_size})
    typer.echo(json.dumps(info))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command on `argv` (default: sys.argv[1:]); returns the exit code."""
    return run_app(app, argv, "python -m grounding.seq2seq.train")


if __name__ == "__main__":
    raise SystemExit(main())
