"""Logging a decision on the `labguard.shield` logger, without building records nobody hears."""

from __future__ import annotations

import logging

from ir.enums import Verdict
from shield.decision import Decision

log = logging.getLogger("labguard.shield")
log.addHandler(logging.NullHandler())  # a library: the application configures handlers
_BLOCK, _MODIFY = Verdict.BLOCK, Verdict.MODIFY  # an enum member read through its class is a lookup


def log_decision(d: Decision) -> None:
    """Block: WARNING; modify and a pass with logged violations: INFO."""
    if d.verdict is _BLOCK:
        if log.isEnabledFor(logging.WARNING) and heard(logging.WARNING):
            log.warning("block %s: %s", describe(d), d.reason)
    elif d.verdict is _MODIFY:
        if log.isEnabledFor(logging.INFO) and heard(logging.INFO):
            log.info("modify %s: %s", describe(d), d.reason)
    elif d.violations and log.isEnabledFor(logging.INFO) and heard(logging.INFO):
        log.info("pass %s with logged violations: %s", describe(d),
                 "; ".join(v.spec_id for v in d.violations))


def heard(level: int) -> bool:
    """Whether a record at `level` reaches a handler other than a NullHandler, or a logger
    filter (the chain `Logger.callHandlers` walks); when it would not, the shield skips
    building the record (the log line would go nowhere)."""
    c: logging.Logger | None = log
    found = False
    while c is not None:
        if c.filters:
            return True
        for h in c.handlers:
            found = True
            if type(h) is not logging.NullHandler and level >= h.level:
                return True
        if not c.propagate:
            break
        c = c.parent
    last = logging.lastResort
    return not found and last is not None and level >= last.level  # logging's stderr fallback


def describe(d: Decision) -> str:
    a = d.proposed
    return "?" if a is None else f"{a.tag.value}(src={a.src}, dest={a.dest})"
