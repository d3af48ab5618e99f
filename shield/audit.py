"""Append-only structured audit log: one JSON object per line, written whole per record.

Each record: `seq`, `time` (Unix s), `verdict`, `reason`, `proposed` and executed `action`,
`violations` (spec id, severity, message, values), `elapsed_us`, `monitors_checked`. The file
is opened in append mode and never truncated or rewritten. Guarantees (docs/shield.md,
"Audit log and deadlines"):

- only a regular file (or a new path) is accepted, opened without following a symlink at the
  final component (`O_NOFOLLOW`) and without blocking (`O_NONBLOCK`: a FIFO cannot hang the
  open); a dangling symlink never creates its target. Anything else: `AuditLogError`.
- appends are serialised across threads (a lock) and processes (`fcntl.flock`); `seq` is taken
  under the file lock from the last record in the file, so two writers never repeat a `seq`.
- a torn last line (a writer killed mid-record) is closed with a newline before the next record,
  and `read_audit` reports and skips it (`AuditRecords.torn`).
- a failed write (ENOSPC, EIO, ...) raises `AuditWriteError`; the shield turns that into an
  unaudited decision, which blocks by default.
"""

from __future__ import annotations

import errno
import fcntl
import json
import logging
import math
import os
import stat
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ir.enums import Verdict
from shield.decision import Decision

log = logging.getLogger("labguard.shield.audit")
log.addHandler(logging.NullHandler())

_SEQ0 = len('{"seq": 0')  # every record's JSON starts so; the real seq is spliced in under the lock
_TAIL = 1 << 16  # bytes read from the end of the log to find the last seq (doubled as needed)


class AuditLogError(OSError):
    """The audit log path cannot be used (not a regular file, a symlink, unwritable, ...)."""


class AuditWriteError(OSError):
    """A record could not be written whole (disk full, I/O error, ...)."""


def _default(o: Any) -> Any:
    if hasattr(o, "value"):
        return o.value
    if hasattr(o, "tolist"):
        return o.tolist()
    if isinstance(o, (set, frozenset, tuple)):
        return list(o)
    return str(o)


def _finite(o: Any) -> Any:
    """Strict JSON: NaN and infinities are written as the strings "NaN", "Infinity"."""
    if isinstance(o, float) and not math.isfinite(o):
        return "NaN" if o != o else ("Infinity" if o > 0 else "-Infinity")
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    return o


