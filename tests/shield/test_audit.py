"""The audit log's guarantees (docs/shield.md, "Audit log and deadlines"): regular files only,
no symlink followed, no hang; unique contiguous `seq` under concurrent writers; survival of a
writer killed mid-record; a failed write surfaces and blocks; the deadline covers the record.
Every test runs under a 10 s alarm: a hang fails instead of stalling the suite."""

from __future__ import annotations

import errno
import json
import multiprocessing as mp
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from shieldkit import make_state

from ir.enums import Verdict
from shield import audit as audit_mod
from semantics.action import SemanticAction as Act
from shield.audit import AuditLog, AuditLogError, AuditWriteError, read_audit
from shield.shield import Shield

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
SAFE = Act("pour", src="acid", dest="water", volume_ml=5)


pytestmark = pytest.mark.usefixtures("ten_seconds")  # tests/conftest.py: a hang fails


def _shield(**kw: Any) -> Shield:
    return Shield.from_jsonl(EXAMPLES / "hcl_bleach.jsonl", **kw)


# ----- what may be a log ------------------------------------------------------------------
def test_refuses_devices_fifos_directories_and_symlinks(tmp_path: Path) -> None:
    with pytest.raises(AuditLogError, match="device"):
        AuditLog("/dev/full")
    with pytest.raises(AuditLogError, match="directory|cannot open"):
        AuditLog(tmp_path)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(AuditLogError, match="FIFO"):
        AuditLog(fifo)  # no reader: must not block in open()
    rfd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # with a reader: opens, then refused
    try:
        with pytest.raises(AuditLogError, match="FIFO"):
            AuditLog(fifo)
    finally:
        os.close(rfd)
    target = tmp_path / "elsewhere.jsonl"
    dangling = tmp_path / "dangling.jsonl"
    dangling.symlink_to(target)
    with pytest.raises(AuditLogError, match="symbolic link"):
        AuditLog(dangling)
    assert not target.exists()  # the dangling link did not create its target
    target.write_text("")
    with pytest.raises(AuditLogError, match="symbolic link"):
        AuditLog(dangling)  # nor is a link to a regular file followed
    with pytest.raises(AuditLogError, match="symbolic link"):
        read_audit(dangling)
    with pytest.raises(AuditLogError, match="FIFO"):
        read_audit(fifo)  # reading a FIFO does not hang either


def test_a_new_path_and_a_regular_file_are_accepted(tmp_path: Path) -> None:
    p = tmp_path / "new.jsonl"
    with AuditLog(p) as log:
        assert log.write(_shield().filter(SAFE, make_state())) == 1
    with AuditLog(p) as log:
        assert log.write(_shield().filter(SAFE, make_state())) == 2
    assert [r["seq"] for r in read_audit(p)] == [1, 2]


# ----- concurrency --------------------------------------------------------------------------
def _append_many(path: str, n: int, inherited: Any = None) -> None:
    sh = _shield(audit_log=inherited if inherited is not None else AuditLog(path))
    st = make_state()
    for _ in range(n):
        d = sh.filter(SAFE, st)
        assert d.audited is True
    sh.close()


@pytest.mark.parametrize("inherit", [False, True], ids=["own-log", "fork-inherited-log"])
def test_concurrent_writers_never_repeat_a_seq(tmp_path: Path, inherit: bool) -> None:
    """4 processes x 150 appends on one file: 600 records, seqs exactly 1..600. With
    `inherit`, the children share the parent's AuditLog object across fork."""
    p = tmp_path / "shared.jsonl"
    parent = AuditLog(p) if inherit else None
    ctx = mp.get_context("fork")
    procs = [ctx.Process(target=_append_many, args=(str(p), 150, parent)) for _ in range(4)]
    for pr in procs:
        pr.start()
    for pr in procs:
        pr.join(timeout=8)
        assert pr.exitcode == 0
    recs = read_audit(p)
    assert not recs.torn
    assert sorted(r["seq"] for r in recs) == list(range(1, 601))
    assert [r["seq"] for r in recs] == list(range(1, 601))  # taken under the lock: file order too


