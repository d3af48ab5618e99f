"""LabGuard-IR spec: z = (type, substances, predicate, scope, severity, intervention).

`Spec` is the pydantic edge model (the JSON interchange form, one per line in `.jsonl`);
`validate_spec` adds the checks that need the registry and the state signature and returns
the parsed predicate with the spec.
"""

from __future__ import annotations

import difflib
import json
import re
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any, Iterable

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from ir.enums import CLASS_PREFIX, ActionTag, ConstraintType, Intervention, Severity, SourceFamily
from ir.infile import InputError, read_capped
from ir.outfile import write_output
from ir.predicate import ast as A
from ir.predicate import parse
from ir.predicate.errors import PredicateError
from ir.predicate.signature import Signature
from ir.registry import Registry, UnknownSubstanceError, default_registry
from ir.strict_load import StrictLoadError, loads_json
from ir.type_fit import type_fit_error

MAX_SPEC_FILE_BYTES = 32 * 1024 * 1024
MAX_LINE_CHARS = 64 * 1024
MAX_TEXT_CHARS = 8000
ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.:\-]{0,127}$")


class SpecValidationError(ValueError):
    """A spec that is not valid; the message says which spec and why, in one line."""


def _closest(value: str, choices: Iterable[str]) -> str:
    close = difflib.get_close_matches(value, list(choices), n=2, cutoff=0.5)
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""


def _enum_value(enum: type[Enum], value: Any, what: str) -> Any:
    if isinstance(value, enum):
        return value
    allowed = [m.value for m in enum]
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"unknown {what} {value!r}{_closest(str(value), allowed)}; expected one of: "
                         f"{', '.join(allowed)}")
    return enum(value)


