"""Shared CLI plumbing: output in human or `--json` form, and the exit-code contract.

Exit codes (SPEC.md): 0 ok, 1 a negative finding (conflict, failed check), 2 bad input with
a one-line reason on stderr. Commands raise `BadInput` for 2 and return 1 for findings.
"""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path
from typing import Any, Callable, NoReturn

import typer

from ir.infile import InputError, read_capped
from ir.outfile import OutputError, check_destination, write_output

MAX_INPUT_BYTES = 8 * 1024 * 1024  # untrusted files are read up to this size
JSON_OPTION = typer.Option(False, "--json", help="machine-readable JSON output")
FORCE_OPTION = typer.Option(False, "--force", help="overwrite an existing output file (never through a symlink)")
LAB_OPTION = typer.Option(None, "--lab", help="lab config whose extra_terms extend the signature")
SPECS_ARGUMENT = typer.Argument(..., help="specs .jsonl file")


SEED_MAX = 2**32 - 1  # numpy's seed range; every --seed is 0..SEED_MAX
TIMEOUT_MS_MAX = 600_000  # 10 min per Z3 query


def finite_in(lo: float, hi: float) -> Callable[[Any], Any]:
    """A typer callback: a float option must be finite and in [lo, hi] (click's FloatRange
    lets NaN through)."""
    def check(v: Any) -> Any:
        if v is not None and not (math.isfinite(v) and lo <= v <= hi):
            raise typer.BadParameter(f"must be a finite number in [{lo:g}, {hi:g}], got {v}")
        return v

    return check


def comma_list(*items: str) -> list[str]:
    """The non-empty, stripped parts of comma-separated option values (`a, b` `c` -> a, b, c)."""
    return [part.strip() for item in items for part in item.split(",") if part.strip()]


class BadInput(Exception):
    """Input the command cannot use; the message is the one-line reason (exit 2)."""


def one_line(text: str, limit: int = 300) -> str:
    flat = " ".join(str(text).split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


def fail(reason: str) -> NoReturn:
    typer.echo(f"error: {one_line(reason)}", err=True)
    raise typer.Exit(2)


def emit(obj: Any, as_json: bool, human: Callable[[Any], str] | str | None = None) -> None:
    if as_json:
        typer.echo(json.dumps(obj, ensure_ascii=False, default=_json_default))
    elif human is None:
        typer.echo(json.dumps(obj, ensure_ascii=False, indent=2, default=_json_default))
    else:
        typer.echo(human(obj) if callable(human) else human)


def _json_default(o: Any) -> Any:
    if hasattr(o, "model_dump"):
        return o.model_dump(mode="json")
    if hasattr(o, "tolist"):
        return o.tolist()
    if isinstance(o, (set, frozenset)):
        return sorted(o)
    if isinstance(o, Path):
        return str(o)
    if hasattr(o, "value"):
        return o.value
    return str(o)


def read_text_file(path: str | Path, limit: int = MAX_INPUT_BYTES) -> str:
    """Read an untrusted text file with a size limit; BadInput on any problem (a FIFO or a
    device never hangs it: ir.infile.read_capped)."""
    try:
        data = read_capped(path, limit)
    except InputError as e:
        raise BadInput(str(e)) from None
    return decode_text(data, str(path), limit)


def decode_text(data: bytes, origin: str, limit: int = MAX_INPUT_BYTES) -> str:
    """Untrusted bytes to text: size-limited, no NUL bytes, valid UTF-8."""
    if len(data) > limit:
        raise BadInput(f"{origin} is over the {limit}-byte limit")
    if b"\x00" in data:
        raise BadInput(f"{origin} is binary, not text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise BadInput(f"{origin} is not UTF-8 text (byte {e.start})") from None


def write_out(path: str | Path, data: str | bytes, force: bool = False, option: str = "--out") -> None:
    """Every CLI output file: atomic, no overwrite without --force, no symlink followed
    (ir.outfile.write_output); BadInput with the reason otherwise."""
    try:
        write_output(path, data, force=force)
    except OutputError as e:
        raise BadInput(f"{option} {e.strerror}") from None


def check_out(path: str | Path | None, force: bool = False, option: str = "--out") -> None:
    """Fail before long work when the output path will be refused."""
    if path is None:
        return
    try:
        check_destination(Path(path), force)
    except OutputError as e:
        raise BadInput(f"{option} {e.strerror}") from None


def read_stdin_text(limit: int = MAX_INPUT_BYTES) -> str:
    data = sys.stdin.buffer.read(limit + 1)
    return decode_text(data, "standard input", limit)


def guarded(fn: Callable[..., int | None]) -> Callable[..., int | None]:
    """Run a command body; map BadInput and any unexpected error to exit 2 with one line."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> None:
        try:
            code = fn(*args, **kwargs)
        except typer.Exit:
            raise
        except BadInput as e:
            fail(str(e))
        except (ValueError, KeyError, TypeError, RecursionError, OSError) as e:
            fail(f"{type(e).__name__}: {e}")
        except Exception as e:  # never a traceback at the user
            fail(f"internal error ({type(e).__name__}): {e}")
        raise typer.Exit(code or 0)

    return wrapper
