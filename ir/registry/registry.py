"""The substance registry: O(1) lookup by name / synonym / formula / CAS, class membership,
and pairwise plus class-level incompatibilities (results memoised per id pair)."""

from __future__ import annotations

import difflib
import heapq
from types import MappingProxyType
from typing import Iterable, Iterator

from ir.enums import CLASS_PREFIX, SubstanceClass
from ir.registry.keys import cas_from_text, normalize
from ir.registry.model import SubstanceModel
from ir.registry.types import (
    AQUEOUS_GROUP, AmbiguousSubstanceError, ClassRule, GroupRule, Incompatibility, PairRule,
    RegistryDataError, Substance, UnknownSubstanceError,
)

CLASS_NAMES: frozenset[str] = frozenset(c.value for c in SubstanceClass)
N_SUGGESTIONS = 3
MAX_QUERY_CHARS = 1000  # no name is this long; longer text is unknown at once
MAX_SUGGEST_KEY = 128  # longer queries are cut before difflib (its cost grows with length)


class Registry:
    """Immutable after construction (the incompatibility memo aside). Build it with
    `ir.registry.load_registry` or `ir.registry.default_registry()`."""

    def __init__(self, substances: Iterable[SubstanceModel], rules: Iterable[GroupRule],
                 ghs_codes: frozenset[str] | None = None) -> None:
        models = list(substances)
        self._rules: tuple[GroupRule, ...] = tuple(rules)
        self._by_cas: dict[str, Substance] = {}
        self._build_entries(models, ghs_codes)
        self._index: dict[str, str | tuple[str, ...]] = {}
        self._display: dict[str, str] = {}
        self._exact_formula: dict[str, str | tuple[str, ...]] = {}
        self._build_index()
        self._memo: dict[tuple[str, str], Incompatibility | None] = {}
        self._members: dict[str, tuple[Substance, ...]] = {
            c: tuple(s for s in self._by_cas.values() if c in s.classes) for c in sorted(CLASS_NAMES)}

    # ---------------------------------------------------------------- construction
    def _build_entries(self, models: list[SubstanceModel], ghs_codes: frozenset[str] | None) -> None:
        pairs = _pair_rules(models, ghs_codes)
        for m in models:
            self._by_cas[m.cas] = Substance(
                cas=m.cas, name=m.name, formula=m.formula, synonyms=tuple(m.synonyms),
                classes=frozenset(c.value for c in m.classes), ghs=tuple(m.ghs), state=m.state,
                strength=m.strength, concentrated=m.concentrated, aqueous=m.aqueous, note=m.note,
                incompatible_with=MappingProxyType(pairs[m.cas]),
                incompatible_classes=MappingProxyType(_class_rules(m)))

    def _build_index(self) -> None:
        """Names, synonyms and CAS digits must be unique keys (else RegistryDataError);
        a formula is a key unless a name owns it; a formula shared by several entries
        (isomers) maps to all of them and lookup reports the ambiguity."""
        for s in self._by_cas.values():
            for text in (s.name, *s.synonyms, s.cas):
                key = normalize(text)
                if not key:
                    raise RegistryDataError(f"{s.cas}: name {text!r} has no letters or digits")
                owner = self._index.get(key)
                if owner is not None and owner != s.cas:
                    raise RegistryDataError(
                        f"name {text!r} of {s.cas} ({s.name}) is already a name of {owner}")
                self._index[key] = s.cas
                self._display.setdefault(key, text)
        names = dict(self._index)
        formulas: dict[str, list[str]] = {}
        exact: dict[str, list[str]] = {}
        for s in self._by_cas.values():
            key = normalize(s.formula)
            if key and key not in names:
                formulas.setdefault(key, []).append(s.cas)
                self._display.setdefault(key, s.formula)
            exact.setdefault("".join(s.formula.split()), []).append(s.cas)
        for key, cases in formulas.items():
            self._index[key] = cases[0] if len(cases) == 1 else tuple(cases)
        self._exact_formula = {k: v[0] if len(v) == 1 else tuple(v) for k, v in exact.items()}

    # ---------------------------------------------------------------- lookup
    def lookup(self, text: str) -> Substance:
        """The entry whose name, synonym, formula or CAS is `text` (case, whitespace and
        punctuation ignored). Raises UnknownSubstanceError with the closest names, or
        AmbiguousSubstanceError for a formula shared by isomers (an exact-case formula
        match, e.g. "CoCl2" vs "COCl2", settles it)."""
        if not isinstance(text, str):
            raise UnknownSubstanceError(f"substance name must be text, got {type(text).__name__}")
        if len(text) > MAX_QUERY_CHARS:
            raise UnknownSubstanceError(
                f"unknown substance {_shown(text)!r} (over {MAX_QUERY_CHARS} characters)", text[:MAX_QUERY_CHARS], ())
        key = normalize(text)
        hit = self._index.get(key)
        if hit is None:
            cas = cas_from_text(text)
            if cas is not None and cas in self._by_cas:
                return self._by_cas[cas]
            raise self._unknown(text, key)
        if isinstance(hit, str):
            return self._by_cas[hit]
        exact = self._exact_formula.get("".join(text.split()))
        if isinstance(exact, str):
            return self._by_cas[exact]
        names = tuple(f"{self._by_cas[c].name} ({c})" for c in hit)
        raise AmbiguousSubstanceError(
            f"ambiguous substance {text!r}: formula of {', '.join(names)}; give a name or CAS",
            text, hit, tuple(self._by_cas[c].name for c in hit))

    def _unknown(self, text: str, key: str) -> UnknownSubstanceError:
        if text.strip().lower().startswith(CLASS_PREFIX):
            return UnknownSubstanceError(
                f"{_shown(text)!r} is a substance class, not a substance", text, ())
        suggestions = self.suggest(key)
        tail = f"; closest: {', '.join(suggestions)}" if suggestions else ""
        return UnknownSubstanceError(f"unknown substance {_shown(text)!r}{tail}", text, suggestions)

    def suggest(self, key_or_text: str, n: int = N_SUGGESTIONS) -> tuple[str, ...]:
        """Up to `n` display names closest to the query, one per entry: keys that contain
        the query first (shortest first), then difflib's closest keys."""
        key = normalize(key_or_text)[:MAX_SUGGEST_KEY]
        if not key:
            return ()
        contained = sorted((k for k in self._display if key in k and k != key), key=len)
        close = _closest(key, self._display.keys(), 4 * n)
        out: list[str] = []
        seen: set = set()
        for k in (*contained[: 4 * n], *close):
            owner = self._index.get(k)
            if owner is None or owner in seen:
                continue
            seen.add(owner)
            out.append(self._display[k])
            if len(out) == n:
                break
        return tuple(out)

    def names(self) -> tuple[tuple[str, str], ...]:
        """Every (name or synonym, CAS) pair, for building gazetteers (grounding)."""
        return tuple((text, s.cas) for s in self._by_cas.values() for text in (s.name, *s.synonyms))

    def get(self, cas: str) -> Substance:
        """The entry with this CAS (dashed, or bare digits)."""
        s = self._by_cas.get(cas)
        if s is not None:
            return s
        canon = cas_from_text(cas) if isinstance(cas, str) else None
        if canon is not None and canon in self._by_cas:
            return self._by_cas[canon]
        raise UnknownSubstanceError(f"CAS {_shown(cas)!r} is not in the substance registry", str(cas), ())

    def resolve_id(self, token: str) -> str:
        """The canonical id of a CAS RN or ``class:NAME`` token (validated); names and
        anything else raise UnknownSubstanceError (naming the CAS when `token` is a name)."""
        if token in self._by_cas:
            return token
        if not isinstance(token, str):
            raise UnknownSubstanceError(f"substance id must be text, got {type(token).__name__}")
        t = token.strip()
        if t.lower().startswith(CLASS_PREFIX):
            name = t[len(CLASS_PREFIX):].strip().lower()
            if name in CLASS_NAMES:
                return CLASS_PREFIX + name
            close = difflib.get_close_matches(name, sorted(CLASS_NAMES), n=N_SUGGESTIONS, cutoff=0.0)
            raise UnknownSubstanceError(
                f"unknown substance class {_shown(name)!r}; closest: {', '.join(CLASS_PREFIX + c for c in close)}",
                token, tuple(CLASS_PREFIX + c for c in close))
        cas = cas_from_text(t)
        if cas is not None:
            if cas in self._by_cas:
                return cas
            raise UnknownSubstanceError(f"CAS {cas} is not in the substance registry", token, ())
        try:
            s = self.lookup(t)
        except UnknownSubstanceError as e:
            raise UnknownSubstanceError(
                f"{_shown(t)!r} is not a CAS number or class:NAME" + (
                    f"; closest: {', '.join(e.suggestions)}" if e.suggestions else ""),
                token, e.suggestions) from None
        raise UnknownSubstanceError(
            f"{t!r} is not a CAS number or class:NAME; use {s.cas} ({s.name})", token, (s.cas,))

    # ---------------------------------------------------------------- classes
    def classes_of(self, cas: str) -> frozenset[str]:
        """The classes of a CAS (``{NAME}`` for a ``class:NAME`` id)."""
        ident = self.resolve_id(cas)
        if ident.startswith(CLASS_PREFIX):
            return frozenset({ident[len(CLASS_PREFIX):]})
        return self._by_cas[ident].classes

    def is_member(self, cas: str, cls: str | SubstanceClass) -> bool:
        """Whether `cas` is in class `cls` ("acid", "class:acid" or SubstanceClass.ACID)."""
        return self._class_name(cls) in self.classes_of(cas)

    def members(self, cls: str | SubstanceClass) -> tuple[Substance, ...]:
        """Every entry in class `cls`, in file order."""
        return self._members[self._class_name(cls)]

    @staticmethod
    def _class_name(cls: str | SubstanceClass) -> str:
        name = cls.value if isinstance(cls, SubstanceClass) else str(cls).strip().lower()
        if name.startswith(CLASS_PREFIX):
            name = name[len(CLASS_PREFIX):]
        if name not in CLASS_NAMES:
            raise UnknownSubstanceError(f"unknown substance class {cls!r}", str(cls), ())
        return name

    # ---------------------------------------------------------------- incompatibility
    @property
    def class_rules(self) -> tuple[GroupRule, ...]:
        return self._rules

    def incompatibility(self, a: str, b: str) -> Incompatibility | None:
        """The hazard of mixing `a` with `b` (CAS or ``class:NAME``), or None.

        Union over (1) the pairwise fact on a or b, (2) substance-level class rules of a
        (b) whose class is a group of b (a), (3) class-table rules with one side a group of
        a and the other a group of b. Groups: classes, plus ``aqueous`` for flagged entries.
        """
        memo_key = (a, b)
        if memo_key in self._memo:
            return self._memo[memo_key]
        ia, ib = self.resolve_id(a), self.resolve_id(b)
        result = None if ia == ib else self._compute(ia, ib)
        self._memo[memo_key] = result
        return result

    def _groups(self, ident: str) -> frozenset[str]:
        if ident.startswith(CLASS_PREFIX):
            return frozenset({ident[len(CLASS_PREFIX):]})
        return self._by_cas[ident].groups

    def _compute(self, ia: str, ib: str) -> Incompatibility | None:
        hazards: set[str] = set()
        reasons: list[str] = []
        rules: list[str] = []

        def hit(h: frozenset[str], reason: str, rule: str) -> None:
            hazards.update(h)
            if reason not in reasons:
                reasons.append(reason)
            rules.append(rule)

        sa, sb = self._by_cas.get(ia), self._by_cas.get(ib)
        ga, gb = self._groups(ia), self._groups(ib)
        if sa is not None and sb is not None:
            p = sa.incompatible_with.get(ib)
            if p is not None:
                lo, hi = sorted((ia, ib))
                hit(p.hazards, p.reason, f"pair:{lo}+{hi}")
        for s, other_groups in ((sa, gb), (sb, ga)):
            if s is None:
                continue
            for cls, r in s.incompatible_classes.items():
                if cls in other_groups:
                    hit(r.hazards, r.reason, f"{s.cas}+{CLASS_PREFIX}{cls}")
        for g in self._rules:
            if (g.a in ga and g.b in gb) or (g.b in ga and g.a in gb):
                hit(g.hazards, g.reason, f"{_group_id(g.a)}+{_group_id(g.b)}")
        if not hazards:
            return None
        return Incompatibility(ia, ib, frozenset(hazards), "; ".join(reasons), tuple(rules))

    def mixture_hazards(self, cas_iterable: Iterable[str]) -> list[Incompatibility]:
        """Every incompatible unordered pair among the distinct ids, ordered by (a, b)."""
        ids = sorted({self.resolve_id(c) for c in cas_iterable})
        out: list[Incompatibility] = []
        for i, a in enumerate(ids):
            for b in ids[i + 1:]:
                inc = self.incompatibility(a, b)
                if inc is not None:
                    out.append(inc)
        return out

    # ---------------------------------------------------------------- collection
    def all(self) -> tuple[Substance, ...]:
        """Every entry, in data-file order."""
        return tuple(self._by_cas.values())

    def __len__(self) -> int:
        return len(self._by_cas)

    def __iter__(self) -> Iterator[Substance]:
        return iter(self._by_cas.values())

    def __contains__(self, cas: object) -> bool:
        return cas in self._by_cas


