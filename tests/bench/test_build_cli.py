"""`python -m bench.build` is a typer app with the same options (--check, --out)."""

from __future__ import annotations

from pathlib import Path

from bench.build import CORPUS_PATH, main


def test_check_and_out(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["--check"]) == 0 and "up to date" in capsys.readouterr().out
    out = tmp_path / "corpus.jsonl"
    assert main(["--out", str(out)]) == 0
    assert out.read_bytes() == CORPUS_PATH.read_bytes()
    out.write_text("stale\n", encoding="utf-8")
    assert main(["--check", "--out", str(out)]) == 1 and "differs" in capsys.readouterr().out
    assert main(["--no-such-option"]) == 2
