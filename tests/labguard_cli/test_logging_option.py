"""`labguard -v` / LABGUARD_LOG_LEVEL: quiet by default, raised on request, a bad level is bad
input (exit 2, one line)."""

from __future__ import annotations

from pathlib import Path

import pytest

from labguard_cli.main import main

EX = Path(__file__).resolve().parents[2] / "examples"
CHECK = ["check", str(EX / "hcl_bleach.jsonl"), "--state", str(EX / "lab_state.yaml"),
         "--action", str(EX / "pour_action.json")]


def test_quiet_by_default_and_verbose_on_request(capfd: pytest.CaptureFixture[str],
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("LABGUARD_LOG_LEVEL", raising=False)
    assert main(CHECK) == 1  # the HCl + bleach pour is blocked
    out, err = capfd.readouterr()
    assert "verdict: BLOCK" in out and err == ""
    assert main(["-v", *CHECK]) == 1
    out, err = capfd.readouterr()
    assert "verdict: BLOCK" in out and "WARNING labguard.shield: block pour" in err
    main(["envs", "list"])  # back to quiet for the tests after this one
    capfd.readouterr()


def test_bad_level_is_bad_input(capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("LABGUARD_LOG_LEVEL", "chatty")
    assert main(["envs", "list"]) == 2
    out, err = capfd.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and "LABGUARD_LOG_LEVEL='chatty'" in err