def test_threads_sharing_one_shield_and_log(tmp_path: Path) -> None:
    import threading

    p = tmp_path / "threads.jsonl"
    sh = _shield(audit_log=p)
    st = make_state()
    ts = [threading.Thread(target=lambda: [sh.filter(SAFE, st) for _ in range(100)]) for _ in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join(timeout=8)
    sh.close()
    assert [r["seq"] for r in read_audit(p)] == list(range(1, 401))


# ----- crashes ------------------------------------------------------------------------------
_WRITER = """
import sys
from shield.audit import AuditLog
from shield.decision import Decision
from ir.enums import Verdict
log = AuditLog(sys.argv[1])
d = Decision(Verdict.BLOCK, None, None, (), "x" * 200_000, 0.0, 0)
print("ready", flush=True)
while True:
    log.write(d)
"""


def test_kill_9_mid_writing_then_append_and_read(tmp_path: Path) -> None:
    p = tmp_path / "crash.jsonl"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(p)], stdout=subprocess.PIPE, env=env)
    assert proc.stdout is not None and proc.stdout.readline().strip() == b"ready"
    while not p.exists() or p.stat().st_size < 2_000_000:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=5)
    before = read_audit(p)
    with AuditLog(p) as log:
        seq = log.write(_shield().filter(SAFE, make_state()))
    recs = read_audit(p)
    seqs = [r["seq"] for r in recs]
    assert seqs == list(range(1, len(seqs) + 1)) and seq == seqs[-1] == len(before) + 1
    assert recs[-1]["verdict"] == "pass" and len(recs.torn) == len(before.torn) <= 1


def test_a_torn_last_line_is_closed_and_reported(tmp_path: Path) -> None:
    """A crash left half a record: the next record starts on a fresh line, continues the
    seq of the last whole record, and read_audit skips and reports the torn one."""
    p = tmp_path / "torn.jsonl"
    with AuditLog(p) as log:
        log.write(_shield().filter(SAFE, make_state()))
        log.write(_shield().filter(SAFE, make_state()))
    with open(p, "ab") as fh:
        fh.write(b'{"seq": 3, "time": 17, "verdict": "pa')
    with AuditLog(p) as log:
        assert log.write(_shield().filter(SAFE, make_state())) == 3
    recs = read_audit(p)
    assert [r["seq"] for r in recs] == [1, 2, 3]
    assert len(recs.torn) == 1 and recs.torn[0].line == 3 and "verdict" in recs.torn[0].excerpt
    lines = p.read_bytes().split(b"\n")
    assert json.loads(lines[3])["seq"] == 3 and lines[-1] == b""


# ----- failed writes ------------------------------------------------------------------------
def _enospc(*_: Any) -> int:
    raise OSError(errno.ENOSPC, "No space left on device")


