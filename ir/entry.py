"""Running a typer (click) app as a function: the `main(argv)` of every `python -m` script."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any


def run_app(app: Callable[..., Any], argv: Sequence[str] | None, prog_name: str) -> int:
    """Run `app` on `argv` (default: sys.argv[1:]) under `prog_name`; returns the exit code."""
    try:
        app(args=list(argv) if argv is not None else None, prog_name=prog_name)
    except SystemExit as e:
        return int(e.code or 0)
    return 0