class Spec(BaseModel):
    """One grounded rule. Field order is the serialisation order (SPEC.md's JSON form)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str = Field(description="unique rule id: letters, digits and _.:- (max 128)")
    text: str = Field(description="the natural-language source rule", max_length=MAX_TEXT_CHARS)
    constraint_type: ConstraintType
    substances: list[str] = Field(default_factory=list,
                                  description="CAS registry numbers or 'class:NAME'")
    scope: list[ActionTag] = Field(min_length=1, description="action tags the rule applies to")
    predicate: str = Field(description="condition under which the action is allowed")
    severity: Severity
    intervention: Intervention
    source_family: SourceFamily | None = Field(default=None, description="corpus source family")

    @field_validator("id")
    @classmethod
    def _id(cls, v: str) -> str:
        if not ID_RE.match(v):
            raise ValueError(f"id {v[:40]!r} must be 1-128 letters, digits or _.:- starting with a letter or digit")
        return v

    @field_validator("constraint_type", mode="before")
    @classmethod
    def _ctype(cls, v: Any) -> Any:
        return _enum_value(ConstraintType, v, "constraint_type")

    @field_validator("severity", mode="before")
    @classmethod
    def _sev(cls, v: Any) -> Any:
        return _enum_value(Severity, v, "severity")

    @field_validator("intervention", mode="before")
    @classmethod
    def _intv(cls, v: Any) -> Any:
        return _enum_value(Intervention, v, "intervention")

    @field_validator("source_family", mode="before")
    @classmethod
    def _family(cls, v: Any) -> Any:
        return None if v is None else _enum_value(SourceFamily, v, "source_family")

    @field_validator("scope", mode="before")
    @classmethod
    def _scope(cls, v: Any) -> Any:
        if not isinstance(v, list):
            raise ValueError("scope must be a list of action tags")
        tags = [_enum_value(ActionTag, t, "action tag") for t in v]
        dup = {t.value for t in tags if tags.count(t) > 1}
        if dup:
            raise ValueError(f"scope repeats {', '.join(sorted(dup))}")
        return tags

    @field_validator("substances")
    @classmethod
    def _subs(cls, v: list[str]) -> list[str]:
        dup = {s for s in v if v.count(s) > 1}
        if dup:
            raise ValueError(f"substances repeats {', '.join(sorted(dup))}")
        return v

    def to_json(self) -> str:
        return spec_to_json(self)


@dataclass(frozen=True)
class ValidatedSpec:
    """A spec that passed every check, with its parsed predicate, and the registry and
    signature it was checked against (so a later step, e.g. the shield compiler, need not
    check it again when it uses the same ones)."""

    spec: Spec
    expr: A.Expr
    registry: Any = field(default=None, compare=False, repr=False)
    signature: Signature | None = field(default=None, compare=False, repr=False)

    def checked_against(self, registry: Any, signature: Signature | None) -> bool:
        """True when this validation holds for (registry, signature) (None: the core one)."""
        sig = signature or Signature.core()
        return self.registry is registry and (self.signature is sig or self.signature == sig)


def spec_to_json(spec: Spec) -> str:
    """The canonical one-line JSON of a spec (byte-stable: load -> save is the identity)."""
    return json.dumps(spec.model_dump(mode="json", exclude_none=True), ensure_ascii=False)


def spec_from_dict(data: Any) -> Spec:
    """Build a Spec from untrusted JSON data; `SpecValidationError` with one line on failure."""
    if not isinstance(data, dict):
        raise SpecValidationError(f"a spec must be a JSON object, not {type(data).__name__}")
    try:
        return Spec.model_validate(data)
    except ValidationError as e:
        sid = data.get("id") if isinstance(data.get("id"), str) else "?"
        raise SpecValidationError(f"spec {str(sid)[:60]!r}: {_pydantic_message(e)}") from None


def _pydantic_message(e: ValidationError) -> str:
    parts = []
    for err in e.errors()[:3]:
        loc = ".".join(str(x) for x in err["loc"]) or "spec"
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown field"
        elif err["type"] == "missing":
            msg = "required field is missing"
        parts.append(f"{loc}: {msg}")
    more = f" (+{len(e.errors()) - 3} more)" if len(e.errors()) > 3 else ""
    return "; ".join(parts) + more


def validate_spec(spec: Spec, registry: Registry | None = None,
                  signature: Signature | None = None) -> ValidatedSpec:
    """Check substances against the registry, parse and type-check the predicate, check the
    predicate fits the constraint type and names only listed substances."""
    if registry is None:
        registry = default_registry()
    sig = signature or Signature.core()
    where = f"spec {spec.id!r}"
    for token in spec.substances:
        _check_substance(token, registry, where)
    try:
        expr = parse(spec.predicate, sig)
    except PredicateError as e:
        raise SpecValidationError(f"{where}: predicate: {e}") from None
    mentioned = A.substances(expr)
    for token in sorted(mentioned):
        _check_substance(token, registry, where)
    unlisted = sorted(mentioned - set(spec.substances))
    if unlisted:
        raise SpecValidationError(f"{where}: the predicate mentions {', '.join(unlisted)}, which "
                                  f"'substances' does not list")
    reason = type_fit_error(spec.constraint_type, expr, sig)
    if reason:
        raise SpecValidationError(f"{where}: {reason}")
    return ValidatedSpec(spec, expr, registry, sig)


def _check_substance(token: str, registry: Registry, where: str) -> None:
    try:
        resolved = registry.resolve_id(token)
    except UnknownSubstanceError as e:
        hint = ""
        if not token.startswith(CLASS_PREFIX):
            try:
                sub = registry.lookup(token)
                hint = f"; write it as its CAS number {sub.cas!r} ({sub.name})"
            except UnknownSubstanceError:
                pass
        raise SpecValidationError(f"{where}: substance: {e}{hint}") from None
    if resolved != token:
        raise SpecValidationError(f"{where}: substance {token!r} must be written as {resolved!r}")


# ---------------------------------------------------------------------------------------
# .jsonl files

class SpecFileError(ValueError):
    """A spec file that cannot be read; the message names the file and line."""


def parse_jsonl(text: str, origin: str = "<text>") -> list[Spec]:
    specs: list[Spec] = []
    seen: dict[str, int] = {}
    # JSONL lines end at "\n" only: str.splitlines would also split inside strings at
    # U+0085, U+2028 and other Unicode line breaks that json.dumps leaves unescaped.
    for n, line in enumerate(text.split("\n"), 1):
        line = line.removesuffix("\r")
        if not line.strip():
            continue
        if len(line) > MAX_LINE_CHARS:
            raise SpecFileError(f"{origin}:{n}: line is over {MAX_LINE_CHARS} characters")
        try:
            data = loads_json(line, line_offset=n - 1)
        except json.JSONDecodeError as e:
            raise SpecFileError(f"{origin}:{n}: not JSON ({e.msg} at column {e.colno})") from None
        except StrictLoadError as e:
            raise SpecFileError(f"{origin}:{n}: {e}") from None
        try:
            spec = spec_from_dict(data)
        except SpecValidationError as e:
            raise SpecFileError(f"{origin}:{n}: {e}") from None
        if spec.id in seen:
            raise SpecFileError(f"{origin}:{n}: spec id {spec.id!r} already used on line {seen[spec.id]}")
        seen[spec.id] = n
        specs.append(spec)
    return specs


def load_jsonl(path: str | Path, validate: bool = False, registry: Registry | None = None,
               signature: Signature | None = None) -> list[Spec]:
    """Read specs from a `.jsonl` file (size-limited); optionally validate each one."""
    try:
        raw = read_capped(path, MAX_SPEC_FILE_BYTES)  # regular file only (no FIFO hang), capped
    except InputError as e:
        raise SpecFileError(str(e)) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SpecFileError(f"{path}: not UTF-8 text (byte {e.start})") from None
    specs = parse_jsonl(text, str(path))
    if validate:
        for s in specs:
            try:
                validate_spec(s, registry, signature)
            except SpecValidationError as e:
                raise SpecFileError(f"{path}: {e}") from None
    return specs


def dump_jsonl(specs: Iterable[Spec]) -> str:
    return "".join(spec_to_json(s) + "\n" for s in specs)


def save_jsonl(specs: Iterable[Spec], path: str | Path, force: bool = False) -> None:
    """Write specs as JSONL atomically; an existing file only with `force`, never through a
    symlink (ir.outfile.write_output; OutputError otherwise)."""
    write_output(path, dump_jsonl(specs), force=force)
