"""ir.tables.render_table: aligned plain text (no box, no colour, no wrapping, no markup)."""

from __future__ import annotations

from ir.tables import Col, render_table


def test_columns_align_and_numbers_right() -> None:
    text = render_table(["task", Col("SR", right=True)], [["PourLiquid", "10.0"], ["Pick", "100.0"], ["X", None]])
    lines = text.splitlines()
    assert lines[0].split() == ["task", "SR"] and set(lines[1]) <= {"-", " "}
    assert [ln.split() for ln in lines[2:]] == [["PourLiquid", "10.0"], ["Pick", "100.0"], ["X", "-"]]
    assert len({len(ln) for ln in lines[1:]}) == 1  # right-aligned: every row ends in the same column
    assert all(ln == ln.rstrip() for ln in lines) and not text.endswith("\n")


def test_no_wrapping_and_no_markup() -> None:
    long = "x" * 400
    text = render_table(["a", "b"], [[long, "[bold]y[/bold]"]], header=False)
    assert text.splitlines() == [f"{long}   [bold]y[/bold]"]
