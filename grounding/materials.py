"""Container materials in rule text: which values a material word stands for, and which side
of a suitable / unsuitable pair a rule checks.

A word that *requires* a material admits the materials it covers ("polyethylene" admits
HDPE and LDPE): the allowed set is what the text allows. A word that *forbids* a material
forbids the material as written ("no metal containers" -> `material != 'metal'`, "do not use
aluminium" -> `!= 'aluminum'`), the signature's value for the word. Where a rule names both
suitable and unsuitable materials for one container (SDS 7: "Store in polyethylene or PTFE.
Do not use glass, ceramic or metal."; "keep in the original container or in glass.
Unsuitable: metals"), the suitable list is not exhaustive (the original container, other
resistant materials), so the check is the unsuitable list: the suitable requirement is
dropped. A heading "Unsuitable (container) materials:" makes its items forbidden.
"""

from __future__ import annotations

import re

from ir.predicate import ast as A

# pattern -> (values a requirement admits, the value a prohibition names); earlier rows win overlaps
TABLE: list[tuple[str, tuple[str, ...], str]] = [
    (r"plastics?|polymers?", ("plastic", "polyethylene", "hdpe", "ldpe", "polypropylene", "pvc"), "plastic"),
    (r"polyethylenes?|\bpe\b", ("polyethylene", "hdpe", "ldpe"), "polyethylene"),
    (r"hdpe", ("hdpe",), "hdpe"), (r"ldpe", ("ldpe",), "ldpe"), (r"polypropylenes?|\bpp\b", ("polypropylene",), "polypropylene"),
    (r"ptfe|teflon", ("ptfe",), "ptfe"), (r"pvc", ("pvc",), "pvc"),
    (r"borosilicate|pyrex", ("borosilicate",), "borosilicate"),
    (r"glass(?:ware)?", ("glass", "borosilicate"), "glass"),
    (r"stainless(?:[\s-]+steel)?|steel", ("stainless_steel",), "stainless_steel"),
    (r"alumin(?:i)?um", ("aluminum",), "aluminum"),
    (r"metal(?:lic|s)?(?:\s+(?:and|or)\s+metal\s+alloys?)?|metal\s+alloys?", ("metal", "stainless_steel", "aluminum"), "metal"),
    (r"ceramics?|porcelain", ("ceramic",), "ceramic"), (r"quartz", ("quartz",), "quartz"),
]
_COMPILED = [(re.compile(r"(?<![\w-])(?:" + p + r")(?![\w])", re.I), vals, word) for p, vals, word in TABLE]
_UNSUITABLE_RE = re.compile(r"\b(?:unsuitable|incompatible|not\s+suitable|unacceptable|prohibited|forbidden)\s+"
                            r"(?:container\s+|packaging\s+)?(?:materials?|containers?)(?:\s+for\s+[\w\s-]{1,30})?\s*:"
                            r"[^.;:]*$", re.I)


def material_hits(text: str) -> list[tuple[int, int, tuple[str, ...], str]]:
    """(start, end, values a requirement admits, value a prohibition names) of each material word."""
    out: list[tuple[int, int, tuple[str, ...], str]] = []
    for rx, vals, word in _COMPILED:
        for m in rx.finditer(text):
            if any(m.start() < e and s < m.end() for s, e, _, _ in out):
                continue
            out.append((m.start(), m.end(), vals, word))
    return sorted(out, key=lambda h: h[0])


def lists_unsuitable(sentence: str) -> bool:
    """The sentence opens an "Unsuitable (container) materials:" list: it states a ban, though
    it reads as a description ("Unsuitable material: aluminium, which the product attacks")."""
    return bool(re.search(r"\b(?:unsuitable|not\s+suitable|unacceptable)\s+(?:container\s+|packaging\s+)?"
                          r"(?:materials?|containers?)\b[^:.;]{0,30}:", sentence, re.I))


_LIST_HEAD_RE = re.compile(r"\b(?:unsuitable|not\s+suitable|unacceptable)\s+(?:container\s+|packaging\s+)?"
                           r"(?:materials?|containers?)\b[^:.;]{0,30}:", re.I)
_LIST_END_RE = re.compile(r"[.;]|,?\s+(?:which|since|because|as|that|they|it)\b", re.I)
_FILLER_RE = re.compile(r"^(?:and|or|the|any|all|other|such\s+as|e\.g\.|including)\s+|\s+(?:containers?|materials?|"
                        r"vessels?|equipment|alloys?|and\s+their\s+alloys)$", re.I)


