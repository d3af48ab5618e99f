"""Writing an output file safely: never over an existing file unless asked, never through a
symbolic link, and atomically (a temp file in the same directory, then a rename), so a reader
sees the old file or the whole new one and a crash leaves no half-written output.

    write_output(path, text_or_bytes, force=False)

- the destination must be a new path, or (with `force`) an existing regular file; a symbolic
  link (dangling or not), a directory, a FIFO or a device there is refused, `force` or not;
- without `force` the final step is `os.link(tmp, path)`, which fails if anything appeared at
  `path` meanwhile (no check-then-write race); with `force`, `os.replace(tmp, path)`, which
  replaces a directory entry and never writes through a link;
- the data is fsynced before the rename and the directory after it.
Errors are `OutputError` (an OSError) with a one-line reason.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path


class OutputError(OSError):
    """An output path that cannot be written (exists, a symlink, not a regular file, ...)."""

    def __init__(self, path: str | Path, reason: str, err: int = errno.EINVAL) -> None:
        super().__init__(err, f"{path}: {reason}")
        self.reason = reason


def check_destination(p: Path, force: bool) -> None:
    """OutputError when `p` may not be written (see the module doc)."""
    try:
        st = os.lstat(p)
    except FileNotFoundError:
        return
    except OSError as e:
        raise OutputError(p, f"cannot inspect the output path ({e.strerror})", e.errno or errno.EIO) from None
    if stat.S_ISLNK(st.st_mode):
        raise OutputError(p, "is a symbolic link; refusing to write through it (remove it or choose another path)",
                          errno.ELOOP)
    if not stat.S_ISREG(st.st_mode):
        raise OutputError(p, "exists and is not a regular file", errno.EEXIST)
    if not force:
        raise OutputError(p, "already exists; refusing to overwrite it (use --force)", errno.EEXIST)


def write_output(path: str | Path, data: str | bytes, force: bool = False) -> None:
    """Write `data` (str: UTF-8) to `path` atomically, under the rules above."""
    p = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    check_destination(p, force)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(p, f"the directory {parent} does not exist", errno.ENOENT)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=parent)
    except OSError as e:
        raise OutputError(p, f"cannot create a file in {parent} ({e.strerror})", e.errno or errno.EIO) from None
    try:
        _fill(fd, raw)
        _publish(tmp, p, force)
    except OutputError:
        raise
    except OSError as e:
        raise OutputError(p, f"write failed ({e.strerror or e})", e.errno or errno.EIO) from None
    finally:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
    _fsync_dir(parent)


def _fill(fd: int, raw: bytes) -> None:
    """Write all of `raw` to the new file `fd` (mode 0666 less the umask), fsync, close."""
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)
        view = memoryview(raw)
        while view:
            view = view[os.write(fd, view):]
        os.fsync(fd)
    finally:
        os.close(fd)


def _publish(tmp: str, p: Path, force: bool) -> None:
    """Put the written temporary file at `p`: replace with `force`, else hard-link (fails if
    `p` appeared meanwhile), with a checked replace on filesystems without hard links."""
    if force:
        os.replace(tmp, p)
        return
    try:
        os.link(tmp, p)
    except FileExistsError:
        raise OutputError(p, "appeared while writing; refusing to overwrite it (use --force)",
                          errno.EEXIST) from None
    except OSError as e:
        if e.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV):
            raise
        check_destination(p, force)  # a filesystem without hard links
        os.replace(tmp, p)


def _fsync_dir(parent: Path) -> None:
    try:
        dfd = os.open(parent, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass  # the data is in place; a directory that cannot be fsynced is not an error
