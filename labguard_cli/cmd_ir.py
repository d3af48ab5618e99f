"""`labguard parse`, `labguard validate`, `labguard schema`: the IR and predicate language."""

from __future__ import annotations

import json
from dataclasses import fields, is_dataclass
from typing import Any

import typer

from labguard_cli.apps import app
from labguard_cli.common import (
    FORCE_OPTION,
    JSON_OPTION,
    SPECS_ARGUMENT,
    LAB_OPTION,
    BadInput,
    emit,
    guarded,
    read_stdin_text,
    write_out,
)
from labguard_cli.inputs import read_spec_items, signature_for


def ast_to_json(node: Any) -> Any:
    """A JSON view of a predicate AST: {"node": TYPE, field: value, ...}."""
    if is_dataclass(node):
        out: dict[str, Any] = {"node": type(node).__name__}
        for f in fields(node):
            out[f.name] = ast_to_json(getattr(node, f.name))
        return out
    return node


@app.command("parse", context_settings={"ignore_unknown_options": True})
@guarded
def parse_cmd(
    predicate: str = typer.Argument(..., help="predicate text, e.g. \"dest.temperature_c > 80\"; - reads stdin"),
    lab: str = LAB_OPTION,
    as_json: bool = JSON_OPTION,
) -> int:
    """Parse a predicate: print its canonical form and typed AST (exit 2 if invalid)."""
    from ir.predicate import PredicateError, parse, to_text  # lazy: lark parser
    from ir.predicate.ast import substances, terms  # lazy: lark parser

    if predicate == "-":
        predicate = read_stdin_text()
    try:
        expr = parse(predicate, signature_for(lab))
    except PredicateError as e:
        raise BadInput(str(e)) from None
    out = {"canonical": to_text(expr), "ast": ast_to_json(expr), "terms": sorted(terms(expr)),
           "substances": sorted(substances(expr))}
    emit(out, as_json, lambda o: f"{o['canonical']}\n{json.dumps(o['ast'], indent=2)}")
    return 0


@app.command("validate")
@guarded
def validate_cmd(
    specs: str = SPECS_ARGUMENT,
    lab: str = LAB_OPTION,
    as_json: bool = JSON_OPTION,
) -> int:
    """Validate every spec of a .jsonl file (exit 1 if any is invalid)."""
    from ir.spec import SpecValidationError, validate_spec  # lazy: pydantic, lark

    items = read_spec_items(specs)
    sig = signature_for(lab)
    errors = []
    for s in items:
        try:
            validate_spec(s, signature=sig)
        except SpecValidationError as e:
            errors.append({"id": s.id, "error": str(e)})
    out = {"specs": len(items), "valid": len(items) - len(errors), "errors": errors}
    emit(out, as_json, lambda o: "\n".join(
        [f"{o['valid']}/{o['specs']} specs valid"] + [f"  {e['error']}" for e in o["errors"]]))
    return 1 if errors else 0


@app.command("schema")
@guarded
def schema_cmd(out: str = typer.Option(None, "--out", help="write the JSON schema here"),
               force: bool = FORCE_OPTION, as_json: bool = JSON_OPTION) -> int:
    """Print (or write) the JSON schema of a LabGuard-IR spec."""
    from ir.schema import spec_json_schema  # lazy: pydantic, lark

    text = json.dumps(spec_json_schema(), indent=2, ensure_ascii=False) + "\n"
    if out:
        write_out(out, text, force)
        emit({"written": out}, as_json, f"wrote {out}")
    else:
        typer.echo(text, nl=False)
    return 0