def _closest(key: str, keys: Iterable[str], n: int, shortlist: int = 60) -> list[str]:
    """The `n` keys with the highest difflib ratio to `key`: a quick_ratio (multiset
    overlap, an upper bound of ratio) shortlist first, then the exact ratio on it."""
    sm = difflib.SequenceMatcher(autojunk=False)
    sm.set_seq2(key)
    rough = []
    for k in keys:
        sm.set_seq1(k)
        rough.append((sm.quick_ratio(), k))
    best = []
    for _, k in heapq.nlargest(shortlist, rough):
        sm.set_seq1(k)
        best.append((sm.ratio(), k))
    return [k for _, k in heapq.nlargest(n, best)]


def _shown(text: str, limit: int = 80) -> str:
    t = " ".join(str(text).split())
    return t if len(t) <= limit else t[: limit - 3] + "..."


def _group_id(group: str) -> str:
    return group if group == AQUEOUS_GROUP else CLASS_PREFIX + group


def _pair_rules(models: list[SubstanceModel], ghs_codes: frozenset[str] | None) -> dict[str, dict[str, PairRule]]:
    """CAS -> partner CAS -> rule, both directions of every `incompatible_with` entry; a
    duplicate CAS, an unknown or self partner, a pair given twice or (with `ghs_codes`) an
    unknown GHS code raises RegistryDataError."""
    pairs: dict[str, dict[str, PairRule]] = {m.cas: {} for m in models}
    if len(pairs) != len(models):
        dup = sorted({m.cas for m in models if sum(x.cas == m.cas for x in models) > 1})
        raise RegistryDataError(f"duplicate CAS numbers in registry data: {dup}")
    for m in models:
        _check_ghs(m, ghs_codes)
        for p in m.incompatible_with:
            if p.cas not in pairs:
                raise RegistryDataError(f"{m.cas} ({m.name}): incompatible_with names unknown CAS {p.cas}")
            if p.cas == m.cas:
                raise RegistryDataError(f"{m.cas} ({m.name}): incompatible with itself")
            for x, y in ((m.cas, p.cas), (p.cas, m.cas)):
                if y in pairs[x]:
                    raise RegistryDataError(f"pair {m.cas} + {p.cas} is defined twice")
                pairs[x][y] = PairRule(y, frozenset(p.hazards), p.reason)
    return pairs


def _check_ghs(m: SubstanceModel, ghs_codes: frozenset[str] | None) -> None:
    """Every GHS code of `m` is a current one (no check without a code list)."""
    if ghs_codes is None:
        return
    bad = [c for c in m.ghs if c not in ghs_codes]
    if bad:
        raise RegistryDataError(f"{m.cas} ({m.name}): unknown or deleted GHS codes {bad}")


def _class_rules(m: SubstanceModel) -> dict[str, ClassRule]:
    """Class name -> rule of one substance's `incompatible_classes` (a class given twice raises)."""
    rules: dict[str, ClassRule] = {}
    for r in m.incompatible_classes:
        if r.cls.value in rules:
            raise RegistryDataError(f"{m.cas} ({m.name}): class rule {r.cls.value} defined twice")
        rules[r.cls.value] = ClassRule(r.cls.value, frozenset(r.hazards), r.reason)
    return rules
