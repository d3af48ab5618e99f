"""Bad input never hangs and never gets past a command: empty, binary, FIFO and device files,
and numeric options out of range (negative, zero, huge, NaN, not an int) all exit 2 with one
`error:` line. Each case runs under a 10 s alarm."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from labguard_cli.main import main

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples"


pytestmark = pytest.mark.usefixtures("ten_seconds")  # tests/conftest.py: a hang fails


@pytest.fixture
def files(tmp_path: Path) -> dict[str, str]:
    (tmp_path / "empty.jsonl").write_bytes(b"")
    (tmp_path / "blank.jsonl").write_bytes(b"\n  \n")
    (tmp_path / "binary.jsonl").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "latin1.jsonl").write_bytes('{"id": "caf\xe9"}\n'.encode("latin-1"))
    os.mkfifo(tmp_path / "fifo")
    return {k: str(tmp_path / k) for k in ("empty.jsonl", "blank.jsonl", "binary.jsonl", "latin1.jsonl", "fifo")}


def _exit2(capsys: pytest.CaptureFixture, argv: list[str], *needles: str) -> str:
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, (argv, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err, err
    for n in needles:
        assert n in err, (n, err)
    return err


@pytest.mark.parametrize("which, why", [("empty.jsonl", "no scenarios"), ("blank.jsonl", "no scenarios"),
                                        ("binary.jsonl", "binary"), ("latin1.jsonl", "not UTF-8"),
                                        ("fifo", "FIFO")])
def test_stress_check_bad_files(capsys: pytest.CaptureFixture, files: dict[str, str], which: str, why: str) -> None:
    err = _exit2(capsys, ["stress", "check", files[which]], why)
    assert "codec" not in err


@pytest.mark.parametrize("which", ["fifo"])
def test_no_input_file_hangs_on_a_fifo_or_device(capsys: pytest.CaptureFixture, files: dict[str, str], which: str) -> None:
    f = files[which]
    spec, state, act = str(EX / "hcl_bleach.jsonl"), str(EX / "lab_state.yaml"), str(EX / "pour_action.json")
    for argv in (["check", f, "--state", state, "--action", act], ["check", spec, "--state", f, "--action", act],
                 ["check", spec, "--state", state, "--action", f], ["verify", f], ["compile", f],
                 ["validate", f], ["check", spec, "--state", "/dev/zero", "--action", act]):
        _exit2(capsys, argv, "not a regular file")


@pytest.mark.parametrize("value", ["-1", "0", "600001", "99999999999999999999", "1.5", "abc"])
def test_equiv_timeout_out_of_range(capsys: pytest.CaptureFixture, value: str) -> None:
    _exit2(capsys, ["equiv", "dest.volume_ml > 1", "dest.volume_ml >= 1", "--timeout-ms", value], "--timeout-ms")


def test_equiv_timeout_in_range_still_works(capsys: pytest.CaptureFixture) -> None:
    assert main(["equiv", "dest.volume_ml > 1", "1 < dest.volume_ml", "--timeout-ms", "1000", "--json"]) == 0


@pytest.mark.parametrize("argv, opt", [
    (["verify", str(EX / "hcl_bleach.jsonl"), "--timeout-ms", "-5"], "--timeout-ms"),
    (["verify", str(EX / "hcl_bleach.jsonl"), "--timeout-ms", "0"], "--timeout-ms"),
    (["bench", "verify", "--seed", "-1"], "--seed"),
    (["bench", "verify", "--repeats", "0"], "--repeats"),
    (["bench", "filter", "--calls", "-1"], "--calls"),
    (["envs", "expert", "--task", "Pick", "--min-rate", "nan"], "--min-rate"),
    (["envs", "expert", "--task", "Pick", "--min-rate", "2"], "--min-rate"),
    (["envs", "expert", "--task", "Pick", "--seed", "-3"], "--seed"),
    (["envs", "record", "--task", "Pick", "--out", "x.npz", "--seed", "-3"], "--seed"),
    (["stress", "generate", "--out", "x.jsonl", "--seed", "-1"], "--seed"),
    (["stress", "generate", "--out", "x.jsonl", "--seed", str(2**40)], "--seed"),
    (["train", "act", "--task", "Toy", "--synthetic", "--kl", "inf"], "--kl"),
    (["train", "act", "--task", "Toy", "--synthetic", "--lr", "nan"], "--lr"),
    (["train", "act", "--task", "Toy", "--synthetic", "--seed", "-1"], "--seed"),
    (["train", "act", "--task", "Toy", "--synthetic", "--steps", "0"], "steps"),
    (["train", "grounder", "--epochs", "-1"], "--epochs"),
    (["eval", "runtime", "--gain", "nan"], "--gain"),
    (["eval", "runtime", "--noise", "-1"], "--noise"),
    (["eval", "runtime", "--seeds", "0"], "seeds"),
    (["eval", "invariance", "--seed", "-1"], "--seed"),
    (["eval", "invariance", "--tol", "nan"], "--tol"),
    (["eval", "stress", "--seeds", "-1"], "--seeds"),
    (["demo", "--episodes", "0"], "--episodes"),
])
def test_numeric_options_are_bounded(capsys: pytest.CaptureFixture, argv: list[str], opt: str) -> None:
    _exit2(capsys, argv, opt)


def test_plans_and_libraries_do_not_hang_or_balloon(capsys: pytest.CaptureFixture, files: dict[str, str]) -> None:
    """`--plan /dev/zero` used to be read whole before the size check; a FIFO hung the
    library loaders."""
    spec = str(EX / "hcl_bleach.jsonl")
    for bad in ("/dev/zero", files["fifo"]):
        _exit2(capsys, ["verify", spec, "--plan", bad], "not a regular file")
    from ir.spec import SpecFileError, load_jsonl
    from semantics.state_io import load_state

    with pytest.raises(SpecFileError, match="FIFO"):
        load_jsonl(files["fifo"])
    with pytest.raises(ValueError, match="FIFO"):
        load_state(files["fifo"])
