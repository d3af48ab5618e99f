"""The `labguard` logger convention: library code logs progress and notes to
`logging.getLogger("labguard.<package>")` and never configures logging itself; an entry point
(the `labguard` CLI, a `python -m` tool) calls `configure_logging` once.

Quiet by default (WARNING and above, on stderr). `-v` raises the level to INFO, `-vv` to
DEBUG; the environment variable LABGUARD_LOG_LEVEL (a level name such as INFO, or a number)
sets it when no `-v` is given. Progress bars (tqdm) follow `progress_enabled`: shown only when
asked for, on a terminal, and not silenced (level above WARNING).
"""

from __future__ import annotations

import logging
import os
import sys

LOGGER = "labguard"
LEVEL_ENV = "LABGUARD_LOG_LEVEL"
_FORMAT = "%(levelname)s %(name)s: %(message)s"


def level_from(verbosity: int = 0, env: str | None = None) -> int:
    """-v count -> a logging level (0: LABGUARD_LOG_LEVEL or WARNING, 1: INFO, 2+: DEBUG).
    An unknown LABGUARD_LOG_LEVEL is a ValueError naming it (never silently ignored)."""
    if verbosity >= 2:
        return logging.DEBUG
    if verbosity == 1:
        return logging.INFO
    text = (os.environ.get(LEVEL_ENV, "") if env is None else env).strip()
    if not text:
        return logging.WARNING
    if text.isdigit():
        return int(text)
    level = logging.getLevelName(text.upper())
    if not isinstance(level, int):
        raise ValueError(f"{LEVEL_ENV}={text!r} is not a logging level (DEBUG, INFO, WARNING, ERROR, CRITICAL)")
    return level


def configure_logging(verbosity: int = 0) -> logging.Logger:
    """Give the `labguard` logger its level and one stderr handler (idempotent); returns it."""
    log = logging.getLogger(LOGGER)
    log.setLevel(level_from(verbosity))
    if not any(getattr(h, "_labguard", False) for h in log.handlers):
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter(_FORMAT))
        handler._labguard = True  # type: ignore[attr-defined]  # marks our own handler
        log.addHandler(handler)
    return log


def progress_enabled(requested: bool = True) -> bool:
    """Whether a tqdm bar should show: requested, stderr is a terminal, and not silenced."""
    if not requested or not sys.stderr.isatty():
        return False
    return logging.getLogger(LOGGER).getEffectiveLevel() <= logging.WARNING