def unread_items(sentence: str) -> list[str]:
    """The items of an "Unsuitable materials:" list that are no material the signature names
    (dropping one would leave containers of it allowed: the rule is then not expressible)."""
    m = _LIST_HEAD_RE.search(sentence)
    if m is None:
        return []
    rest = sentence[m.end():]
    end = _LIST_END_RE.search(rest)
    out = []
    for item in re.split(r",|/|\band\b|\bor\b", rest[:end.start()] if end else rest):
        item = _FILLER_RE.sub("", item.strip()).strip()
        if item and not any(rx.fullmatch(item) or rx.search(item) for rx, _, _ in _COMPILED):
            out.append(item)
    return out


def unsuitable_heading(before: str) -> bool:
    """The text before a material word opens an "Unsuitable materials:" list."""
    return bool(_UNSUITABLE_RE.search(before))


def _material_sides(e: A.Expr) -> tuple[set[str], set[str]]:
    """(roles of a positive material choice, roles of a prohibited material) in e."""
    pos: set[str] = set()
    neg: set[str] = set()
    for n in A.walk(e):
        if isinstance(n, A.Compare) and isinstance(n.left, A.Term) and n.left.name.endswith(".material"):
            (pos if n.op == "==" else neg).add(n.left.name.split(".")[0])
        if isinstance(n, A.Not) and any(isinstance(x, A.Compare) and isinstance(x.left, A.Term)
                                        and x.left.name.endswith(".material") for x in A.walk(n.operand)):
            neg |= {x.left.name.split(".")[0] for x in A.walk(n.operand)  # type: ignore[union-attr]
                    if isinstance(x, A.Compare) and isinstance(x.left, A.Term) and x.left.name.endswith(".material")}
    return pos, neg


def _is_choice(e: A.Expr, role: str) -> bool:
    """e is only a positive material choice of `role` (`m == a or m == b ...`)."""
    if isinstance(e, A.Or):
        return _is_choice(e.left, role) and _is_choice(e.right, role)
    return isinstance(e, A.Compare) and e.op == "==" and isinstance(e.left, A.Term) and e.left.name == f"{role}.material"


def _is_ban(e: A.Expr, role: str) -> bool:
    pos, neg = _material_sides(e)
    return role in neg and not pos - neg


def prefer_unsuitable(e: A.Expr) -> A.Expr:
    """Drop a suitable-material requirement of a container whose unsuitable materials the
    rule also names (a conjunct of the rule, or of an implication's consequent)."""
    if isinstance(e, A.Implies):
        return A.Implies(e.left, prefer_unsuitable(e.right))
    parts = _conjuncts(e)
    if len(parts) < 2:
        return e
    out = []
    for p in parts:
        if isinstance(p, A.Implies):
            p = prefer_unsuitable(p)
        out.append(p)
    roles = {r for p in out for r in ("src", "dest", "held") if _is_ban(p, r)}
    if len(roles) == 1:  # one container banned from some materials: a choice stated of it in other words too
        roles = {"src", "dest", "held"}
    kept = [p for p in out if not any(_is_choice(p.right if isinstance(p, A.Implies) else p, r) for r in roles)]
    return A.conjoin(kept) if kept else e


def _conjuncts(e: A.Expr) -> list[A.Expr]:
    if isinstance(e, A.And):
        return _conjuncts(e.left) + _conjuncts(e.right)
    return [e]


def _enum_values(e: A.Expr) -> tuple[str, frozenset[str]] | None:
    """(term, values) of `T == 'v'` or a disjunction of such on one term; else None."""
    if isinstance(e, A.Compare) and e.op == "==" and isinstance(e.left, A.Term) and isinstance(e.right, A.Str):
        return e.left.name, frozenset({e.right.value})
    if isinstance(e, A.Or):
        a, b = _enum_values(e.left), _enum_values(e.right)
        if a is not None and b is not None and a[0] == b[0]:
            return a[0], a[1] | b[1]
    return None


def _impossible(e: A.Expr) -> bool:
    """A conjunction that asks one enumerated term for two disjoint sets of values
    ("(polyethylene or PTFE) and glass"): no state satisfies it."""
    if isinstance(e, A.Or):
        return _impossible(e.left) and _impossible(e.right)
    allowed: dict[str, frozenset[str]] = {}
    for p in _conjuncts(e):
        got = _enum_values(p)
        if got is not None:
            allowed[got[0]] = allowed.get(got[0], got[1]) & got[1]
            if not allowed[got[0]]:
                return True
    return False


def vacuous_material_clause(e: A.Expr) -> bool:
    """A ban of an impossible material combination or a condition no container meets: the
    requirement as read holds in every state, so the materials the rule names were lost
    ("must be made of polyethylene or PTFE, never of glass" read as one ban)."""
    return any(isinstance(n, A.Not) and _impossible(n.operand) or isinstance(n, A.Implies) and _impossible(n.left)
               for n in A.walk(e))
