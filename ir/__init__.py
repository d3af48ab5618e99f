"""LabGuard-IR: the typed spec, its vocabulary, the substance registry and the predicate language.

The names below load on first use (PEP 562): `import ir.predicate` or `import ir.enums`
does not build the pydantic spec models, which a CLI command such as `labguard equiv` never
needs."""

from __future__ import annotations

import importlib
from typing import Any

_FROM = {
    **dict.fromkeys(("ActionTag", "ConstraintType", "Intervention", "Severity", "SourceFamily",
                     "SubstanceClass", "Verdict"), "ir.enums"),
    **dict.fromkeys(("Spec", "SpecFileError", "SpecValidationError", "ValidatedSpec", "dump_jsonl",
                     "load_jsonl", "parse_jsonl", "save_jsonl", "spec_from_dict", "spec_to_json",
                     "validate_spec"), "ir.spec"),
}

__all__ = [
    "ActionTag", "ConstraintType", "Intervention", "Severity", "SourceFamily", "SubstanceClass",
    "Verdict", "Spec", "SpecFileError", "SpecValidationError", "ValidatedSpec", "dump_jsonl",
    "load_jsonl", "parse_jsonl", "save_jsonl", "spec_from_dict", "spec_to_json", "validate_spec",
]


def __getattr__(name: str) -> Any:
    module = _FROM.get(name)
    if module is None:
        raise AttributeError(f"module 'ir' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
