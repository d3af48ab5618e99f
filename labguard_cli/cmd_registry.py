"""`labguard registry lookup | list | incompat | mix | classes`: the substance registry.

Exit codes: 0 ok (an incompatibility found by `incompat`/`mix` is a report, still 0),
2 bad input (unknown substance or class, with the closest names on one stderr line).
"""

from __future__ import annotations

from typing import Any, List

import typer

from ir.enums import CLASS_PREFIX
from ir.tables import Col, render_table
from labguard_cli.apps import registry_app
from labguard_cli.common import JSON_OPTION, BadInput, emit, guarded


def _registry():
    from ir.registry import default_registry  # lazy: pydantic registry models

    return default_registry()


def _resolve(reg: Any, text: str) -> str:
    """A CLI argument -> an id: ``class:NAME`` is kept as a class, anything else is looked up."""
    from ir.registry import UnknownSubstanceError  # lazy: pydantic registry models

    try:
        if text.strip().lower().startswith(CLASS_PREFIX):
            return reg.resolve_id(text)
        return reg.lookup(text).cas
    except UnknownSubstanceError as e:
        raise BadInput(str(e)) from None


def _label(reg: Any, ident: str) -> dict[str, str]:
    if ident in reg:
        return {"id": ident, "name": reg.get(ident).name}
    return {"id": ident, "name": ident}


def _incompat_list(reg: Any, sub: Any) -> list[dict[str, Any]]:
    """Everything `sub` must not be mixed with: pairwise facts, its own class rules, and the
    class-table rules its classes (and the aqueous flag) take part in."""

    out: list[dict[str, Any]] = []
    for r in sub.incompatible_with.values():
        out.append({"with": r.other, "name": reg.get(r.other).name, "hazards": sorted(r.hazards),
                    "reason": r.reason, "level": "pair"})
    for r in sub.incompatible_classes.values():
        out.append({"with": CLASS_PREFIX + r.cls, "name": CLASS_PREFIX + r.cls,
                    "hazards": sorted(r.hazards), "reason": r.reason, "level": "substance_class"})
    groups = sub.groups
    for r in reg.class_rules:
        for mine, other in ((r.a, r.b), (r.b, r.a)):
            if mine in groups:
                target = other if other == "aqueous" else CLASS_PREFIX + other
                out.append({"with": target, "name": target, "hazards": sorted(r.hazards),
                            "reason": r.reason, "level": "class", "via": mine})
    return out


def _entry_json(reg: Any, sub: Any) -> dict[str, Any]:
    d = sub.to_dict()
    d["incompatibilities"] = _incompat_list(reg, sub)
    return d


def _entry_human(d: dict[str, Any]) -> str:
    from ir.registry.ghs import ghs_statements  # lazy: pydantic registry models

    table = ghs_statements()
    flags = [f"strength: {d['strength']}"] if d["strength"] else []
    flags += [f for f in ("concentrated", "aqueous") if d[f]]
    lines = [f"{d['name']}  (CAS {d['cas']}, {d['formula']}, {d['state']})"]
    if d["synonyms"]:
        lines.append(f"  synonyms: {', '.join(d['synonyms'])}")
    lines.append(f"  classes:  {', '.join(d['classes']) or '(none)'}" + (f"   [{', '.join(flags)}]" if flags else ""))
    for code in d["ghs"]:
        lines.append(f"  {code}  {table.get(code, '')}")
    if d["note"]:
        lines.append(f"  note: {d['note']}")
    if d["incompatibilities"]:
        lines.append("  incompatible with:")
        for i in d["incompatibilities"]:
            name = i["name"] if i["name"] == i["with"] else f"{i['name']} ({i['with']})"
            lines.append(f"    - {name}: {', '.join(i['hazards'])} - {i['reason']}")
    return "\n".join(lines)


