"""Substance mentions in rule text, normalised through the registry (rule-based, not learned).

Names and synonyms match case-insensitively on their registry key (`ir.registry.keys.normalize`);
formulas match only with their exact case ("NO" is nitric oxide, "no" is a word), and a bare
one-letter formula never right after a number ("300 K" is a temperature). Class phrases
("oxidizing agents", "select carcinogens", "metal hydrides") give `class:NAME`. Longest match
wins, leftmost first, no overlaps. A name inside a hyphenated compound adjective counts
("ammonia-based cleaners", "cyanide-bearing waste").

`reagents` keeps the mentions a rule is about: not the products of a reaction ("with oxygen
evolution", "as the acetic acid formed increases"), not a class word used as a property ("remains strongly oxidising"), not
"solvent" as a modifier ("solvent bottles"), not the examples a class named beside them already
covers ("acetone, ethanol or other flammable solvents", "strong bases (e.g. sodium
hydroxide)"; a "such as" example stays), not sand used to smother a fire.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from bench.lexicon import CLASSES, WASTE_KINDS, find_phrases
from grounding.memo import memoised
from grounding.prefilter import TableFilter, probe
from ir.registry import UnknownSubstanceError, default_registry
from ir.registry.keys import cas_from_text, normalize

_TOKEN = re.compile(r"[A-Za-z0-9][A-Za-z0-9,'\-+]*[A-Za-z0-9]|[A-Za-z0-9]")
MAX_SPAN = 6
_GAP = re.compile(r"[\s\-]+")  # what may stand between the words of one substance name
# class phrases beyond bench.lexicon.CLASSES (what each names is the registry's class)
EXTRA_CLASSES: dict[str, str] = {
    "oxidising": "class:oxidizer", "oxidising agent": "class:oxidizer", "oxidizing agent": "class:oxidizer",
    "oxidiser": "class:oxidizer", "oxidising materials": "class:oxidizer", "oxidizing materials": "class:oxidizer",
    "carcinogens": "class:toxic", "select carcinogens": "class:toxic", "carcinogenic": "class:toxic",
    "toxins": "class:toxic", "reproductive toxins": "class:toxic", "acute toxins": "class:toxic",
    "acutely toxic": "class:toxic", "highly toxic": "class:toxic", "particularly hazardous substances": "class:toxic",
    "particularly hazardous substance": "class:toxic", "poisonous": "class:toxic",
    "hydrides": "class:water_reactive", "metal hydrides": "class:water_reactive",
    "grignard reagents": "class:water_reactive", "grignard reagent": "class:water_reactive", "grignard": "class:water_reactive",
    "alkali metals": "class:water_reactive", "reactive metals": "class:water_reactive", "reactive metal": "class:water_reactive",
    "acid chlorides": "class:water_reactive", "acyl chlorides": "class:water_reactive",
    "water reactive materials": "class:water_reactive",
    "peroxide former": "class:peroxide_former", "peroxide-former": "class:peroxide_former",
    "peroxide-formers": "class:peroxide_former", "peroxidizable": "class:peroxide_former",
    "pyrophoric reagents": "class:pyrophoric", "pyrophoric materials": "class:pyrophoric",
    "corrosive substances": "class:corrosive", "corrosive materials": "class:corrosive",
    "strong acids": "class:acid", "mineral acids": "class:acid", "strong bases": "class:base",
    "caustic": "class:base", "alkali": "class:base",
    "flammable solvent": "class:flammable",
    "flammable liquid": "class:flammable", "combustible": "class:flammable", "organic liquid": "class:flammable",
    "organic solvent": "class:flammable", "organic material": "class:flammable", "organic compound": "class:flammable",
    "organic substance": "class:flammable", "combustible liquid": "class:flammable", "organic residues": "class:flammable",
    "peroxide-forming solvents": "class:peroxide_former", "peroxide-forming chemicals": "class:peroxide_former",
    "peroxide-forming compounds": "class:peroxide_former", "peroxide forming solvents": "class:peroxide_former",
    "peroxide-forming solvent": "class:peroxide_former", "peroxide-forming ethers": "class:peroxide_former",
}
ALL_CLASSES: dict[str, str] = {**CLASSES, **EXTRA_CLASSES}
_PHRASE_TABLES = {id(ALL_CLASSES): ALL_CLASSES, id(WASTE_KINDS): WASTE_KINDS}  # the tables `_phrases` prefilters
# "ammonia-based", "cyanide-bearing": the name before the hyphen is a mention
_COMPOUND_SUFFIX = re.compile(r"(?<=[A-Za-z0-9])-(?:based|bearing|containing|contaminated|soaked|laden|wetted|rich)\b", re.I)
_PRODUCT_AFTER = re.compile(r"\s+(?:gas\s+)?(?:evolution|formation|liberation|generation|build-?up)\b", re.I)
# "as the acetic acid formed increases ...": a participle after "the X" names a product
# ("phosgene generated in situ" without the article is the rule's subject)
_PRODUCT_PARTICIPLE = re.compile(r"\s+(?:formed|produced|evolved|liberated|generated|released)\s+(?!in\b|by\b|from\b)\w", re.I)
_THE_BEFORE = re.compile(r"\bthe\s+$", re.I)
# a class word as a property of something named ("remains strongly oxidising", "kept alkaline")
_PROPERTY_BEFORE = re.compile(r"\b(?:is|are|was|were|be|being|remains?|remaining|stays?|becomes?|kept|keep|made|"
                              r"maintained)\s+(?:an?\s+)?(?:(?:\w+ly|very|strong|powerful|potent|known|slightly|mildly)\s+)*$", re.I)
_CLASS_ADJECTIVE = re.compile(r"alkaline|acidic|basic|caustic|oxidi[sz]ing|flammable|combustible|corrosive|toxic|"
                              r"pyrophoric|water[\s-]reactive|poisonous|carcinogenic", re.I)
# "solvent" as a modifier of another noun ("solvent bottles", "solvent residue"): no reagent
# named, except a solvent waste stream (what is mixed into it is solvent)
_SOLVENT_MODIFIER = re.compile(r"\s+(?!(?:and|or|nor|is|are|was|may|must|should|can|will|to|in|into|on|onto|from|with|that|"
                               r"which|of|waste|wastes|mixtures?|vapou?rs?)\b)[a-z]", re.I)
# a parenthesis right after the class ("strong bases (e.g. sodium hydroxide)"); a "such as"
# list stays named beside its class, as both corpora label it ("pyrophoric reagents such as
# tert-butyllithium": the class and the example)
_EXAMPLES_AFTER = re.compile(r"(?:\s+[\w-]+){0,2}\s*\(", re.I)
_OTHER_BEFORE = re.compile(r"\s*,?\s*(?:and|or|&)\s+(?:any\s+|all\s+|many\s+|some\s+|the\s+)?(?:other|similar|related)"
                           r"(?:\s+[\w-]+){0,2}\s+$", re.I)
_LIST_GAP = re.compile(r"\s*(?:,\s*(?:(?:and|or)\s+)?|\s+(?:and|or)\s+|/)\s*", re.I)
_NOT_REAGENT = (  # (registry surface, text right before, text right after): a use, not a reagent
    (re.compile(r"(?:quartz\s+)?sand", re.I), re.compile(r"(?:bucket|pail|scoop|box|tray)\s+of\s+(?:dry\s+)?$|\bdry\s+$", re.I),
     re.compile(r"^\s+(?:bath|bucket|pail|tray)\b", re.I)),
)
_STOP = frozenset({"a", "an", "the", "in", "on", "at", "to", "of", "no", "do", "be", "is", "as", "or", "and",
                   "it", "if", "by", "i", "am", "he", "me", "us", "we", "so", "up", "go"})


@dataclass(frozen=True)
class Mention:
    """A substance mention: registry id (CAS or `class:NAME`) and its character span."""

    id: str
    start: int
    end: int


@dataclass(frozen=True)
class _Index:
    names: dict[str, str]
    formulas: dict[str, str]
    prefixes: frozenset[str]  # every prefix of every name key: a longer span cannot match past one that is none


@lru_cache(maxsize=4)
def _index(registry_key: int) -> _Index:
    reg = default_registry()
    names: dict[str, str] = {}
    formulas: dict[str, str] = {}
    for s in reg.all():
        for text in (s.name, *s.synonyms):
            key = normalize(text)
            if key and key not in _STOP:
                names.setdefault(key, s.cas)
        if s.formula:
            formulas.setdefault("".join(s.formula.split()), s.cas)
    prefixes = frozenset(k[:n] for k in names for n in range(1, len(k) + 1))
    return _Index(names, formulas, prefixes)


@lru_cache(maxsize=4)
def _registry_keys(registry_key: int) -> frozenset[str]:
    """Every key `Registry.lookup` may know: the normalised names, synonyms, CAS numbers and
    formulas of all entries (a superset of its index)."""
    return frozenset(k for s in default_registry().all() for k in map(normalize, (s.name, *s.synonyms, s.cas, s.formula or ""))
                     if k)


@memoised(1024)
def registry_cas(text: str) -> str | None:
    """The CAS of the one registry entry `text` names (`Registry.lookup`), None where lookup
    finds none (or several). Text that is no registry key is answered at once, without the
    closest-name suggestions lookup's error computes (a difflib scan of every name)."""
    if normalize(text) not in _registry_keys(0) and cas_from_text(text) is None:
        return None
    try:
        return default_registry().lookup(text).cas
    except UnknownSubstanceError:  # AmbiguousSubstanceError too
        return None


