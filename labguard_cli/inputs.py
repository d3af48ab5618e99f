"""Loading the CLI's inputs (spec files, lab states, actions, audit logs) with its error
contract: anything unusable is `BadInput` with a one-line reason (exit 2)."""

from __future__ import annotations

import json
from typing import Any

from labguard_cli.common import BadInput, emit, read_text_file


def rejected_or_fail(rejected: list[Any], origin: str, allow: bool, as_json: bool) -> list[dict[str, str]]:
    """The rejected specs as {spec_id, reason}; without `allow`, any rejection is bad input:
    the JSON form (with --json) lists them on stdout, and the command exits 2."""
    rows = [{"spec_id": getattr(e, "spec_id", "?"), "reason": getattr(e, "reason", str(e))} for e in rejected]
    if rows and not allow:
        if as_json:
            emit({"error": "rejected_specs", "rejected_specs": rows}, True)
        ids = ", ".join(r["spec_id"] for r in rows[:5]) + (f" (+{len(rows) - 5} more)" if len(rows) > 5 else "")
        raise BadInput(f"{len(rows)} spec(s) rejected, so not enforceable (--allow-rejected runs without "
                       f"them; labguard compile lists every reason): {ids}: {rows[0]['reason']}")
    return rows


def open_audit_log(path: str) -> Any:
    """An AuditLog on a regular file or a new path (no symlink, FIFO or device), or BadInput."""
    from shield.audit import AuditLog, AuditLogError  # lazy: the shield's numpy/pydantic stack

    try:
        return AuditLog(path)
    except AuditLogError as e:
        raise BadInput(f"--audit-log: {e.strerror}") from None


def load_specs(path: str) -> list[Any]:
    """The specs of a .jsonl file, parsed (not validated); BadInput when unreadable or empty."""
    from ir.spec import SpecFileError, parse_jsonl  # lazy: pydantic, lark

    try:
        specs = parse_jsonl(read_text_file(path), path)
    except SpecFileError as e:
        raise BadInput(str(e)) from None
    if not specs:
        raise BadInput(f"{path} holds no specs (one JSON spec per line)")
    return specs


def load_state(path: str) -> Any:
    """A LabState from YAML or JSON; BadInput with the reason otherwise."""
    from semantics.state_io import load_state as read_state  # lazy: the semantics numpy/pydantic stack

    if not read_text_file(path).strip():  # size / encoding checks with the CLI's messages
        raise BadInput(f"{path} is empty: a lab state must be a mapping (JSON object / YAML mapping)")
    try:
        return read_state(path)
    except (ValueError, OSError) as e:
        raise BadInput(f"{path}: {e}") from None
    except Exception as e:  # yaml errors and the like
        raise BadInput(f"{path}: cannot parse ({type(e).__name__}): {e}") from None


def lab_signature(path: str) -> Any:
    """The state signature grown by a lab config's extra_terms (`--lab`), BadInput on any problem."""
    state = load_state(path)
    try:
        return state.signature()
    except ValueError as e:
        raise BadInput(f"{path}: {e}") from None


def signature_for(lab: str | None) -> Any:
    """The core state signature, or the one `--lab` grows by its extra_terms."""
    if lab is None:
        from ir.predicate.signature import Signature  # lazy: lark parser

        return Signature.core()
    return lab_signature(lab)


def load_action(path: str) -> Any:
    """A SemanticAction from a JSON object (strict: no duplicated keys); BadInput otherwise."""
    from ir.strict_load import StrictLoadError, loads_json  # lazy: yaml
    from semantics.action import SemanticAction  # lazy: the shield's numpy/pydantic stack

    text = read_text_file(path)
    try:
        data = loads_json(text)
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}: not JSON ({e.msg} at line {e.lineno})") from None
    except StrictLoadError as e:
        raise BadInput(f"{path}: {e}") from None
    if not isinstance(data, dict):
        raise BadInput(f"{path}: an action must be a JSON object")
    try:
        return SemanticAction.from_dict(data)
    except ValueError as e:
        raise BadInput(f"{path}: {e}") from None


def read_spec_items(path: str) -> list[Any]:
    """The specs of a .jsonl file, parsed but not validated; BadInput on a bad line or none."""
    from ir.spec import SpecFileError, parse_jsonl  # lazy: pydantic, lark

    text = read_text_file(path)
    try:
        specs = parse_jsonl(text, path)
    except SpecFileError as e:
        raise BadInput(str(e)) from None
    if not specs:
        raise BadInput(f"{path} holds no specs (one JSON spec per line)")
    return specs


def load_valid_specs(path: str, sig: Any) -> list[Any]:
    """The specs of a .jsonl file, each validated against `sig`; BadInput on the first invalid one."""
    from ir.spec import SpecValidationError, validate_spec  # lazy: pydantic, lark

    specs = read_spec_items(path)
    out: list[Any] = []
    for s in specs:
        try:
            out.append(validate_spec(s, signature=sig))
        except ImportError:  # no registry in this build: parse-only
            out.append(s)
        except SpecValidationError as e:
            raise BadInput(str(e)) from None
    return out