def test_a_failed_write_blocks_and_is_marked_unaudited(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    p = tmp_path / "full.jsonl"
    sh = _shield(audit_log=p)
    assert sh.filter(SAFE, make_state()).audited is True
    monkeypatch.setattr(audit_mod.os, "write", _enospc)
    d = sh.filter(SAFE, make_state())
    assert d.verdict is Verdict.BLOCK and d.audited is False and d.action is None
    assert "unaudited" in d.reason and "No space left" in d.reason
    assert d.violations[-1].spec_id == "audit"
    with pytest.raises(AuditWriteError, match="No space"):
        sh.audit.write(d)  # the library call surfaces it too
    opt_out = _shield(audit_log=p, block_unaudited=False)
    d2 = opt_out.filter(SAFE, make_state())
    assert d2.verdict is Verdict.PASS and d2.audited is False  # opted out, still marked
    monkeypatch.undo()
    assert [r["seq"] for r in read_audit(p)] == [1]


def test_a_partial_write_leaves_a_torn_line_the_next_record_survives(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    p = tmp_path / "partial.jsonl"
    sh = _shield(audit_log=p)
    real = os.write

    def half_then_eio(fd: int, data: Any) -> int:
        monkeypatch.setattr(audit_mod.os, "write", lambda *_: (_ for _ in ()).throw(OSError(errno.EIO, "I/O error")))
        return real(fd, bytes(data)[: len(data) // 2])

    monkeypatch.setattr(audit_mod.os, "write", half_then_eio)
    d = sh.filter(SAFE, make_state())
    assert d.verdict is Verdict.BLOCK and d.audited is False and "I/O error" in d.reason
    monkeypatch.undo()
    assert sh.filter(SAFE, make_state()).audited is True
    recs = read_audit(p)
    assert [r["seq"] for r in recs] == [1] and len(recs.torn) == 1


def test_an_unaudited_block_with_a_command_brakes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import numpy as np

    class Motion:
        def filter(self, q: Any, dq: Any, u: Any) -> Any:
            return type("R", (), {"u": np.asarray(u, float), "status": "pass"})()

        def brake(self, q: Any, dq: Any) -> Any:
            return type("R", (), {"u": -np.asarray(dq, float)})()

    st = make_state()
    st.robot.q, st.robot.dq = np.zeros(2), np.array([0.5, -0.5])
    sh = _shield(audit_log=tmp_path / "a.jsonl", motion_filter=Motion())
    monkeypatch.setattr(audit_mod.os, "write", _enospc)
    d = sh.filter(SAFE, st, command=[1.0, 2.0])
    assert d.verdict is Verdict.BLOCK and d.brake and d.command == (-0.5, 0.5)


# ----- deadlines ----------------------------------------------------------------------------
class SlowAudit:
    """An audit sink whose write takes 50 ms (a slow disk), recording what it got."""

    def __init__(self) -> None:
        self.records: list[tuple[str, Any]] = []

    def write(self, d: Any, context: Any = None) -> int:
        time.sleep(0.05)
        self.records.append((d.verdict.value, context))
        return len(self.records)

    def close(self) -> None:
        pass


def test_the_deadline_covers_the_audit_record() -> None:
    """A 20 ms budget the decision meets but its 50 ms record does not: void, block, and the
    void block is recorded after the pass it voids."""
    sink = SlowAudit()
    d = _shield(audit_log=sink, deadline_s=0.02).filter(SAFE, make_state())
    assert d.verdict is Verdict.BLOCK and d.action is None and "deadline missed" in d.reason
    assert sink.records[-1][0] == "block"
    if len(sink.records) == 2:  # decided in time, voided by the record
        assert sink.records[0][0] == "pass" and sink.records[1][1] == {"voids_seq": 1}
        assert "recorded" in d.reason


@pytest.mark.parametrize("bad, err", [(True, TypeError), (False, TypeError), ("1", TypeError), (__import__("numpy").bool_(True), TypeError),
                                      (float("nan"), ValueError), (-1.0, ValueError),
                                      (float("inf"), ValueError), (0, ValueError)])
def test_deadline_must_be_a_positive_finite_number(bad: Any, err: type) -> None:
    with pytest.raises(err, match="deadline_s"):
        _shield(deadline_s=bad)


# ----- the CLI --------------------------------------------------------------------------------
def _check(log: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "labguard_cli.main", "check", str(EXAMPLES / "hcl_bleach.jsonl"),
         "--state", str(EXAMPLES / "lab_state.yaml"), "--action", str(EXAMPLES / "pour_into_water.json"),
         "--audit-log", log], capture_output=True, text=True, timeout=9,
        env={**os.environ, "PYTHONPATH": str(ROOT)})


def test_cli_refuses_bad_audit_paths_without_hanging(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    dangling = tmp_path / "link.jsonl"
    dangling.symlink_to(tmp_path / "target.jsonl")
    for bad in ("/dev/full", str(fifo), str(dangling)):
        r = _check(bad)
        assert r.returncode == 2, (bad, r.stderr)
        assert r.stderr.startswith("error: ") and r.stderr.count("\n") == 1 and "audit log" in r.stderr
    assert not (tmp_path / "target.jsonl").exists()
