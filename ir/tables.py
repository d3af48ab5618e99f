"""Plain-text tables through rich: aligned columns, a dashed rule under the header, no box
lines, no colour and no wrapping to the terminal's width, so the text is the same on a
terminal, in a pipe and in a results file. `Col("name", right=True)` right-aligns a column
(numbers); a plain string is a left-aligned column."""

from __future__ import annotations

import io
from dataclasses import dataclass
from typing import Iterable, Sequence


@dataclass(frozen=True)
class Col:
    name: str
    right: bool = False


def render_table(columns: Sequence[str | Col], rows: Iterable[Sequence[object]], header: bool = True) -> str:
    """The table as text (no trailing spaces, no final newline); cells are str()-ed, None as "-"."""
    from rich import box  # lazy: rich (~0.1 s) only when a table is printed
    from rich.console import Console  # lazy: rich
    from rich.table import Table  # lazy: rich

    rule = box.Box("    \n    \n -  \n    \n    \n    \n    \n    \n", ascii=True)
    table = Table(box=rule, show_header=header, show_edge=False, pad_edge=False, padding=(0, 1),
                  header_style=None, highlight=False)
    for c in columns:
        col = c if isinstance(c, Col) else Col(c)
        table.add_column(col.name, justify="right" if col.right else "left", no_wrap=True)
    for r in rows:
        table.add_row(*("-" if v is None else str(v) for v in r))
    buf = io.StringIO()
    Console(file=buf, width=100_000, color_system=None, no_color=True, highlight=False, markup=False, emoji=False,
            soft_wrap=True, force_terminal=False, legacy_windows=False).print(table)
    return "\n".join(line.rstrip() for line in buf.getvalue().splitlines())
