"""`labguard` console entry point. Each area registers its commands from its own module
(`labguard_cli/cmd_*.py`); heavy libraries are imported inside the commands, not here."""

from __future__ import annotations

import importlib
import sys

import typer

# Plain help (rich_markup_mode=None): rendering help through rich imports rich and
# markdown-it, ~0.3 s of start-up for every `labguard ... --help`.
PLAIN = {"rich_markup_mode": None}
app = typer.Typer(
    name="labguard",
    help="LabGuard: ground lab safety rules into verified runtime guards for lab robots.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    **PLAIN,
)
eval_app = typer.Typer(help="Paper-style evaluation tables (grounding, stress, runtime).", no_args_is_help=True, **PLAIN)
bench_app = typer.Typer(help="Timings as ratios measured side by side in one run.", no_args_is_help=True, **PLAIN)
train_app = typer.Typer(help="Train learned components (policies, grounders).", no_args_is_help=True, **PLAIN)
registry_app = typer.Typer(help="The substance registry.", no_args_is_help=True, **PLAIN)


def _version_callback(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            typer.echo(f"labguard {version('labguard')}")
        except PackageNotFoundError:  # running from a source tree that was never installed
            typer.echo("labguard (not installed)")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version_callback, is_eager=True,
                                 help="Print the installed version and exit."),
) -> None:
    """LabGuard: ground lab safety rules into verified runtime guards for lab robots."""


app.add_typer(eval_app, name="eval")
app.add_typer(bench_app, name="bench")
app.add_typer(train_app, name="train")
app.add_typer(registry_app, name="registry")

COMMAND_MODULES = (
    "cmd_ir", "cmd_registry", "cmd_smt", "cmd_shield", "cmd_qp", "cmd_grounding", "cmd_envs", "cmd_policy", "cmd_stress",
)
for _name in COMMAND_MODULES:
    try:
        _mod = importlib.import_module(f"labguard_cli.{_name}")
    except ModuleNotFoundError as _e:
        if _e.name != f"labguard_cli.{_name}":
            raise
        continue
    _mod.register(app=app, eval_app=eval_app, bench_app=bench_app, train_app=train_app,
                  registry_app=registry_app)


def main(argv: list[str] | None = None) -> int:
    """Console entry point: usage errors become one `error:` line on stderr and exit 2."""
    try:  # typer >= 0.20 vendors click
        from typer._click import exceptions as click_errors
    except ImportError:  # pragma: no cover
        from click import exceptions as click_errors

    try:
        code = app(args=argv, prog_name="labguard", standalone_mode=False)
    except click_errors.NoArgsIsHelpError as e:
        if e.ctx is not None:
            typer.echo(e.ctx.get_help())
        return 2
    except click_errors.UsageError as e:
        where = f" (see: {e.ctx.command_path} --help)" if e.ctx is not None else ""
        typer.echo(f"error: {' '.join(e.format_message().split())}{where}", err=True)
        return 2
    except click_errors.ClickException as e:
        typer.echo(f"error: {' '.join(e.format_message().split())}", err=True)
        return e.exit_code or 1
    except typer.Abort:
        typer.echo("error: aborted", err=True)
        return 1
    return code if isinstance(code, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
