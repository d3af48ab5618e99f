"""`python -m grounding.seq2seq.train` / `.ablation` are typer apps: help, and bad options exit 2
before any training."""

from __future__ import annotations

from grounding.seq2seq import ablation, train


def test_help_and_bad_options(capsys) -> None:  # type: ignore[no-untyped-def]
    assert train.main(["--help"]) == 0 and "--max-seconds" in capsys.readouterr().out
    assert ablation.main(["--help"]) == 0 and "--dump" in capsys.readouterr().out
    assert train.main(["--epochs", "0"]) == 2
    assert ablation.main(["--split", "pattern"]) == 2  # the ablation's splits: random, source, chemistry
    assert ablation.main(["--folds", "one"]) == 2
    assert "--folds wants comma-separated integers" in capsys.readouterr().err
