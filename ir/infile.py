"""Reading an untrusted input file: size-capped, never hanging, text checked.

`read_capped(path, limit)` opens without blocking (`O_NONBLOCK`: a FIFO cannot hang the open)
and accepts only a regular file (a FIFO, a device such as /dev/zero, a socket or a directory
is refused: several loaders read their file twice, and a pipe cannot be re-read), then reads
at most `limit + 1` bytes. `decode_utf8` rejects NUL bytes and invalid UTF-8 with one-line
reasons. (Standard input is read by the CLI's own `read_stdin_text`.)
Errors are `InputError` (a ValueError).
"""

from __future__ import annotations

import fcntl
import os
import stat
from pathlib import Path


class InputError(ValueError):
    """An input file that cannot be read as asked; the message is a one-line reason."""


def read_capped(path: str | Path, limit: int) -> bytes:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror or e}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise InputError(f"cannot read {path}: it is a directory")
        if not stat.S_ISREG(st.st_mode):
            kind = "a FIFO" if stat.S_ISFIFO(st.st_mode) else "a device or socket"
            raise InputError(f"cannot read {path}: it is {kind}, not a regular file (copy it to a file)")
        if st.st_size > limit:
            raise InputError(f"{path} is {st.st_size} bytes, over the {limit}-byte limit")
        fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) & ~os.O_NONBLOCK)
        chunks, n = [], 0
        while n <= limit:
            b = os.read(fd, min(1 << 20, limit + 1 - n))
            if not b:
                break
            chunks.append(b)
            n += len(b)
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror or e}") from None
    finally:
        os.close(fd)
    if n > limit:
        raise InputError(f"{path} is over the {limit}-byte limit")
    return b"".join(chunks)


def decode_utf8(data: bytes, origin: str) -> str:
    if b"\x00" in data:
        raise InputError(f"{origin} is binary, not text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"{origin} is not UTF-8 text (invalid byte at offset {e.start})") from None


def read_text(path: str | Path, limit: int) -> str:
    """`read_capped` then `decode_utf8`."""
    return decode_utf8(read_capped(path, limit), str(path))