def find_substances(text: str) -> list[Mention]:
    """Registry substances and classes mentioned in `text`, in order of appearance."""
    return list(_find_substances(text))


@memoised(1024)
def _find_substances(text: str) -> tuple[Mention, ...]:
    """`find_substances`, memoised (the composer asks it of a sentence and of its clauses)."""
    text = _COMPOUND_SUFFIX.sub(lambda m: " " * len(m.group(0)), text)  # offsets kept
    idx = _index(0)
    toks = [(m.group(0), m.start(), m.end()) for m in _TOKEN.finditer(text)]
    keys = [_token_key(t) for t, _, _ in toks]
    runs = _gap_runs(text, toks)
    out: list[Mention] = []
    i = 0
    while i < len(toks):
        if keys[i] not in idx.prefixes and toks[i][0] not in idx.formulas:
            i += 1  # no name starts with this token and it is no formula: the common case
            continue
        hit = _longest_at(idx, text, toks, keys, runs, i)
        if hit is None:
            i += 1
            continue
        n, cas = hit
        out.append(Mention(cas, toks[i][1], toks[i + n - 1][2]))
        i += n
    taken = [(m.start, m.end) for m in out]
    taken += [(s, e) for s, e, _ in _phrases(text, WASTE_KINDS)]
    for s, e, cls in _phrases(text, ALL_CLASSES):
        if not any(s < b and a < e for a, b in taken):
            out.append(Mention(cls, s, e))
    return tuple(sorted(out, key=lambda m: m.start))