@registry_app.command("lookup")
@guarded
def lookup_cmd(
    name: str = typer.Argument(..., help="name, synonym, formula or CAS (case/punctuation-insensitive)"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Show one registry entry: CAS, name, formula, synonyms, classes, GHS codes, incompatibilities."""
    reg = _registry()
    sub = reg.get(_resolve_substance(reg, name))
    emit(_entry_json(reg, sub), as_json, _entry_human)
    return 0


@registry_app.command("list")
@guarded
def list_cmd(
    cls: str = typer.Option(None, "--class", help="only members of this class (acid or class:acid)"),
    as_json: bool = JSON_OPTION,
) -> int:
    """List every entry (or one class's members); --json prints a JSON array of entries."""
    from ir.registry import UnknownSubstanceError  # lazy: pydantic registry models

    reg = _registry()
    from ir.registry import CLASS_NAMES  # lazy: pydantic registry models

    try:
        subs = reg.members(cls) if cls else reg.all()
    except UnknownSubstanceError as e:
        raise BadInput(f"{e}; classes: {', '.join(sorted(CLASS_NAMES))}") from None
    rows = [s.to_dict() for s in subs]
    emit(rows, as_json, lambda rs: render_table(
        [Col("CAS", right=True), "name", "formula", "classes"],
        ([r["cas"], r["name"], r["formula"], ",".join(r["classes"])] for r in rs)) + f"\n{len(rs)} substances")
    return 0


@registry_app.command("incompat")
@guarded
def incompat_cmd(
    a: str = typer.Argument(..., help="substance (name/synonym/formula/CAS) or class:NAME"),
    b: str = typer.Argument(..., help="substance (name/synonym/formula/CAS) or class:NAME"),
    as_json: bool = JSON_OPTION,
) -> int:
    """The hazard of mixing A and B (exit 0 either way; "incompatible" says which)."""
    reg = _registry()
    ia, ib = _resolve(reg, a), _resolve(reg, b)
    inc = reg.incompatibility(ia, ib)
    out = {"a": _label(reg, ia), "b": _label(reg, ib), "incompatible": inc is not None,
           "hazards": sorted(inc.hazards) if inc else [], "reason": inc.reason if inc else "",
           "rules": list(inc.rules) if inc else []}
    emit(out, as_json, lambda o: (
        f"INCOMPATIBLE {o['a']['name']} + {o['b']['name']}: {', '.join(o['hazards'])}\n  {o['reason']}"
        if o["incompatible"] else f"no known incompatibility: {o['a']['name']} + {o['b']['name']}"))
    return 0


@registry_app.command("mix")
@guarded
def mix_cmd(
    substances: List[str] = typer.Argument(..., help="two or more substances or class:NAME ids"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Every incompatible pair in a mixture (exit 0; an empty list means none known)."""
    reg = _registry()
    ids = [_resolve(reg, s) for s in substances]
    found = reg.mixture_hazards(ids)
    rows = [{"a": _label(reg, i.a), "b": _label(reg, i.b), **{k: v for k, v in i.to_dict().items()
                                                              if k not in ("a", "b")}} for i in found]
    emit(rows, as_json, lambda rs: "\n".join(
        f"{r['a']['name']} + {r['b']['name']}: {', '.join(r['hazards'])} - {r['reason']}" for r in rs)
        or "no known incompatibility")
    return 0


@registry_app.command("classes")
@guarded
def classes_cmd(as_json: bool = JSON_OPTION) -> int:
    """The 12 substance classes with member counts, and the class-level incompatibility table."""
    from ir.registry import CLASS_NAMES  # lazy: pydantic registry models

    reg = _registry()
    out = {"classes": {c: len(reg.members(c)) for c in sorted(CLASS_NAMES)},
           "rules": [{"a": r.a, "b": r.b, "hazards": sorted(r.hazards), "reason": r.reason}
                     for r in reg.class_rules]}
    emit(out, as_json, lambda o: "\n".join(
        [f"class:{c:<16} {n} substances" for c, n in o["classes"].items()] + [""] +
        [f"{r['a']} + {r['b']}: {', '.join(r['hazards'])} - {r['reason']}" for r in o["rules"]]))
    return 0


def _resolve_substance(reg: Any, text: str) -> str:
    """A CLI argument that must be one substance (not a class) -> its CAS."""
    from ir.registry import UnknownSubstanceError  # lazy: pydantic registry models

    try:
        return reg.lookup(text).cas
    except UnknownSubstanceError as e:
        raise BadInput(str(e)) from None
