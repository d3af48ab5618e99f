"""The `labguard` logger convention: library code logs progress and notes to
`logging.getLogger("labguard.<package>")` and never configures logging itself; an entry point
(the `labguard` CLI, a `python -m` tool) calls `configure_logging` once.

Quiet by default: with neither `-v` nor LABGUARD_LOG_LEVEL nothing is printed (the logger
gets only a NullHandler, so per-decision records such as the shield's block warnings cost
nothing and reach nobody). `-v` prints INFO and above on stderr, `-vv` DEBUG; the environment
variable LABGUARD_LOG_LEVEL (a level name such as WARNING or INFO, or a number) sets the level
when no `-v` is given. Progress bars (tqdm) follow `progress_enabled`: shown only when asked
for, on a terminal, and not silenced (LABGUARD_LOG_LEVEL above WARNING).
"""

from __future__ import annotations

import logging
import os
import sys

LOGGER = "labguard"
LEVEL_ENV = "LABGUARD_LOG_LEVEL"
_FORMAT = "%(levelname)s %(name)s: %(message)s"


def level_from(verbosity: int = 0, env: str | None = None) -> int | None:
    """-v count -> a logging level (1: INFO, 2+: DEBUG; 0: LABGUARD_LOG_LEVEL, None when unset:
    quiet). An unknown LABGUARD_LOG_LEVEL is a ValueError naming it (never silently ignored)."""
    if verbosity >= 2:
        return logging.DEBUG
    if verbosity == 1:
        return logging.INFO
    text = (os.environ.get(LEVEL_ENV, "") if env is None else env).strip()
    if not text:
        return None
    if text.isdigit():
        return int(text)
    level = logging.getLevelNamesMapping().get(text.upper())
    if level is None:
        raise ValueError(f"{LEVEL_ENV}={text!r} is not a logging level (DEBUG, INFO, WARNING, ERROR, CRITICAL)")
    return level


def configure_logging(verbosity: int = 0) -> logging.Logger:
    """Quiet (a NullHandler only), or the `labguard` logger at the level asked for with one
    stderr handler (idempotent: a second call replaces the first's handler); returns it."""
    log = logging.getLogger(LOGGER)
    level = level_from(verbosity)
    for h in [h for h in log.handlers if getattr(h, "_labguard", False)]:
        log.removeHandler(h)
    if not any(type(h) is logging.NullHandler for h in log.handlers):
        log.addHandler(logging.NullHandler())  # no last-resort printing of warnings when quiet
    if level is None:
        log.setLevel(logging.NOTSET)
        return log
    log.setLevel(level)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter(_FORMAT))
    handler._labguard = True  # type: ignore[attr-defined]  # marks the handler this module added
    log.addHandler(handler)
    return log


def progress_enabled(requested: bool = True) -> bool:
    """Whether a tqdm bar should show: requested, stderr is a terminal, and not silenced."""
    if not requested or not sys.stderr.isatty():
        return False
    level = level_from(0) if LEVEL_ENV in os.environ else None
    return level is None or level <= logging.WARNING
