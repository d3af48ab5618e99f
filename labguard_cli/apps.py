"""The `labguard` typer app and its shared command groups (eval, bench, train, registry).
Command modules (`labguard_cli/cmd_*.py`) register their module-level command functions on
these with `@app.command(...)`, and add a group of their own with `add_group`; `main.py`
imports them in order (which is the order `--help` lists them in)."""

from __future__ import annotations

from typing import Any

import typer

# Plain help (rich_markup_mode=None): rendering help through rich imports rich and
# markdown-it, ~0.3 s of start-up for every `labguard ... --help`.
PLAIN: dict[str, Any] = {"rich_markup_mode": None}


def _group(help_text: str) -> typer.Typer:
    return typer.Typer(help=help_text, no_args_is_help=True, **PLAIN)


def add_group(name: str, help_text: str) -> typer.Typer:
    """A new command group `labguard NAME ...` (help without rich, no-args shows help)."""
    group = _group(help_text)
    app.add_typer(group, name=name)
    return group


app = typer.Typer(
    name="labguard",
    help="LabGuard: ground lab safety rules into verified runtime guards for lab robots.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    **PLAIN,
)
eval_app = _group("Paper-style evaluation tables (grounding, stress, runtime).")
bench_app = _group("Timings as ratios measured side by side in one run.")
train_app = _group("Train learned components (policies, grounders).")
registry_app = _group("The substance registry.")

for _sub, _name in ((eval_app, "eval"), (bench_app, "bench"), (train_app, "train"), (registry_app, "registry")):
    app.add_typer(_sub, name=_name)