_token_key = memoised(1 << 15)(normalize)  # a token's registry key (tokens repeat across rules)


@lru_cache(maxsize=8)
def _phrase_filter(table_id: int) -> TableFilter:
    """The prefilter of a phrase table (`bench.lexicon.find_phrases` matches its phrases as
    escaped literals), by `id` of one of this module's constant tables."""
    return TableFilter(tuple(re.escape(p) for p in _PHRASE_TABLES[table_id]))


def _phrases(text: str, table: dict[str, str]) -> list[tuple[int, int, str]]:
    """`find_phrases(text, table)`, without its scan where no phrase of the table can occur."""
    if not _phrase_filter(id(table)).candidates(probe(text)):
        return []
    return find_phrases(text, table)


def _gap_runs(text: str, toks: list[tuple[str, int, int]]) -> list[int]:
    """For each token, how many tokens from it on are joined only by `_GAP` (spaces, hyphens):
    a name never spans punctuation ("m/s, and" is not "sand")."""
    runs = [1] * len(toks)
    for i in range(len(toks) - 2, -1, -1):
        if _GAP.fullmatch(text[toks[i][2]:toks[i + 1][1]]):
            runs[i] = runs[i + 1] + 1
    return runs


def _longest_at(idx: _Index, text: str, toks: list[tuple[str, int, int]], keys: list[str], runs: list[int],
                i: int) -> tuple[int, str] | None:
    """The longest registry name (or a one-token formula) starting at token i: (tokens, id).

    The key of a span joined by spaces and hyphens is its tokens' keys (`normalize`)
    concatenated; spans grow from one token and stop at the first key no name starts with."""
    best: tuple[int, str] | None = None
    key = ""
    for n in range(1, min(MAX_SPAN, runs[i]) + 1):
        key += keys[i + n - 1]
        if key not in idx.prefixes:
            break
        cas = idx.names.get(key) if key not in _STOP else None
        if cas is not None:
            best = (n, cas)
    if best is None:
        cas = _formula_hit(idx, toks[i][0], text, toks[i][1])
        return None if cas is None else (1, cas)
    return best


