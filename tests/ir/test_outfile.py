"""Output files: no overwrite without force, no symlink followed, atomic (ir.outfile), and
the CLI's writers (`schema --out`, `ground --out`, `stress generate --out`) use it."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ir.outfile import OutputError, write_output
from ir.spec import load_jsonl, save_jsonl
from labguard_cli.main import app

EX = Path(__file__).resolve().parents[2] / "examples"


def test_new_existing_forced(tmp_path: Path) -> None:
    p = tmp_path / "o.txt"
    write_output(p, "one")
    assert p.read_text() == "one"
    with pytest.raises(OutputError, match="already exists.*--force"):
        write_output(p, "two")
    assert p.read_text() == "one"
    write_output(p, b"two", force=True)
    assert p.read_text() == "two"
    assert sorted(os.listdir(tmp_path)) == ["o.txt"]  # no temp file left behind


@pytest.mark.parametrize("force", [False, True])
def test_never_through_a_symlink(tmp_path: Path, force: bool) -> None:
    target = tmp_path / "precious.txt"
    target.write_text("keep")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    with pytest.raises(OutputError, match="symbolic link"):
        write_output(link, "clobber", force=force)
    assert target.read_text() == "keep" and link.is_symlink()
    dangling = tmp_path / "dangling.txt"
    dangling.symlink_to(tmp_path / "nowhere.txt")
    with pytest.raises(OutputError, match="symbolic link"):
        write_output(dangling, "x", force=force)
    assert not (tmp_path / "nowhere.txt").exists()


def test_not_a_regular_file_and_a_failed_write_leaves_the_old_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(OutputError, match="not a regular file"):
        write_output(fifo, "x", force=True)  # and no hang
    with pytest.raises(OutputError, match="not a regular file"):
        write_output(tmp_path, "x", force=True)
    p = tmp_path / "o.txt"
    p.write_text("old")
    import ir.outfile as M

    def enospc(*_: object) -> int:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(M.os, "write", enospc)
    with pytest.raises(OutputError, match="No space"):
        write_output(p, "new", force=True)
    monkeypatch.undo()
    assert p.read_text() == "old" and sorted(os.listdir(tmp_path)) == ["fifo", "o.txt"]


def test_save_jsonl_refuses_to_overwrite(tmp_path: Path) -> None:
    specs = load_jsonl(EX / "hcl_bleach.jsonl")
    p = tmp_path / "s.jsonl"
    save_jsonl(specs, p)
    with pytest.raises(OutputError):
        save_jsonl(specs, p)
    save_jsonl(specs, p, force=True)
    assert [s.id for s in load_jsonl(p)] == [s.id for s in specs]


def _cli(*args: object) -> tuple[int, str]:
    r = CliRunner().invoke(app, [str(a) for a in args])
    return r.exit_code, r.stderr


@pytest.mark.parametrize("cmd", [["schema"], ["ground", "Never heat acetone above 40 C.", "--grounder", "regex"],
                                 ["stress", "generate"]], ids=["schema", "ground", "stress-generate"])
def test_cli_writers(tmp_path: Path, cmd: list[str]) -> None:
    out = tmp_path / "out.json"
    out.write_text("precious")
    code, err = _cli(*cmd, "--out", out)
    assert code == 2 and "already exists" in err and "--force" in err and err.count("\n") == 1
    assert out.read_text() == "precious"
    link = tmp_path / "link.json"
    link.symlink_to(out)
    code, err = _cli(*cmd, "--out", link, "--force")
    assert code == 2 and "symbolic link" in err and out.read_text() == "precious"
    code, err = _cli(*cmd, "--out", out, "--force")
    assert code == 0, err
    first = out.read_text().splitlines()[0]
    json.loads(first if cmd[0] != "schema" else out.read_text())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.json", "out.json"]
