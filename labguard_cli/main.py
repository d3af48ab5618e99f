"""`labguard` console entry point. Each area's commands are module-level functions in its own
module (`labguard_cli/cmd_*.py`), registered on the apps of `labguard_cli.apps` when the module
is imported; heavy libraries are imported inside the commands, not here."""

from __future__ import annotations

import importlib
import sys

import typer

try:  # typer >= 0.20 vendors click
    from typer._click import exceptions as click_errors
except ImportError:  # pragma: no cover - older typer on the real click
    from click import exceptions as click_errors  # type: ignore[no-redef]  # same names, other module

from ir.logs import configure_logging
from labguard_cli.apps import app

COMMAND_MODULES = (
    "cmd_ir", "cmd_registry", "cmd_smt", "cmd_shield", "cmd_qp", "cmd_grounding", "cmd_envs", "cmd_policy", "cmd_stress",
)


def _version_callback(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version  # lazy: email, zipfile, csv: ~20 ms of start-up

        try:
            typer.echo(f"labguard {version('labguard')}")
        except PackageNotFoundError:  # running from a source tree that was never installed
            typer.echo("labguard (not installed)")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version_callback, is_eager=True,
                                 help="Print the installed version and exit."),
    verbose: int = typer.Option(0, "--verbose", "-v", count=True,
                                show_default=False,
                                help="log progress notes on stderr (-v info, -vv debug; default: quiet, "
                                     "or the level LABGUARD_LOG_LEVEL names)"),
) -> None:
    """LabGuard: ground lab safety rules into verified runtime guards for lab robots."""
    try:
        configure_logging(verbose)
    except ValueError as e:
        raise typer.BadParameter(str(e)) from None


def _load_commands() -> None:
    """Import every command module (each registers its commands); a module left out of this
    build is skipped, an import error inside one is not."""
    for name in COMMAND_MODULES:
        try:
            importlib.import_module(f"labguard_cli.{name}")
        except ModuleNotFoundError as e:
            if e.name != f"labguard_cli.{name}":
                raise


_load_commands()


def main(argv: list[str] | None = None) -> int:
    """Console entry point: usage errors become one `error:` line on stderr and exit 2."""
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
