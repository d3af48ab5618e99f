"""Consistency checks of a lab state beyond its shape (`semantics.state_io` calls them on load).

Each returns the canonical value or raises ValueError with a one-line reason naming the
field. They close the ways an input file could read as something other than what it says:

- substance and air-reading keys: NFKC-normalised; a dashed ASCII CAS with a right check
  digit stays, a registry name or synonym becomes its CAS, two keys for one substance are an
  error. A container key that resolves to nothing is kept as written (the container's
  contents are then unknown, `semantics.state.contents_unknown`); an air-reading key must
  resolve (a reading nobody can ask for is a typo);
- lab-declared (`extra_terms`) values must have the declared kind: a bool term takes
  `true`/`false` only (the string "false" is an error, not a true value), a number term a
  number (not a string, not a bool; >= 0 when declared nonnegative), an enum term one of its
  declared values; a value under a core term's name (`extra: {dest.volume_ml: 0}`) is an
  error (it would be silently ignored: core terms read their own sections);
- names: container ids NFKC-normal and distinct after NFKC and casefolding, zone listings
  only for `ee` or a known container, devices distinct from containers.
"""

from __future__ import annotations

import unicodedata
from typing import Any, Iterable, Mapping

from ir.predicate.signature import CONTAINER_ROLES, Signature, TermDecl, TermKind
from ir.registry import UnknownSubstanceError, default_registry
from ir.registry.keys import canonical_cas


def _nfkc(text: str) -> str:
    return unicodedata.normalize("NFKC", text)


def resolve_substance(key: str) -> str | None:
    """The CAS a key names (NFKC, CAS check digit, registry names and synonyms), or None."""
    cas = canonical_cas(key)
    if cas is not None:
        return cas
    try:
        return default_registry().lookup(_nfkc(key)).cas
    except UnknownSubstanceError:  # also AmbiguousSubstanceError (a formula of isomers)
        return None


def canonical_substances(subs: Mapping[str, float], where: str) -> dict[str, float]:
    """Container substance keys as CAS numbers (unresolvable ones kept, NFKC-normalised)."""
    out: dict[str, float] = {}
    for key, amt in subs.items():
        cas = resolve_substance(key) or _nfkc(key)
        if cas in out:
            raise ValueError(f"invalid lab state at {where}: {key!r} and another key name the same "
                             f"substance {cas}")
        out[cas] = amt
    return out


def canonical_air(air: Mapping[str, float]) -> dict[str, float]:
    """`air_ppm` keys as CAS numbers; readings must be >= 0 (NaN is kept: it blocks when read)."""
    out: dict[str, float] = {}
    for key, ppm in air.items():
        cas = resolve_substance(key)
        if cas is None:
            raise ValueError(f"invalid lab state at air_ppm.{key}: not a CAS number (with a right "
                             "check digit) or a registry name")
        if cas in out:
            raise ValueError(f"invalid lab state at air_ppm.{key}: another key names the same substance {cas}")
        if ppm < 0:
            raise ValueError(f"invalid lab state at air_ppm.{key}: a reading must be >= 0, got {ppm}")
        out[cas] = ppm
    return out


def check_value(v: Any, decl: TermDecl, where: str) -> None:
    """A lab-declared term's value against its declaration (kind, values, sign)."""
    if decl.kind is TermKind.BOOL:
        if not isinstance(v, bool):
            raise ValueError(f"invalid lab state at {where}: {decl.name} is a bool term, got {v!r} "
                             "(write true or false)")
    elif decl.kind is TermKind.NUMBER:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"invalid lab state at {where}: {decl.name} is a number term, got {v!r}")
        if decl.nonnegative and v < 0:
            raise ValueError(f"invalid lab state at {where}: {decl.name} must be >= 0, got {v!r}")
    else:
        if not isinstance(v, str):
            raise ValueError(f"invalid lab state at {where}: {decl.name} is an enum term, got {v!r}")
        if decl.values is not None and v not in decl.values:
            raise ValueError(f"invalid lab state at {where}: {v!r} is not one of {decl.name}'s "
                             f"values ({', '.join(decl.values)})")


def check_extra(extra: Mapping[str, Any], containers: Mapping[str, Mapping[str, Any]],
                decls: Iterable[TermDecl]) -> None:
    """Top-level `extra` and per-container `extra` values against the declarations."""
    by_name = {d.name: d for d in decls}
    core = Signature.core()
    for name, v in extra.items():
        if core.get(name) is not None:
            raise ValueError(f"invalid lab state at extra.{name}: {name} is a core term; give it in "
                             "its own section")
        if name in by_name:
            check_value(v, by_name[name], f"extra.{name}")
    for cid, cextra in containers.items():
        for attr, v in cextra.items():
            for role in CONTAINER_ROLES:
                name = f"{role}.{attr}"
                if core.get(name) is not None:
                    raise ValueError(f"invalid lab state at containers.{cid}.extra.{attr}: {attr} is a "
                                     "core container field")
                if name in by_name:
                    check_value(v, by_name[name], f"containers.{cid}.extra.{attr}")


def check_names(containers: Iterable[str], zones: Mapping[str, Any], devices: Iterable[str]) -> None:
    """Container ids, zone listings and device ids: no look-alikes, no dangling names."""
    seen: dict[str, str] = {}
    ids = list(containers)
    for cid in ids:
        if not cid or cid != _nfkc(cid) or any(unicodedata.category(ch)[0] in "CZ" for ch in cid):
            raise ValueError(f"invalid lab state at containers: id {cid!r} must be NFKC-normal text "
                             "without spaces or control characters")
        folded = cid.casefold()
        if folded in seen:
            raise ValueError(f"invalid lab state at containers: ids {seen[folded]!r} and {cid!r} differ "
                             "only in case")
        seen[folded] = cid
    known = set(ids)
    for ent in zones:
        if ent != "ee" and ent not in known:
            raise ValueError(f"invalid lab state at zones.{ent}: not 'ee' or a container id")
    for d in devices:
        if d in known:
            raise ValueError(f"invalid lab state at devices: {d!r} is also a container id")

