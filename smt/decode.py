"""Z3 models back to lab-state terms: `{"dest.temperature_c": 80.0, ...}` plus units."""

from __future__ import annotations

from typing import Iterable

import z3

from .vocab import Vocabulary

Value = bool | float | str | None


def real_value(v: z3.ExprRef) -> float:
    """A model's real value as a float (algebraic numbers to 12 decimals)."""
    if z3.is_rational_value(v):
        frac = v.as_fraction()
        return float(frac.numerator) / float(frac.denominator)
    if z3.is_algebraic_value(v):
        return float(v.as_decimal(12).rstrip("?"))
    raise ValueError(f"model value {v} is not a number")


def decode(model: z3.ModelRef, vocab: Vocabulary, keys: Iterable[str]) -> dict[str, Value]:
    """Values of `keys` in `model`, sorted by key; of the variables that axioms tie in
    (a class atom's members, a fill fraction's volume and capacity) the numbers and the true
    atoms are listed too."""
    direct = set(keys)
    out: dict[str, Value] = {}
    for key in sorted(vocab.closure(direct)):
        var = vocab.vars.get(key)
        if var is None:
            continue
        info = vocab.info[key]
        val = model.eval(var, model_completion=True)
        if info.sort == "real":
            out[key] = real_value(val)
        elif info.sort == "bool":
            if key in direct or z3.is_true(val):
                out[key] = z3.is_true(val)
        else:
            code = val.as_long()
            s = vocab.string_of(code)
            out[key] = s if s is not None else f"<a value other than {sorted(vocab.strings)}>"
    return out


def units(vocab: Vocabulary, keys: Iterable[str]) -> dict[str, str]:
    """Unit of each numeric key among `keys` (closure included)."""
    out: dict[str, str] = {}
    for key in sorted(vocab.closure(keys)):
        info = vocab.info.get(key)
        if info is not None and info.unit:
            out[key] = info.unit
    return out


