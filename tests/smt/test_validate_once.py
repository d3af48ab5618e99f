"""`verify` validates each spec once: the shield compiler trusts a `ValidatedSpec` checked
against the same registry and signature, and re-checks one checked against others."""

from __future__ import annotations

from pathlib import Path

import pytest

import ir.spec
import semantics.meaning
from ir.predicate import Signature
from ir.registry import default_registry
from ir.registry.loader import load_registry
from ir.spec import load_jsonl, validate_spec
from shield.compiler import compile_spec
from smt.verify import verify_specs

EX = Path(__file__).resolve().parents[2] / "examples"


def test_each_spec_is_validated_once(monkeypatch: pytest.MonkeyPatch) -> None:
    specs = [validate_spec(s) for s in load_jsonl(EX / "sop" / "pour_heat_specs.jsonl")]
    calls: list[str] = []
    real = ir.spec.validate_spec

    def counting(spec, *a, **kw):  # type: ignore[no-untyped-def]
        calls.append(spec.id)
        return real(spec, *a, **kw)

    monkeypatch.setattr(ir.spec, "validate_spec", counting)
    monkeypatch.setattr(semantics.meaning, "validate_spec", counting)  # the compiler's validation
    rep = verify_specs(specs)
    assert rep.semantics == "monitor" and calls == []
    compile_spec(specs[0], default_registry(), Signature.core())
    assert calls == []
    sig = Signature.core().extend([])  # an equal signature: still trusted
    compile_spec(specs[0], default_registry(), sig)
    assert calls == []
    compile_spec(specs[0], load_registry(), Signature.core())  # another registry: checked again
    assert calls == [specs[0].spec.id]
