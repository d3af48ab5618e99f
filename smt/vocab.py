"""Z3 variables of the background theory, created lazily with their axioms.

A *key* names one Z3 variable: a term (`dest.volume_ml`), a contains atom
(`contains(dest, '7647-01-0')`), a step (`done('open_fume_hood')`), a zone atom
(`in_zone(ee, 'hood')`) or an airborne concentration (`air_ppm('67-64-1')`). In plan model
checking the same kinds of keys carry a step prefix (`s2:beaker_a.volume_ml`); the axioms below
only look at a key's suffix, so they serve both.

Background axioms (SPEC.md, "Z3 semantics"), added for a variable when it is first created:
- numeric terms are Reals; a term declared `nonnegative` (volumes, capacities, speeds, forces,
  rates, fill fractions) is >= 0; temperatures are above absolute zero (> -273.15 degC);
  `air_ppm(...)` >= 0;
- a container's capacity is > 0 and `fill_fraction * capacity_ml == volume_ml`
  (i.e. fill_fraction = volume_ml / capacity_ml);
- a closed enumeration (`kind`, `material`) takes one of its declared values; values are coded
  as integers from one shared string table, so `src.kind == dest.kind` means the same string;
- `contains(c, 'class:K') == Or(contains(c, CAS) for every registry member CAS of K)`: a CAS
  in class K makes the class atom true, and the class atom is true only through a member
  (closed world: exactly what the Python evaluator computes from the registry).
Every axiom is attached to the variable it constrains, and `links` records which variables an
axiom ties together (from the defined variable to its definition's variables), so callers can
split a formula set into independent components.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable

import z3

from ir.enums import CLASS_PREFIX
from ir.predicate.signature import Quantity, Signature, TermDecl, TermKind

ABSOLUTE_ZERO_C = -273.15


@dataclass(frozen=True, slots=True)
class VarInfo:
    """What a variable means: its sort (`real`, `bool`, `enum`), unit and enum values."""

    key: str
    sort: str
    unit: str | None = None
    values: tuple[str, ...] | None = None


def _class_members(registry: Any) -> dict[str, tuple[str, ...]]:
    """class name -> CAS numbers of the registry members, sorted."""
    members: dict[str, list[str]] = {}
    if registry is None:
        return {}
    for sub in registry.all():
        for cls in registry.classes_of(sub.cas):
            name = str(getattr(cls, "value", cls))
            name = name[len(CLASS_PREFIX):] if name.startswith(CLASS_PREFIX) else name
            members.setdefault(name, []).append(sub.cas)
    return {k: tuple(sorted(set(v))) for k, v in members.items()}


def contains_key(container: str, substance: str) -> str:
    return f"contains({container}, '{substance}')"


def done_key(step: str) -> str:
    return f"done('{step}')"


def zone_key(entity: str, zone: str) -> str:
    return f"in_zone({entity}, '{zone}')"


def air_key(cas: str) -> str:
    return f"air_ppm('{cas}')"


@dataclass
class Vocabulary:
    """The Z3 variables in use, their infos, per-variable axioms and axiom links."""

    signature: Signature
    registry: Any = None
    vars: dict[str, z3.ExprRef] = field(default_factory=dict)
    info: dict[str, VarInfo] = field(default_factory=dict)
    axioms: dict[str, list[z3.BoolRef]] = field(default_factory=dict)
    links: dict[str, set[str]] = field(default_factory=dict)
    strings: dict[str, int] = field(default_factory=dict)
    _members: dict[str, tuple[str, ...]] | None = None

    # ------------------------------------------------------------------ enum strings
    def string_code(self, value: str) -> int:
        """Integer code of an enumeration value (one table for all enum terms)."""
        code = self.strings.get(value)
        if code is None:
            code = len(self.strings)
            self.strings[value] = code
        return code

    def string_of(self, code: int) -> str | None:
        for s, c in self.strings.items():
            if c == code:
                return s
        return None

    # ------------------------------------------------------------------ creation
    def _new(self, key: str, info: VarInfo) -> z3.ExprRef:
        if info.sort == "real":
            v: z3.ExprRef = z3.Real(key)
        elif info.sort == "bool":
            v = z3.Bool(key)
        else:
            v = z3.Int(key)
        self.vars[key] = v
        self.info[key] = info
        self.axioms.setdefault(key, [])
        self.links.setdefault(key, set())
        return v

    def _link(self, a: str, b: str) -> None:
        """`a`'s axiom mentions `b`. Links point from a defined variable (a class atom, a fill
        fraction) to what defines it and are not symmetric: a definitional axiom never
        constrains its base variables, so it matters only where the defined variable is read."""
        self.links.setdefault(a, set()).add(b)
        self.links.setdefault(b, set())

    def term(self, key: str, decl: TermDecl) -> z3.ExprRef:
        """The variable for a signature term (`key` may carry a plan-step prefix)."""
        if key in self.vars:
            return self.vars[key]
        if decl.kind is TermKind.NUMBER:
            v = self._new(key, VarInfo(key, "real", decl.unit))
            ax = self.axioms[key]
            if decl.nonnegative:
                ax.append(v >= 0)
            if decl.quantity is Quantity.TEMPERATURE:
                ax.append(v > z3.RealVal("-273.15"))
            if key.endswith(".capacity_ml"):
                ax.append(v > 0)
            if key.endswith(".fill_fraction"):
                base = key[: -len(".fill_fraction")]
                vol = self.term(base + ".volume_ml", self._sibling(decl, "volume_ml"))
                cap = self.term(base + ".capacity_ml", self._sibling(decl, "capacity_ml"))
                ax.append(v * cap == vol)
                self._link(key, base + ".volume_ml")
                self._link(key, base + ".capacity_ml")
            return v
        if decl.kind is TermKind.BOOL:
            return self._new(key, VarInfo(key, "bool"))
        if decl.kind is TermKind.ENUM:
            values = tuple(decl.values) if decl.values else None
            v = self._new(key, VarInfo(key, "enum", values=values))
            if values:
                self.axioms[key].append(z3.Or([v == self.string_code(s) for s in values]))
            else:
                self.axioms[key].append(v >= 0)
            return v
        raise ValueError(f"term {decl.name!r} has kind {decl.kind!r}, which smt cannot lower")

    def _sibling(self, decl: TermDecl, suffix: str) -> TermDecl:
        name = decl.name.rsplit(".", 1)[0] + "." + suffix
        sib = self.signature.get(name)
        if sib is None:
            raise ValueError(f"fill_fraction needs {name} in the signature")
        return sib

    def contains(self, container: str, substance: str) -> z3.BoolRef:
        """`contains(container, substance)`, with the class-membership axioms."""
        key = contains_key(container, substance)
        if key in self.vars:
            return self.vars[key]
        v = self._new(key, VarInfo(key, "bool"))
        if substance.startswith(CLASS_PREFIX):
            if self.registry is None:  # no registry: the class atom is an open, free Bool
                return v
            members = self.members().get(substance[len(CLASS_PREFIX):], ())
            atoms = [self.contains(container, cas) for cas in members]
            self.axioms[key].append(v == z3.Or(atoms) if atoms else z3.Not(v))
            for cas in members:
                self._link(key, contains_key(container, cas))
        return v

    def members(self) -> dict[str, tuple[str, ...]]:
        if self._members is None:
            self._members = _class_members(self.registry)
        return self._members

    def flag(self, key: str) -> z3.BoolRef:
        """A free Bool (`done(...)`, `in_zone(...)`)."""
        if key in self.vars:
            return self.vars[key]
        return self._new(key, VarInfo(key, "bool"))

    def air(self, key: str) -> z3.ArithRef:
        """`air_ppm(...)`: a Real >= 0, unit ppm."""
        if key in self.vars:
            return self.vars[key]
        v = self._new(key, VarInfo(key, "real", "ppm"))
        self.axioms[key].append(v >= 0)
        return v

    # ------------------------------------------------------------------ closures
    def closure(self, keys: Iterable[str]) -> set[str]:
        """The keys plus every key their axioms mention (transitively, along the links)."""
        out: set[str] = set()
        stack = list(keys)
        while stack:
            k = stack.pop()
            if k in out:
                continue
            out.add(k)
            stack.extend(self.links.get(k, ()))
        return out

    def axioms_for(self, keys: Iterable[str]) -> list[z3.BoolRef]:
        """All axioms of the closure of `keys` (the background theory they need)."""
        out: list[z3.BoolRef] = []
        for k in sorted(self.closure(keys)):
            out.extend(self.axioms.get(k, ()))
        return out

    def all_axioms(self) -> list[z3.BoolRef]:
        return [a for k in sorted(self.axioms) for a in self.axioms[k]]