def open_regular(path: str | Path, flags: int, mode: int = 0o644) -> int:
    """An fd on a regular file at `path`, never following a final symlink and never blocking
    on a FIFO or device; AuditLogError otherwise."""
    try:
        fd = os.open(path, flags | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, mode)
    except OSError as e:
        if e.errno == errno.ELOOP or (os.path.islink(path)):
            raise AuditLogError(e.errno, f"audit log {path} is a symbolic link (refused)") from None
        if e.errno == errno.ENXIO:
            raise AuditLogError(e.errno, f"audit log {path} is a FIFO or socket, not a regular file") from None
        raise AuditLogError(e.errno, f"cannot open audit log {path}: {e.strerror or e}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = ("a FIFO" if stat.S_ISFIFO(st.st_mode) else "a directory" if stat.S_ISDIR(st.st_mode)
                    else "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else "not a file")
            raise AuditLogError(errno.EINVAL, f"audit log {path} is {kind}, not a regular file")
        fl = fcntl.fcntl(fd, fcntl.F_GETFL)
        fcntl.fcntl(fd, fcntl.F_SETFL, fl & ~os.O_NONBLOCK)
    except BaseException:
        os.close(fd)
        raise
    return fd


def _last_seq(fd: int, size: int) -> tuple[int, bool]:
    """(the highest-placed record's seq, whether the file ends inside a torn line)."""
    if size == 0:
        return 0, False
    torn = os.pread(fd, 1, size - 1) != b"\n"
    window = _TAIL
    while True:
        start = max(0, size - window)
        data = os.pread(fd, size - start, start)
        lines = data.split(b"\n")
        if torn or not data.endswith(b"\n"):
            lines = lines[:-1]  # the unterminated tail is not a record
        if start > 0:
            lines = lines[1:]  # may start mid-line
        for line in reversed(lines):
            seq = _seq_of(line)
            if seq is not None:
                return seq, torn
        if start == 0:
            return 0, torn
        window *= 4


def _seq_of(line: bytes) -> int | None:
    if not line.strip():
        return None
    try:
        rec = json.loads(line)
    except (ValueError, UnicodeDecodeError):
        return None
    seq = rec.get("seq") if isinstance(rec, dict) else None
    return seq if type(seq) is int else None


class AuditLog:
    """`record_passes=False` keeps only interventions and violations (pass with no violation
    is then not written); `fsync=True` also forces each record to disk."""

    def __init__(self, path: str | Path, record_passes: bool = True, fsync: bool = False) -> None:
        self.path = Path(path)
        self.fsync = fsync
        self.record_passes = record_passes
        self._lock = threading.Lock()
        self._fd: int | None = None
        self._pid = 0
        self._end = -1  # file size after our last append: unchanged size -> our seq is still the last
        self._seq = 0
        self._open()

    def _open(self) -> None:
        self._fd = open_regular(self.path, os.O_RDWR | os.O_APPEND | os.O_CREAT)
        self._pid = os.getpid()
        self._end = -1

    def write(self, decision: Decision, context: dict[str, Any] | None = None) -> int | None:
        """Append one record; its `seq`, or None when the policy leaves it out
        (`record_passes=False`). Raises AuditWriteError when it cannot be written whole."""
        if not self.record_passes and decision.verdict is Verdict.PASS and not decision.violations:
            return None
        rec = {"seq": 0, "time": time.time(), **decision.to_dict()}
        if context:
            rec["context"] = context
        body = json.dumps(_finite(rec), ensure_ascii=False, default=_default)
        with self._lock:
            fd = self._own_fd()
            try:
                fcntl.flock(fd, fcntl.LOCK_EX)
            except OSError as e:
                raise AuditWriteError(e.errno, f"cannot lock audit log {self.path}: {e.strerror}") from None
            try:
                return self._append(fd, body)
            finally:
                fcntl.flock(fd, fcntl.LOCK_UN)

    def _own_fd(self) -> int:
        """This process's fd on the log (reopened when closed, or inherited across a fork)."""
        if self._fd is None or self._pid != os.getpid():
            if self._fd is not None:
                os.close(self._fd)  # the child's copy; the parent's stays open (and its lock)
            self._open()
        fd = self._fd
        assert fd is not None
        return fd

    def _append(self, fd: int, body: str) -> int:
        """Write one record under the file lock, with the next seq spliced in; its seq."""
        try:
            size = os.fstat(fd).st_size
            if size == self._end:
                seq, torn = self._seq, False
            else:
                seq, torn = _last_seq(fd, size)
            seq += 1
            line = ("\n" if torn else "") + f'{{"seq": {seq}' + body[_SEQ0:] + "\n"
            data = line.encode("utf-8")
            self._write_all(fd, data)
            if self.fsync:
                os.fsync(fd)
            self._seq, self._end = seq, size + len(data)
        except AuditWriteError:
            self._end = -1
            raise
        except OSError as e:
            self._end = -1
            raise AuditWriteError(e.errno, f"audit log {self.path}: write failed: {e.strerror or e}") from None
        return seq

    def _write_all(self, fd: int, data: bytes) -> None:
        view = memoryview(data)
        while view:
            n = os.write(fd, view)
            if n <= 0:
                raise AuditWriteError(errno.EIO, f"audit log {self.path}: write returned {n}")
            view = view[n:]

    def close(self) -> None:
        with self._lock:
            if self._fd is not None:
                if self._pid == os.getpid():
                    os.close(self._fd)
                self._fd = None

    def __enter__(self) -> "AuditLog":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass(frozen=True)
class TornRecord:
    """A line of the log that is not a whole record: its 1-based line number and first bytes."""

    line: int
    excerpt: str
    reason: str


class AuditRecords(list):  # type: ignore[type-arg]
    """The records of a log (a list of dicts); `.torn` lists the lines that were skipped."""

    torn: list[TornRecord]


def read_audit(path: str | Path) -> AuditRecords:
    """All whole records of an audit log, in file order. Torn lines (a writer killed
    mid-record) are skipped, listed in `.torn` and reported on the `labguard.shield.audit`
    logger. The path must be a regular file (no symlink, FIFO or device)."""
    fd = open_regular(path, os.O_RDONLY)
    try:
        with os.fdopen(fd, "rb", closefd=True) as fh:
            data = fh.read()
    except OSError as e:
        raise AuditLogError(e.errno, f"cannot read audit log {path}: {e.strerror or e}") from None
    out = AuditRecords()
    out.torn = []
    for i, raw in enumerate(data.split(b"\n"), start=1):
        if not raw.strip():
            continue
        try:
            rec = json.loads(raw)
            if not isinstance(rec, dict) or type(rec.get("seq")) is not int:
                raise ValueError("not a record object with an integer seq")
        except (ValueError, UnicodeDecodeError) as e:
            t = TornRecord(i, raw[:80].decode("utf-8", "replace"), str(e).split("\n")[0])
            out.torn.append(t)
            log.warning("audit log %s line %d is torn or corrupt, skipped: %s", path, i, t.reason)
            continue
        out.append(rec)
    return out