def _formula_hit(idx: _Index, token: str, text: str, start: int) -> str | None:
    cas = idx.formulas.get(token)
    if cas is None:
        return None
    if len(token) <= 2 and not any(ch.isdigit() for ch in token):
        before = text[:start].rstrip()
        if before[-1:].isdigit() or token.lower() in _STOP or len(token) == 1:
            return None
    return cas


def unique_ids(mentions: list[Mention]) -> list[str]:
    """Ids in order of first mention, without repeats."""
    seen: dict[str, None] = {}
    for m in mentions:
        seen.setdefault(m.id, None)
    return list(seen)


def reagents(text: str) -> list[Mention]:
    """The mentions a rule is about (module docstring): `find_substances` without reaction
    products, examples a class named beside them covers, and non-reagent uses."""
    found = [m for m in find_substances(text) if not _product(text, m) and not _not_reagent(text, m)]
    drop: set[int] = set()
    for j, c in enumerate(found):
        if c.id.startswith("class:"):
            drop |= _examples_of(text, found, j)
    return [m for i, m in enumerate(found) if i not in drop]


def _product(text: str, m: Mention) -> bool:
    return bool(_PRODUCT_AFTER.match(text, m.end)
                or _PRODUCT_PARTICIPLE.match(text, m.end) and _THE_BEFORE.search(text[:m.start]))


def _not_reagent(text: str, m: Mention) -> bool:
    surface = text[m.start:m.end]
    if m.id.startswith("class:") and _CLASS_ADJECTIVE.fullmatch(surface) and _PROPERTY_BEFORE.search(text[:m.start]):
        return True
    if m.id.startswith("class:") and re.match(r"\s+(?:solvent\s+)?wastes?\s+(?:container|bottle|can|carboy|stream|drum|jug)s?\b",
                                            text[m.end:], re.I):
        return True  # "the organic solvent waste container": a waste stream, not a reagent
    if surface.lower() == "solvent" and _SOLVENT_MODIFIER.match(text, m.end):
        return True
    return any(name.fullmatch(surface) and (before.search(text[:m.start]) or after.match(text[m.end:]))
               for name, before, after in _NOT_REAGENT)


def _examples_of(text: str, found: list[Mention], j: int) -> set[int]:
    """Indices of the mentions that are examples of the class mention `found[j]`: a list
    right after it in a parenthesis, or a list right before "and / or (any) other <class>";
    only members the class covers."""
    c = found[j]
    out: set[int] = set()
    if j + 1 < len(found) and _EXAMPLES_AFTER.match(text[c.end:found[j + 1].start]):
        stop = text.find(")", c.end)
        out |= {i for i in range(j + 1, len(found)) if (stop < 0 or found[i].end <= stop) and covers(c.id, found[i].id)}
    if j > 0 and _OTHER_BEFORE.search(text[found[j - 1].end:c.start]):
        for i in range(j - 1, -1, -1):
            if i < j - 1 and not _LIST_GAP.fullmatch(text[found[i].end:found[i + 1].start]):
                break
            if covers(c.id, found[i].id):
                out.add(i)
    return out


@lru_cache(maxsize=1024)
def covers(cls: str, other: str) -> bool:
    """Class `cls` covers `other`: a registry member of it, or a class all of whose registry
    members are members of it (`class:cyanide` within `class:toxic`)."""
    if not cls.startswith("class:"):
        return False
    if cls == other:
        return True
    reg = default_registry()
    name = cls.removeprefix("class:")
    try:
        if not other.startswith("class:"):
            return other in reg and reg.is_member(other, name)
        members = reg.members(other.removeprefix("class:"))
    except (KeyError, ValueError):  # a class name the registry does not know covers nothing
        return False
    return bool(members) and all(name in m.classes for m in members)
