"""ir.logs: the labguard logger is quiet unless -v or LABGUARD_LOG_LEVEL asks, and a bad level
is an error, not ignored."""

from __future__ import annotations

import logging
import subprocess
import sys

import pytest

from ir.logs import LEVEL_ENV, configure_logging, level_from, progress_enabled


def test_levels_from_verbosity_and_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(LEVEL_ENV, raising=False)
    assert level_from(0) is None and level_from(1) == logging.INFO and level_from(3) == logging.DEBUG
    assert level_from(0, "warning") == logging.WARNING and level_from(0, "15") == 15
    assert level_from(1, "ERROR") == logging.INFO  # -v wins over the environment
    with pytest.raises(ValueError, match="LABGUARD_LOG_LEVEL='loud'"):
        level_from(0, "loud")


def _stderr_of(code: str, env: dict[str, str]) -> str:
    import os

    full = {k: v for k, v in os.environ.items() if k != LEVEL_ENV} | env
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full, timeout=60)
    assert r.returncode == 0, r.stderr
    return r.stderr


LOG_BOTH = ("from ir.logs import configure_logging; import logging, sys; configure_logging(int(sys.argv[1]) "
            "if len(sys.argv) > 1 else 0); l = logging.getLogger('labguard.x'); l.warning('w-note'); l.info('i-note')")


def test_quiet_by_default_and_raised_by_the_environment() -> None:
    assert _stderr_of(LOG_BOTH, {}) == ""  # not even warnings: no last-resort handler output
    out = _stderr_of(LOG_BOTH, {LEVEL_ENV: "INFO"})
    assert "WARNING labguard.x: w-note" in out and "INFO labguard.x: i-note" in out
    out = _stderr_of(LOG_BOTH, {LEVEL_ENV: "WARNING"})
    assert "w-note" in out and "i-note" not in out


def test_configure_is_idempotent_and_quiet_again(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(LEVEL_ENV, raising=False)
    log = configure_logging(1)
    configure_logging(1)
    ours = [h for h in log.handlers if getattr(h, "_labguard", False)]
    assert len(ours) == 1 and log.level == logging.INFO
    configure_logging(0)
    assert not [h for h in log.handlers if getattr(h, "_labguard", False)] and log.level == logging.NOTSET


def test_progress_needs_a_terminal_and_no_silencing(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(LEVEL_ENV, raising=False)
    assert not progress_enabled(False)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    assert not progress_enabled(True)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    assert progress_enabled(True)
    monkeypatch.setenv(LEVEL_ENV, "ERROR")
    assert not progress_enabled(True)
