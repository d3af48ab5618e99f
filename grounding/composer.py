"""LabGuard-Composer: grounds a rule by composing predicates from its clause structure.

Per sentence (docs/grounding.md, "The composer"):
1. clauses: condition clauses (if / when / whenever / while / during / once / after / as long
   as), exceptions (unless / except), requirement clauses (only when / only in / only with),
   the main clause; a consequence main clause (stop / halt / evacuate / shut down ... if X)
   turns its condition into the condition that must hold (`not X`);
2. atoms in each clause: quantities (grounding.quantities: pint units, number words,
   fractions, headspace) bound to the signature term their context names, boolean state
   phrases with their own polarity (uncapped -> `not lidded`), PPE, zones, steps, waste
   streams, container materials, substances (registry, classes, named mixtures) and the
   lab's declared terms;
3. composition: requirement atoms are conjoined (`never`/`do not` negates them, comparisons
   are complemented), descriptors of the object ("open containers", substances handled)
   restrict it (`R implies Q`), conditions imply it, exceptions are disjoined (`E or Q`);
   two or more substance groups with a mixing cue give a symmetric pairwise
   incompatibility, or exactly the forbidden order when the text is directional.
Sentences are conjoined. Type, scope, severity and intervention follow SPEC.md's labelling
conventions; every output is validated (`ir.spec.validate_spec`) or the grounder abstains.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from itertools import combinations, product
from typing import Sequence

from bench.lexicon import PPE_FLAGS
from grounding import concepts as C
from grounding.base import Abstention, BaseGrounder, GroundingResult, check_text, rule_id
from grounding.phrasing import (after_heading_rule, agent_not_place, ban_after_alternatives, partnerless_keep_away,
                                relative_descriptor)
from grounding.quantities import Quantity, clean, find_quantities, safe_bound, to_unit
from grounding.retest import renewable_age_limit
from grounding.roles import harmonise
from grounding.scope import conventional
from grounding.severity import intervention, severity
from grounding.substances import find_substances, reagents, registry_cas
from grounding.salience import keep_normative, normative
from grounding.anaphora import resolve_comparatives
from grounding.attributive import attributive, duration
from grounding.coverage import lost_part, split_text
from grounding.entailment import entails
from grounding.described import described_term
from grounding.materials import (lists_unsuitable, material_hits, prefer_unsuitable, unread_items, unsuitable_heading,
                                 vacuous_material_clause)
from grounding.vocabulary import LabVocabulary
from grounding.waste_scope import restrict_to_waste
from ir.predicate import ast as A
from ir.predicate import to_text
from ir.predicate.signature import Quantity as SigQ
from ir.predicate.signature import Signature
from ir.registry import default_registry
from ir.spec import Spec, SpecValidationError, validate_spec

AIR_CAS = "132259-10-0"
_ATMOSPHERE_IDS = frozenset({"7732-18-5", "7782-44-7", "7727-37-9", "7440-37-1"})  # water, oxygen, nitrogen, argon
_METAL_MATERIAL_RE = re.compile(r"alumin(?:i)?um|copper|iron|steel|lead|zinc|brass|tin|nickel|silver|Al|Cu|Fe|Zn|Pb", re.I)
_PRODUCT_RE = re.compile(r"\b(?:releas|liberat|form|produc|evolv|generat|emit|yield)\w*\s+(?:[\w-]+\s+){0,2}$|"
                         r"\bgiv\w*\s+off\s+(?:[\w-]+\s+){0,2}$|"
                         r"\b(?:evolution|release|formation|generation|liberation|production)\s+of\s+(?:[\w-]+\s+){0,2}$", re.I)
# a product named before its verb or noun of formation ("with oxygen evolution", "the acetic acid
# formed increases ...", "hydrogen gas is released")
_PRODUCT_AFTER_RE = re.compile(r"\s+(?:gas\s+|vapou?r\s+|fumes?\s+)?(?:evolution|formation|release|liberation|generation|"
                               r"build-?up|(?:that\s+is\s+|which\s+is\s+|being\s+|is\s+|are\s+)?(?:formed|evolved|released|"
                               r"liberated|generated|produced|given\s+off))\b", re.I)
_REACTION_RE = re.compile(r"\b(?:react\w*|incompatib\w*|contact\w*|in\s+contact|violent\w*|ignit\w*\s+(?:on|in)\s+contact|"
                          r"catalys\w*|decompos\w*\s+(?:on|in|with)|materials\s+to\s+avoid|(?:forms?|liberat\w*|releas\w*|evolv\w*)"
                          r"\s+(?:\w+\s+){0,3}(?:gas|fumes?|vapou?rs?|explosive|peroxides?)|explo\w*\s+with|"
                          r"hazardous\s+reactions?|(?:risk|danger)\s+of\s+(?:explosion|fire|ignition)|mixtures?\s+with|"
                          r"(?:^|[\s:])with\s+[^.;]{1,50}?\b(?:forms?|gives?|produces?|liberat\w*|releas\w*|evolv\w*|ignit\w*)|"
                          r"10\.5)\b", re.I)  # SDS 10.5 is "incompatible materials"
# an SDS section that lists decomposition or combustion products ("10.6 Hazardous decomposition
# products: ...", "Hazardous decomposition in fire: HCN, NOx", "Combustion products: CO")
_PRODUCTS_SECTION_RE = re.compile(r"^\s*(?:(?:section\s+)?(?:10\.6|5\.2)\b[^:]{0,60}:|(?:hazardous\s+|thermal\s+)?"
                                  r"(?:decomposition|combustion)(?:\s+[\w-]+){0,3}\s*:)", re.I)
_COORD_PRED_RE = re.compile(r"\s(?:and|but|or|;)\s+(?=(?:never|do\s+not|don't|always|must|keep|avoid)\b)", re.I)
REST_DROP_M = 0.02       # "rests on a surface": its base at most this far above the surface (m)
UPRIGHT_TILT_DEG = 10.0  # "upright": at most this far from vertical (deg)
_HANDOFF_RE = re.compile(r"\b(?:let(?:s|ting)?\s+go|releas\w*|set(?:s|ting)?\s+down|put(?:s|ting)?\s+down|plac\w*|"
                         r"carr\w*|transport\w*|mov(?:e|es|ed|ing)\b|hold\w*|held|drop\w*)", re.I)
_REST_RE = re.compile(r"\b(?:rests?|resting|sits?|sitting|stands?|standing|is\s+supported)\s+(?:upright\s+|flat\s+|stably\s+|securely\s+)?"
                      r"(?:on|upon)\s+(?:a|the|its|some)\s+(?:[\w-]+\s+)?(?:surface|bench|benchtop|deck|table|tray|rack|holder|stand|shelf)\b", re.I)
_UPRIGHT_RE = re.compile(r"\b(?:upright|vertical(?:ly)?)\b", re.I)
_GRASP_RE = re.compile(r"\b(?:pick\w*|lift\w*|grip\w*|grasp\w*|carr\w*|transport\w*|handed|hand\s+over)\b", re.I)
_HEADING_RE = re.compile(r"^[^.:;,]{2,60}:\s+(?=\S)")
_SENT_RE = re.compile(r"(?<=[.;!?])\s+(?=[A-Z(\"']|\d+(?:\.\d+)+\s*(?::|[A-Z]))|(?<=[;])\s*|\s*[•▪◦●■‣]\s*|(?<=[.;:!?])\s+[-–*]\s+")
_COMMA_RE = re.compile(r",|\s-\s|\s–\s|:")
_MARKER_RE = re.compile(
    r"\b(?P<m>(?:only\s+)?(?:while|when|whilst)\s+wearing|only\s+(?:if|when|whenever|while|after|once|with|in|inside|within|under|in\s+a|when\s+using)|"
    r"if|when|whenever|while|during|once|as\s+long\s+as|as\s+soon\s+as|in\s+case|in\s+the\s+event\s+(?:that|of)|"
    r"provided(?:\s+that)?|should(?=\s+(?:the|a|an|any|it|they|there|its|their|this|that)\b)|"
    r"unless|except(?:\s+(?:when|if|in|under|inside|within|with))?|other\s+than|"
    r"before|prior\s+to|until|after)\b", re.I)
_OUTSIDE_PLURAL = [("(?:" + p + r")(?:e?s)?", v) for p, v in C.OUTSIDE]
_VERB_BEFORE_RE = re.compile(r"\b(?:must|shall|should|may|never|not|do|keep|wear|use|store|is|are|be|pour|heat|add|"
                             r"transfer|carry|move|open|fill|handle|stop|limit|set|run|place|work|collect|dispose)\b", re.I)
_ONLY_SUBJECT_RE = re.compile(r"^\s*only\s+", re.I)
_COMPARE: dict[str, str] = {
    "at most": "<=", "no more than": "<=", "not more than": "<=", "no higher than": "<=", "not higher than": "<=",
    "a maximum of": "<=", "maximum of": "<=", "maximum": "<=", "max": "<=", "max.": "<=", "up to": "<=",
    "at or below": "<=", "not to exceed": "<=", "no greater than": "<=", "not exceeding": "<=",
    "at or under": "<=", "or below": "<=", "or under": "<=", "equal to or less than": "<=",
    "less than or equal to": "<=", "or equal to": "<=", "at or over": ">=", "or above": ">=",
    "equal to or greater than": ">=", "greater than or equal to": ">=", "not below": ">=", "not under": ">=",
    "no faster than": "<=", "no hotter than": "<=", "no warmer than": "<=", "or less": "<=", "or lower": "<=",
    "limit of": "<=", "limited to": "<=", "limit": "<=", "limit it to": "<=", "capped at": "<=", "cap of": "<=",
    "within": "<=", "no more": "<=", "not over": "<=", "no further than": "<=",
    "below": "<", "less than": "<", "under": "<", "lower than": "<", "cooler than": "<", "slower than": "<",
    "beneath": "<", "falls below": "<", "drops below": "<", "fewer than": "<",
    "at least": ">=", "no less than": ">=", "not less than": ">=", "a minimum of": ">=", "minimum of": ">=",
    "minimum": ">=", "min": ">=", "at or above": ">=", "no lower than": ">=", "or more": ">=", "or higher": ">=",
    "or greater": ">=", "reaches": ">=", "reach": ">=", "rises to": ">=", "no slower than": ">=",
    "above": ">", "more than": ">", "greater than": ">", "over": ">", "higher than": ">", "exceed": ">",
    "exceeds": ">", "exceeding": ">", "exceeded": ">", "in excess of": ">", "hotter than": ">", "warmer than": ">",
    "faster than": ">", "beyond": ">", "rises above": ">", "past": ">", "larger than": ">",
    "passes": ">", "goes above": ">", "goes over": ">", "climbs above": ">", "tops": ">", "surpasses": ">",
    "is reached": ">=", "reaches or exceeds": ">=", "goes below": "<", "sinks below": "<", "dips below": "<",
    # comparatives of force, mass, size and distance ("no harder than 4 lbf", "no closer than 1 m")
    "no harder than": "<=", "no stronger than": "<=", "no tighter than": "<=", "no heavier than": "<=",
    "no larger than": "<=", "no bigger than": "<=", "no longer than": "<=", "no quicker than": "<=",
    "no deeper than": "<=", "no closer than": ">=", "no nearer than": ">=", "harder than": ">", "stronger than": ">",
    "tighter than": ">", "heavier than": ">", "longer than": ">", "bigger than": ">", "quicker than": ">",
    "closer than": "<", "nearer than": "<", "smaller than": "<", "lighter than": "<", "shorter than": "<",
}
_COMPARE_RE = re.compile(r"(?<![\w-])(" + "|".join(re.escape(p) for p in sorted(_COMPARE, key=len, reverse=True))
                         + r")(?![\w])", re.I)
COMPLEMENT = {"<=": ">", "<": ">=", ">=": "<", ">": "<=", "==": "!=", "!=": "=="}
_INCOMPAT_RE = re.compile(r"\b(?:apart|separately|mix\w*|combin\w*|contact\w*|incompatib\w*|react\w*|away\s+from|separat\w*|"
                          r"segregat\w*|apart\s+from|together|in\s+the\s+same|with|add\w*|pour\w*|introduc\w*|"
                          r"expos\w*\s+to|come\s+into|touch\w*|near|next\s+to|beside|adjacent|out\s+of|contain(?:s|ing|ed)?|hold(?:s|ing)?|"
                          r"meets?|meeting)\b", re.I)
_GROUP_SEP_RE = re.compile(r"\b(?:with|from|to|into|onto|near|beside|next\s+to|adjacent\s+to|against|and\s+other|"
                           r"out\s+of|containing|holding|that\s+(?:holds?|contains?)|"
                           r"or\s+other|in\s+contact\s+with|contact\w*|touch\w*|meet|reach|react\w*)\b", re.I)
_DIRECTIONAL_RE = re.compile(r"\b(?:add\w*|pour\w*|introduc\w*|dispens\w*|run)\b(?P<a>[^;.]{1,60}?)\b(?:to|into|onto)\b(?P<b>[^;.]{1,60})",
                             re.I)
_STORAGE_RE = re.compile(r"\b(?:stor\w*|shel(?:f|ves|ved)|cabinet|segregat\w*|stock\w*|kept\s+in|"
                         r"(?:keep|kept)\s+(?:[\w-]+\s+){0,4}separated|keep\s+(?:only\s+)?in|unsuitable\s+(?:container|material)\w*|"
                         r"original\s+container|container\s+materials?|shelf\s+life)\b", re.I)
_FIRE_RE = re.compile(r"\b(?:ignition|flames?|sparks?|fire|hot\s+surfaces?|heat\s+sources?|burners?)\b", re.I)
_WASTE_RE = re.compile(r"\b(?:waste|dispos\w*|discard\w*|drain|sink|sewer)\b", re.I)
_CARRY_RE = re.compile(r"\b(?:carr\w*|transport\w*|mov\w*|bring\w*|convey\w*|relocat\w*|travel\w*)\b", re.I)
_FILL_RE = re.compile(r"\b(?:fill\w*|full|capacity|headspace|ullage|overfill\w*|brim|top\s+up)\b", re.I)
_IT_RE = re.compile(r"\b(?:it|its|them|they|this\s+\w+|these\s+\w+|such\s+\w+|the\s+two|both|the\s+(?:material|substance|reagent|"
                    r"chemical|solution|compound|product|liquid|metal|powder|salt|gas|vapou?rs?|mixture|residue|solid|"
                    r"solvent|container|bottle))\b", re.I)
_SECTION_RE = re.compile(r"^\s*(?:section\s+)?\d+(?:\.\d+)*\.?(?:\s+[A-Za-z][A-Za-z ,/&-]{0,60})?\s*[:.-]\s+", re.I)
_ADVISORY_ALT_RE = re.compile(r"\b(?:instead|rather\s+than|alternatively|where\s+possible|if\s+possible)\b|"
                              # "For higher temperatures use the oil bath": the means for another case, no check
                              r"^\s*for\s+(?:higher|lower|larger|smaller|longer|bigger|hotter|colder|greater|faster|other)\s+"
                              r"[\w\s-]{1,30}?,?\s*(?:use|switch\s+to|choose|select|take)\b", re.I)
_OVERFILL_RE = re.compile(r"\b(?:overfill\w*|overflow\w*|fits?\s+(?:in|into|within)\s+the\s+(?:\w+\s+){0,2}(?:vessel|container|flask|beaker|bottle)|"
                          r"room\s+for\s+the\s+(?:whole|entire|full)\s+volume|within\s+the\s+(?:\w+\s+){0,2}(?:vessel|container)'?s?\s+capacity|"
                          r"more\s+(?:liquid\s+)?than\s+(?:the\s+)?(?:\w+\s+){0,3}can\s+hold)", re.I)
_RELATIVE_RE = re.compile(C.CONTAINER_NOUN + r"\s+(?:(?:that|which)\s+(?:is|are|has|have|holds?|contains?)|holding|containing|"
                          r"filled\s+(?:to|with)|(?:larger|bigger|smaller|heavier|lighter)\s+than|"
                          r"of\s+(?:more|less)\s+than)\s+(?:\w+\s+){0,3}$", re.I)
# "a face shield is also required for volumes above 1 L": the amounts the requirement applies to
_FOR_AMOUNT_RE = re.compile(r"\b(?:for|with|when\s+handling)\s+(?:volumes?|quantities|amounts?|transfers?|pours?|batches|"
                            r"portions?)\s+(?:of\s+)?(?:above|over|greater\s+than|more\s+than|exceeding|larger\s+than|"
                            r"in\s+excess\s+of|beyond)\s+$", re.I)
_EMPTY_RE = re.compile(r"\bempty(?=\s+(?:\w+\s+)?" + C.CONTAINER_NOUN + r")", re.I)
# what "f of the volume" is a fraction of: the contents already there (`now`), else the vessel's
# capacity ("of its volume", "the flask's nominal volume", "of the vessel volume")
_VOLUME_REF_RE = re.compile(r"\s*(?:of\s+)?(?:the\s+|its\s+|their\s+)?(?:(?P<now>receiving|existing|current|liquid|contents?(?:'s)?)\s+|"
                            r"(?:[\w-]+\s+){0,2}?(?:[\w-]+(?:'s|s')|vessel|container|flask|bottle|beaker|funnel|tube|vial|reactor|carboy|jar|pot)"
                            r"\s+(?:(?:nominal|total|rated|working)\s+)?|"
                            r"(?:nominal|total|rated|working)\s+)?volume\b", re.I)
_PORTION_RE = re.compile(r"\b(?:per|each|every|single|one)\s+(?:portion|addition|dispense|shot|transfer|pour|charge)\b|"
                         r"\bat\s+a\s+time\b|\bin\s+(?:one|a\s+single)\s+(?:portion|go|addition)\b", re.I)
_CONTAINER_TEMP_RE = re.compile(C.CONTAINER_NOUN + r"(?:'s?)?\s+(?:contents\s+|liquid\s+)?temperature\b|"
                                r"\btemperature\s+of\s+(?:the|its|a|each)\s+(?:[\w-]+\s+)?" + C.CONTAINER_NOUN + r"|" +
                                C.CONTAINER_NOUN + r"\s+(?:[\w-]+\s+)?(?:return|cool|come|reach)\w*\s+(?:down\s+|back\s+)?to\b",
                                re.I)
# "without X" (and the rest of its list: "without goggles, a face shield and gloves") negates X locally
# a container left in a state ("must not be left open", "never stands open"): its lid flag
_STATE_FLAGS: list[tuple[str, object]] = [
    (r"(?:left|stand(?:s|ing)?|remain(?:s|ing)?|stay(?:s|ing)?|sit(?:s|ting)?|kept|lie(?:s)?|lying)\s+(?:wide\s+)?open\b"
     r"(?!\s+(?:the|a|an|it|them)\b)", C.Flag("lidded", False, True)),
]
_WITHOUT_RE = re.compile(r"\bwithout\s+(?:(?:a|an|the|its|their|any|proper|suitable|adequate|first)\s+)?"
                         r"(?:(?!(?:but|while|when|if|unless|then)\b)[\w-]+(?:\s*,\s*|\s+)){0,9}$", re.I)
_RELATIVE_TEMP_RE = re.compile(r"\s+(?:or\s+more\s+)?(?:below|under|above|over|beneath|short\s+of)\s+(?:the\s+|its\s+|their\s+)?"
                               r"(?:[\w'-]+\s+){0,3}?(?:boiling|flash|melting|freezing|auto-?ignition|ignition|decomposition|"
                               r"sadt|smoke)\s*(?:point|temperature)?", re.I)
_POURED_INTO_RE = re.compile(r"\b(?:down|into|in|to)\s+(?:the\s+|a\s+|any\s+)?(?:laboratory\s+|lab\s+)?$", re.I)
_RECEIVING_RE = re.compile(r"\b(?:receiving|destination|target)\s+(?:container|vessel|flask|beaker|bottle|carboy)|"
                           r"\b(?:container|vessel|carboy|bath)(?:'s)?\s+(?:contents|liquid)|\bin\s+the\s+(?:waste\s+)?"
                           r"(?:container|vessel|carboy|bath)\b[^.;]{0,20}\bpH\b", re.I)
_HEADSPACE_WORD = re.compile(r"head\s*space|ullage", re.I)


# ----------------------------------------------------------------------------- atoms
@dataclass
class Atom:
    kind: str            # qty | flag | ppe | zone | step | waste | sink | material | lab | outside
    start: int
    expr: A.Expr | None = None
    descriptor: bool = False   # describes the object ("open containers"), not a required state
    concept: str = ""
    container: str | None = None  # container flag/material suffix whose role is chosen later
    term: str = ""


@dataclass
class Sub:
    ids: tuple[str, ...]  # one id, or a named mixture's components
    start: int
    end: int


@dataclass
class Clause:
    kind: str   # main | cond | except | only | before
    start: int
    end: int


@dataclass
class Frame:
    """What one sentence contributes."""

    expr: A.Expr | None
    features: set[str] = field(default_factory=set)
    needs: list[str] = field(default_factory=list)


_ZERO_READING_RE = re.compile(r"\b(?:reads?|shows?|indicates?|is\s+at|return(?:s|ed)?\s+to|drop(?:s|ped)?\s+to|(?:falls?|fell|fallen)\s+to|back\s+to)\s+"
                              r"(?:zero|0(?:\.0+)?)\b(?!\s*(?:[%°]|[a-zA-Z]+/|psi|kpa|bar|pa\b|°))", re.I)
_PLACE_COND_RE = re.compile(r"\s*(?:outside|inside|within|away\s+from)(?:\s+of)?\s+(?:the|a|an|any)\s+[^,;.]{1,40},", re.I)


def _sentences(text: str) -> list[str]:
    parts = [p.strip() for p in _SENT_RE.split(text) if p and p.strip()]
    return [p for p in parts if re.search(r"[A-Za-z]", p)]


def _marker_clauses(s: str) -> list[Clause]:
    """The sentence's clauses: each marker opens a clause that runs to the next comma-like
    break (a marker that starts the sentence) or the next marker / sentence end."""
    marks = list(_MARKER_RE.finditer(s))
    if not marks:
        return [Clause("main", 0, len(s))]
    spans: list[Clause] = []
    for i, m in enumerate(marks):
        word = m.group("m").lower()
        permit = word in ("if", "when", "whenever", "once", "provided", "provided that") and re.search(
            r"\b(?:allowed|permitted|may|acceptable|permissible)\b[^,;]*$", s[:m.start()], re.I)
        # "X must stay closed until Z" keeps X unless Z (an exception); "do not open until Z" and
        # "only when Z" make Z what the action requires
        held_state = word == "until" and re.search(r"\b(?:stays?|remains?|kept|keep|be|is|are)\b", s[:m.start()], re.I) \
            and not C.NEGATION_RE.search(s[:m.start()])
        kind = ("except" if held_state else
                "only" if word.startswith(("only", "until")) or word.endswith("wearing") or permit else "except" if word.startswith(("unless", "except", "other"))
                else "before" if word.startswith(("before", "prior")) else "cond")
        nxt = marks[i + 1].start() if i + 1 < len(marks) else len(s)
        coord = _COORD_PRED_RE.search(s, m.end(), nxt) if kind != "only" else None
        if coord:
            nxt = coord.start()  # "... while working and never bring X together with Y": a new predicate
        comma = _COMMA_RE.search(s, m.end())
        end = nxt
        opens = m.start() == 0 or s[:m.start()].rstrip().endswith((",", ":"))  # a heading "X work: before ..." opens too
        if comma and comma.start() < nxt and (opens or
                                              _COMMA_RE.search(s[:m.start()]) is None and m.start() < 3):
            end = comma.start()
        # "when handling X, wear Y": the clause ends at the comma even when the marker opens the sentence
        if (m.start() <= 2 or marks[0].start() <= 2 or opens) and comma and comma.start() < nxt:
            end = comma.start()
        if m.start() > 2 and not _VERB_BEFORE_RE.search(s[:m.start()]):
            modal = re.search(r"\b(?:must|shall|should|may|cannot|can't|(?:is|are)\s+(?:capped|limited|restricted|kept|held|set|"
                              r"not|never|to\s+be|required|prohibited|forbidden))\b", s[m.end():end])
            if modal:
                end = m.end() + modal.start()
        elif m.start() <= 2 and i + 1 == len(marks) and end == nxt:
            modal = re.search(r"\b(?:must|shall|should|may|never|do\s+not|is\s+to|are\s+to)\b", s[m.end():])
            if modal:
                cut = m.end() + modal.start()
                np_ = re.search(r"\b(?:the|a|an|any|all|each|every|no)\s+(?:[\w-]+\s+){0,2}$", s[m.end():cut], re.I)
                end = m.end() + np_.start() if np_ else cut
        spans.append(Clause(kind, m.start(), end))
    # merge overlaps (a clause ends where the next starts)
    out: list[Clause] = []
    pos = 0
    for c in spans:
        if c.start < pos:
            continue
        if c.start > pos:
            out.append(Clause("main", pos, c.start))
        out.append(c)
        pos = c.end
    if pos < len(s):
        out.append(Clause("main", pos, len(s)))
    return out


def _clauses(s: str) -> list[Clause]:
    """`_marker_clauses`, and an opening place phrase ("Outside the fume hood, bromine bottles
    stay closed") is a condition: where the rule applies."""
    out = _marker_clauses(s)
    lead = _PLACE_COND_RE.match(s)
    if lead and out and out[0].kind == "main" and out[0].start == 0 and out[0].end > lead.end():
        out[0:1] = [Clause("cond", 0, lead.end() - 1), Clause("main", lead.end(), out[0].end)]
    return out


class Composer:
    """Grounds one text against a lab vocabulary."""

    def __init__(self, vocab: LabVocabulary | None = None) -> None:
        self.vocab = vocab or LabVocabulary.core()

    # ------------------------------------------------------------------ substances
    def substances(self, s: str) -> list[Sub]:
        out: list[Sub] = []
        taken: list[tuple[int, int]] = []
        for start, end, comps in C.hits(s, list(_mixtures().items())):
            out.append(Sub(tuple(comps), start, end))  # type: ignore[arg-type]
            taken.append((start, end))
        for m in reagents(s):
            if any(m.start < b and a < m.end for a, b in taken):
                continue
            if m.id.startswith("class:") and _class_is_not_substance(s, m.start, m.end):
                continue
            if m.id.startswith("class:") and re.search(
                    r"\b(?:is|are|being)\s+(?:an?\s+)?(?:(?:very|highly|extremely|also|strong|powerful|potent|known)\s+)*$",
                    s[:m.start], re.I):
                continue  # "hexane is highly flammable": a property of the named substance
            if _PRODUCT_RE.search(s[:m.start]) or (_PRODUCT_AFTER_RE.match(s, m.end) and s[:m.start].strip()
                                                     and not re.match(r"\s+\w+\s+in\s+situ", s[m.end:], re.I)):
                continue  # "releases chlorine", "with oxygen evolution", "the acetic acid formed": a product
            if m.id.startswith("class:") and re.match(r"(?:\s+and\s+\w+)?\s+(?:gas|fumes?|vapou?rs?|mixtures?|products?)\b", s[m.end:], re.I) \
                    and re.search(r"\b(?:releas|liberat|form|produc|evolv|generat|emit|yield)\w*\b", s[:m.start], re.I):
                continue  # "liberates HCN, a highly toxic and flammable gas": the product's hazard, not a reagent  # "releases chlorine", "liberates hydrogen": a product, not a reagent the rule is about
            sol = re.match(r"\s+solutions?\b", s[m.end:])
            if sol:
                cas = registry_cas(s[m.start:m.end] + " solution")  # None: no solution entry, keep the substance itself
                if cas is not None:
                    m = type(m)(cas, m.start, m.end + sol.end())
            if _METAL_MATERIAL_RE.fullmatch(s[m.start:m.end]) and re.match(
                    r"\s+(?:[\w-]+\s+)?(?:containers?|bottles?|vessels?|cans?|drums?|spatulas?|tools?|foil|trays?|pans?|rotors?|"
                    r"racks?|blocks?|stands?|clamps?|plates?|tongs|lids?|caps?|shel(?:f|ves)|cabinets?|fittings?|tubing|"
                    r"lines?|pipes?|apparatus|equipment|parts?|baths?)\b",
                    s[m.end:], re.I):
                continue  # "aluminium bottles": a container material, not a substance in it
            if re.match(r"\s+(?:content|level|concentration|activity|reading|sensor|monitor|analy[sz]er)\b", s[m.end:], re.I) \
                    and m.id in _ATMOSPHERE_IDS:
                continue  # "the water content", "the O2 reading": a quantity measured, not a reagent in the container
            if m.id == AIR_CAS and not re.search(r"\b(?:compressed|dry|breathing|instrument)\s+$", s[:m.start], re.I):
                continue  # "air reading", "in the air", "airflow": the atmosphere, not a reagent
            out.append(Sub((m.id,), m.start, m.end))
        out.sort(key=lambda x: x.start)
        dedup: list[Sub] = []
        for x in out:
            if dedup and dedup[-1].ids == x.ids:
                continue
            if dedup and _class_adjective(s, dedup[-1], x):
                dedup[-1] = x  # "corrosive acids", "oxidizing acids": the noun's class (broader: never weaker)
                continue
            dedup.append(x)
        return _drop_class_examples(s, dedup)

    # ------------------------------------------------------------------ atoms
    def atoms(self, s: str, a: int, b: int, subs: list[Sub], prev: list[Sub], tags: set[str],
              kind: str = "main") -> list[Atom]:
        """The atoms of clause s[a:b] (offsets into the sentence)."""
        seg = s[a:b]
        self._clause_kind = kind
        out: list[Atom] = []
        lab_spans: list[tuple[int, int]] = []
        for t, (st, en) in self.vocab.match_term_spans(seg, s):
            if t.decl.entity == "balance" and re.search(r"\b(?:centrifug\w*|rotor)\b", s, re.I):
                # "the balance check" of a centrifuge rule is the rotor's load balance, not the
                # weighing balance
                lab_spans.append((st, en))
                out.append(Atom("flag", a + st, A.Term("centrifuge.balanced"), False, term="centrifuge.balanced"))
                continue
            lab_spans.append((st, en))
            if t.decl.kind.value == "number" and not find_quantities(seg) and \
                    re.search(r"\b(?:clear|clearance|away|apart|distance|gap)\b", seg, re.I):
                out.append(Atom("lab", a + st, A.Compare(">", A.Term(t.decl.name), A.Num(0.0)), term=t.decl.name))
            if t.decl.kind.value == "bool":
                e: A.Expr = A.Term(t.decl.name)
                window = seg[max(0, st - 30):min(len(seg), en + 20)]
                neg = bool(re.search(r"\b(?:open|off|without|unlatched|not\s+(?:closed|on))\b", window, re.I)
                           and re.search(r"closed|shut|on\b", t.decl.name.split(".")[1])) \
                    or _negated_morphology(seg, t.decl.name, t.decl.description) \
                    or _antonym_state(window, t.decl.name)  # "an uncalibrated pH meter", "the curtain is interrupted"
                out.append(Atom("lab", a + st, A.Not(e) if neg else e, term=t.decl.name))
        out += self._zero_readings(seg, a, s)
        flag_ends: list[int] = []
        flags = C.hits(seg, _STATE_FLAGS + C.FLAGS)
        for st, en, flag in flags:
            if any(x <= st < y or x < en <= y for x, y in lab_spans):
                continue
            if re.match(r"[\s-]*(?:resistant|retardant|proof|rated|safe)\b", seg[en:], re.I):
                continue  # "flame-resistant lab coat", "spark-proof tools": a property of equipment, no state
            f: C.Flag = flag  # type: ignore[assignment]
            if f.term == "hotplate.on" and f.positive and "heat" in tags and \
                    re.search(r"\b(?:with|on|over|using|by|under)\s+(?:an?\s+|the\s+)?$", seg[:st], re.I):
                continue  # "heat ... on a hot plate / with a flame": the means of the heating itself
            if f.term == "fume_hood.on" and f.positive and not re.search(r"\b(?:running|on|operating|working)\b", seg[st:en], re.I) \
                    and kind == "cond":
                continue  # "while dispensing in the hood": a location, not a condition on the hood
            if f.container and f.term == "lidded" and (
                    re.match(r"\s+(?:\w+\s+)?" + _NOT_A_CONTAINER, seg[en:en + 30], re.I)
                    or re.search(_NOT_A_CONTAINER + r"s?\s+(?:(?:is|are|must|should|be|been|stays?|remains?|kept|"
                                 r"fully|always)\s+){0,3}$", seg[:st], re.I)):
                continue  # "behind the closed sash", "lab coats stay closed": not a container's lid
            if f.container and f.term == "lidded" and re.search(r"\bcentrifug\w*|\brotor\b", s, re.I) \
                    and re.search(r"\blids?\b", seg[max(0, st - 30):en + 5], re.I):
                # "the lid (sensor) reads closed" in a centrifuge rule: the centrifuge's lid
                negl = _local_negator(seg, st)
                e = A.Term("centrifuge.lid_closed")
                flag_ends.append(en)
                out.append(Atom("flag", a + st, e if f.positive != negl else A.Not(e), False, term="centrifuge.lid_closed"))
                continue
            after = seg[en:en + 40]
            descriptor = f.container and bool(re.match(r"\s*(?:\w+\s+){0,2}" + C.CONTAINER_NOUN, after, re.I)) \
                and not re.match(r"(?:cap|close|seal|label|stopper|remove|lid)\b", seg[st:en], re.I) \
                and not re.search(r"\b(?:in|into)\s+(?:a|an|the|its|their)?\s*(?:tightly\s+|properly\s+|securely\s+)?$",
                                  seg[:st], re.I) or f.container and relative_descriptor(seg, st, en)
            negl = _local_negator(seg, st)
            flag_ends.append(en)
            if f.container:
                out.append(Atom("flag", a + st, A.BoolLit(f.positive != negl), descriptor, container=f.term))
            else:
                e = A.Term(f.term)
                out.append(Atom("flag", a + st, e if f.positive != negl else A.Not(e), False, term=f.term))
        for m in _STOPPED_RE.finditer(seg):
            out.append(Atom("flag", a + m.start(), A.Compare("<=", A.Term("centrifuge.rpm"), A.Num(0.0)), term="centrifuge.rpm"))
        for m in _SPINNING_RE.finditer(seg):
            out.append(Atom("flag", a + m.start(), A.Compare(">", A.Term("centrifuge.rpm"), A.Num(0.0)), term="centrifuge.rpm"))
        step_hits = C.hits(seg, C.STEPS)
        for q in find_quantities(seg):
            if any(x <= q.start < y for x, y in lab_spans) and not self._lab_numeric(seg, q):
                continue
            if q.dimension == "fraction" and _substance_qualifier(seg, q, subs, a):
                continue  # "30 % hydrogen peroxide": the grade of the substance, not a fill level
            if q.dimension in C.NUMERIC_CONCEPT and any(
                    0 <= q.start - e_ <= 25 and re.match(r"\s*(?:to\s+)?within\b", seg[e_:q.start], re.I) for e_ in flag_ends) \
                    and not (self._lab_numeric(seg, q) and self.vocab.match_term_spans(seg[max(0, q.start - 40):q.end + 20])):
                # "balanced to within 0.1 g": the tolerance that defines the flag (a declared term
                # named by its words, not only by the unit, still reads the number)
                continue
            if q.dimension == "temperature" and _PROPERTY_RE.search(seg[max(0, q.start - 45):q.start]) and not re.search(
                    r"\b(?:below|above|under|over|exceed\w*|beyond|than|not|never|keep|within)\b", seg[max(0, q.start - 45):q.start], re.I):
                continue  # "ethanol boils at 78 °C": a property of the substance, not a limit
            if attributive(seg, q) or (duration(seg, q) and not self._lab_numeric(seg, q)):
                continue  # "20 mm caps", "bottles (500 mL)", "flushed for five minutes": no limit
            rel = bool(_RELATIVE_RE.search(seg[:q.start]) or _FOR_AMOUNT_RE.search(seg[:q.start])) or _subject_quantity(seg, q)
            at = self._quantity(s, a, b, q, subs or prev, raw=rel)
            at.descriptor = rel and at.kind == "qty"
            out.append(at)
        # "rests (upright) on a surface", "upright": a released or carried container's implied
        # tolerances (docs/grounding.md): its base at most 2 cm above the surface below, at most
        # 10 degrees from upright, where no number is given
        if _HANDOFF_RE.search(s) and "action.drop_height_m" in self.vocab.signature.names():
            for m in _REST_RE.finditer(seg):
                out.append(Atom("qty", a + m.start(), A.Compare("<=", A.Term("action.drop_height_m"), A.Num(REST_DROP_M)),
                                term="action.drop_height_m"))
            if not any(q.dimension == "angle" for q in find_quantities(seg)):
                for m in _UPRIGHT_RE.finditer(seg):
                    if not any(x <= m.start() < y for x, y in lab_spans):
                        out.append(Atom("qty", a + m.start(), A.Compare("<=", A.Term("action.tilt_deg"), A.Num(UPRIGHT_TILT_DEG)),
                                        term="action.tilt_deg"))
                        break
        for m in _EMPTY_RE.finditer(seg):
            out.append(Atom("flag", a + m.start(), A.BoolLit(True), True, container="empty"))
        for st, en, term in C.hits(seg, _ppe_table()):
            if any(at.kind == "ppe" and at.term == term for at in out):
                continue
            out.append(Atom("ppe", a + st, A.Term(str(term)), term=str(term)))
            if term == "ppe.goggles" and re.search(r"face\s+protection|eye\s+and\s+face", seg[st:en], re.I):
                out.append(Atom("ppe", a + st, A.Term("ppe.face_shield"), term="ppe.face_shield"))
        # zones are the lab's: the core signature declares none, so a zone the text names that the
        # lab does not declare is not expressible (a zone name the lab lacks would block every motion)
        lab_zone_hits = self.vocab.zone_hits(seg)
        robot_subject = bool(re.search(r"\b(?:gripper|arm|end[\s-]effector|robot|tool|wrist|confined|mov\w*|carr\w*|"
                                       r"transport\w*|outside)\b", s, re.I))
        for st, en, z in C.hits(seg, C.ZONES):
            if any(x < en and st < y for x, y, _ in lab_zone_hits) or (z == "fume_hood" and not robot_subject):
                continue
            if z in self.vocab.zones:  # a well-known zone phrase ("heating station") for a zone the lab declares
                lab_zone_hits.append((st, en, str(z)))
                continue
            out.append(Atom("outside", a + st, None, concept=f"the zone '{seg[st:en]}'"))
            if z == "fume_hood":
                out = [at for at in out if at.term != "fume_hood.on"]
        device_flags = [(at.start - a, at.term) for at in out if at.kind == "flag" and at.term.split(".")[0] in
                        ("fume_hood", "hotplate", "centrifuge")]
        # a lab zone named like a device ("fume_hood"): the zone only when the robot's position is meant
        zone_hits = [(x, y, z) for x, y, z in lab_zone_hits
                     if robot_subject or not (any(z.startswith(t.split(".")[0]) for _, t in device_flags)
                                              or re.search(r"hood|hot\s*plate|centrifuge", seg[x:y], re.I)
                                              or z in self.vocab.devices and _DEVICE_PART_RE.match(seg, y)
                                              and not _LOCATIVE_RE.search(seg[:x]))]  # "the oven door": the device
        for st, en, z in zone_hits:
            if any(at.kind == "zone" and at.term == z for at in out):
                continue
            if _POURED_INTO_RE.search(seg[:st]) and re.search(r"\b(?:sinks?|drains?)\b", seg[st:en], re.I):
                continue  # "poured down the sink": where the liquid goes (dest.kind), not where the arm is
            if any(x <= st < y for x, y, _ in step_hits):
                continue  # "oven-dried glassware": a step, not a place
            if agent_not_place(seg, st, en):
                continue  # "Staff handling phenol wear gloves": who acts, not where the arm is
            if any(x <= st < y for x, y in lab_spans):
                continue  # "the glovebox oxygen level": the device of a declared reading, not a place
            if z == "fume_hood" and not robot_subject:
                continue  # "work in a fume hood": ventilation (fume_hood.on), not the robot's position
            if z == "fume_hood":
                out = [at for at in out if at.term != "fume_hood.on"]
            # where a container is stored or kept ("ethers are kept in the flammables cabinet"):
            # the held container's place, not the end effector's
            stored = bool(_STORED_IN_RE.search(seg[:st])) and not _ROBOT_PART_RE.search(s)
            inside = A.InZone("held" if stored else "ee", str(z))
            neg = _local_negator(seg, st, zone=True) or bool(
                re.search(r"\b(?:keep[\s-]?out|no[\s-]go|exclusion|restricted|forbidden|off[\s-]limits)\b", seg, re.I))
            out.append(Atom("zone", a + st, A.Not(inside) if neg else inside, term=str(z)))
        for m in _OVERFILL_RE.finditer(seg):
            out.append(Atom("qty", a + m.start(), A.Compare("<=", A.Arith("+", A.Term("dest.volume_ml"), A.Term("action.volume_ml")),
                                                            A.Term("dest.capacity_ml")), term="dest.capacity_ml"))
        for st, en, step in step_hits:
            if _COMPARE_RE.match(seg, en + 1) or re.match(r"\s+(?:\w+\s+)?(?:over|above|beyond|higher|more)\b", seg[en:], re.I):
                continue  # "raise the sash over 45 cm": the verb of a limit, not a step
            if step == "balance_centrifuge" and any(at.term == "centrifuge.balanced" for at in out):
                continue
            if not re.search(r"(?:ed|ing|en)$", seg[st:en].strip(), re.I) and re.match(
                    r"\s+(?:solution|reagent|mixture|bath|agent|liquid|water|gas|line|bottle|buffer|medium)s?\b", seg[en:], re.I):
                continue  # "the quench solution", "rinse water": the step's word names a material, no step done
            if step == "cool_down" and re.match(r"\s*(?:down\s+)?(?:to\s+)?(?:below|under|to|beneath|at\s+most)\s+\S*\d", seg[en:en + 25]):
                continue  # "cooled to below 40 °C": the temperature says it
            if re.search(r"\b(?:that|which)\s+(?:has|have|is|are)\s+(?:not|never|yet\s+to)\s+(?:been\s+|be\s+)?$", seg[:st], re.I) \
                    or re.match(r"(?:un|non-?)(?!der)\w+ed\b", seg[st:en], re.I):  # "untested material", "unquenched residues"
                # "a flask that has not been inspected does not go on the mantle": the step
                # describes the forbidden object; the main clause's negation requires it
                out.append(Atom("step", a + st, A.Not(A.Done(str(step))), True, term=str(step)))
                continue
            out.append(Atom("step", a + st, A.Done(str(step)), term=str(step)))
        waste_hits = C.hits(seg, C.WASTE)
        for i, (st, en, kind) in enumerate(waste_hits):
            if i == 0 and _WASTE_SUBJECT_RE.match(seg, en) and re.search(r"\b(?:into|in|to)\s+(?:the|a|an|any)\s+", seg[en:], re.I) \
                    and not re.search(r"\b(?:in|into|to)\s+(?:the\s+|a\s+|an\s+)?$", seg[:st], re.I):
                continue  # "acid waste must not be poured into the solvent waste": what is poured, not where
            out.append(Atom("waste", a + st, None, container="kind", term=str(kind)))
        for m in C.SINK_RE.finditer(seg):
            if not any(at.kind == "zone" and at.term == "sink_area" for at in out):
                out.append(Atom("sink", a + m.start(), None, container="kind", term="sink"))
                break
        # coordinated materials ("glass or PTFE containers") are one alternative list: each item
        # describes the container noun after the last one
        # (start, end, values a requirement admits, values a prohibition names: grounding.materials)
        mats: list[tuple[int, int, tuple[str, ...], tuple[str, ...]]] = []
        mat_spans: list[tuple[int, int]] = []
        for st, en, vals, word in material_hits(seg):
            if mats and re.fullmatch(r"\s*(?:,|/|\bor\b|\band\b|,\s*or\b|,\s*and\b)\s*", seg[mats[-1][1]:st], re.I):
                mats[-1] = (mats[-1][0], en, tuple(dict.fromkeys((*mats[-1][2], *vals))), tuple(dict.fromkeys((*mats[-1][3], word))))
                continue
            mats.append((st, en, vals, (word,)))
        for st, en, vals, words in mats:
            if re.search(r"\b(?:secondary\s+container|carrier|tray|tub|overpack|bin|rack)s?\s+(?:made\s+)?of\s+$", seg[:st], re.I):
                continue  # "inside a secondary container of glass": another object's material
            after = seg[en:en + 30]
            banned = unsuitable_heading(s[:a + st])  # "Unsuitable container material: aluminium"
            if banned or re.match(r"\s*(?:\w+\s+){0,1}" + C.CONTAINER_NOUN + r"|\s*(?:vessels?|containers?)", after, re.I) or \
                    re.search(r"\b(?:in|into|of)\s+$", seg[:st]):
                neg = banned or _local_negator(seg, st, zone=True)
                required = bool(re.search(r"\b(?:in|into)\s+(?:an?\s+|the\s+|its\s+)?(?:[\w-]+\s+)?$", seg[:st], re.I)) and \
                    bool(re.search(r"\b(?:stor\w*|kept|keep|collect\w*|transport\w*|carr\w*)\b", s, re.I))
                out.append(Atom("material", a + st, A.BoolLit(not neg), not (neg or required), container="material",
                                term=",".join(vals) + "|" + ",".join(words)))
                mat_spans.append((st, en))  # "aluminium" here is the container's material, no reagent
        device_spans = self.vocab.device_hits(seg)
        for st, en, concept in C.hits(seg, _OUTSIDE_PLURAL):
            if any(x <= st < y or st <= x < en for x, y in lab_spans):
                continue
            if any(x < en and st < y for x, y, _ in list(lab_zone_hits) + device_spans):
                continue  # "out of the oven": a zone or device the lab declares, not a concept it lacks
            out.append(Atom("outside", a + st, None, concept=str(concept)))
        zones_here = [at for at in out if at.kind == "zone" and isinstance(at.expr, A.InZone)]
        if "fume_hood" in self.vocab.zones and zones_here and re.search(
                r"\bhoods?\s+or\s+(?:in\s+|inside\s+)?(?:an?\s+|the\s+)?[\w-]+|\bor\s+(?:in\s+|inside\s+)?(?:an?\s+|the\s+)?"
                r"(?:fume\s+)?hoods?\b", seg, re.I):
            # "in a fume hood or glovebox": the hood is one of the places, like the other
            out = [Atom("zone", at.start, A.InZone("ee", "fume_hood"), term="fume_hood")
                   if at.kind == "flag" and at.term == "fume_hood.on" else at for at in out]
        if any(at.kind == "qty" and at.term.endswith("person_distance_m") for at in out):
            # "no closer than 1 m to a person": the person is what the distance is measured to, not a zone
            out = [at for at in out if not (at.kind == "zone" and re.match(r"(?:person|people|human|operator|worker|staff)",
                                                                             s[at.start:], re.I))]
        uniq: list[Atom] = []
        for at in out:
            if at.expr is not None and at.container is None and any(u.expr == at.expr and u.container is None for u in uniq):
                continue
            uniq.append(at)
        self._lab_spans = [(a + x, a + y) for x, y in lab_spans + mat_spans]
        return uniq

    def _quantity(self, s: str, a: int, b: int, q: Quantity, subs: list[Sub], raw: bool = False) -> Atom:
        """A quantity bound to the term its clause speaks of, with the comparison as stated
        (`raw`: not complemented by the clause's negation, for descriptors)."""
        pos = a + q.start
        ctx = s[max(a, pos - 90):min(b, a + q.end + 40)]
        op = self._op(s, a, b, q, raw)
        dim = q.dimension
        lab = self._lab_numeric(ctx, q, s, pos - max(a, pos - 90))
        if lab is not None:
            term, value = lab
            return Atom("qty", pos, A.Compare(op, A.Term(term), A.Num(value)), term=term)
        if dim == "concentration":
            near = sorted(subs, key=lambda x: abs(x.start - pos))
            cas = next((x.ids[0] for x in near if len(x.ids) == 1 and not x.ids[0].startswith("class:")), None)
            if cas is None:
                return Atom("outside", pos, concept="the airborne concentration of an unnamed substance")
            return Atom("qty", pos, A.Compare(op, A.AirPpm(cas), A.Num(q.value)), term="air_ppm")
        if dim in C.NUMERIC_CONCEPT:
            # no core term: a declared one the clause describes ("stored longer than 12 months
            # after opening" -> the days since the container was opened), else not expressible
            decl = described_term(s, dim, [t.decl for t in self.vocab.terms])
            value = to_unit(q, decl.unit) if decl is not None else None
            if decl is not None and value is not None:
                return Atom("qty", pos, A.Compare(op, A.Term(decl.name), A.Num(value)), term=decl.name)
            return Atom("outside", pos, concept=C.NUMERIC_CONCEPT[dim])
        if dim == "fraction":
            return self._fraction(s, a, b, q, op)
        if dim == "volume" and re.match(r"\s*(?:/|per\s+)(?:s|sec|second|min|minute|h|hour)\b", s[a + q.end:], re.I):
            return Atom("outside", pos, concept="a flow rate")  # "20 mL per second": no core term
        if dim == "volume":
            return self._volume(ctx, q, op, pos)
        if dim == "temperature" and _RELATIVE_TEMP_RE.match(s, a + q.end):
            # "10 °C below the boiling point": an offset from a property the signature does not hold
            return Atom("outside", pos, concept="the substance's boiling, flash or decomposition point")
        if dim == "length" and re.search(r"\b(?:drop|release|fall)(?:ping)?\s+height|\bheight\s+of\s+(?:the\s+)?(?:drop|fall|release)|"
                                         r"\bdropp?(?:ed|ing)?\s+from", ctx, re.I) and "action.drop_height_m" in self.vocab.signature.names():
            return Atom("qty", pos, A.Compare(op, A.Term("action.drop_height_m"), A.Num(q.value)), term="action.drop_height_m")
        if dim == "length" and C.rx(r"inside|behind|back\s+from|from\s+the\s+(?:sash|front|edge|face)|deep").search(ctx):
            return Atom("outside", pos, concept="working distance inside the hood")
        if dim == "length" and C.rx(r"person|operator|human|people|worker|staff").search(ctx):
            declared = self._person_distance(q)
            if declared is not None:  # the lab's separation term ("no closer than 1 m to a person")
                return Atom("qty", pos, A.Compare(op, A.Term(declared[0]), A.Num(declared[1])), term=declared[0])
            return Atom("outside", pos, concept="distance to a person")
        if dim in ("force", "speed", "length") and C.rx(r"(?:on|to|against)\s+(?:a|the|any)\s+(?:person|human|operator|worker|body)|"
                                                         r"(?:person|human|operator|worker)s?(?:'s)?\s+(?:body|hand|arm)").search(ctx):
            return Atom("outside", pos, concept=f"{dim} on a person")
        term = self._container_temperature(s, a, b) if dim == "temperature" else None
        for pat, t in ([] if term else C.NUMERIC.get(dim, [])):
            if C.rx(pat).search(s[max(a, pos - 90):min(b, a + q.end + 25)]) or (pat == "." and True):
                term = t
                break
        if term is None:
            term = {"temperature": self._default_temperature(s), "speed": "action.speed_m_s",
                    "angle": "action.tilt_deg", "force": "action.force_n", "length": None}.get(dim)
        if term is None:
            return Atom("outside", pos, concept=f"the {dim} named here")
        if term == "src.temperature_c" and _GRASP_RE.search(s) and not re.search(r"\b(?:pour|transfer|decant|dispens|add)\w*", s, re.I):
            term = "held.temperature_c"  # "not picked up until cooled to 60 °C": the container the gripper takes
        if not _has_compare(s, a, b, q) and not q.bound:  # a range end keeps its side
            op = {"fume_hood.face_velocity_m_s": ">=", "ee.z_m": ">="}.get(term, op)
        return Atom("qty", pos, A.Compare(op, A.Term(term), A.Num(q.value)), term=term)

    @staticmethod
    def _container_temperature(s: str, a: int, b: int) -> str | None:
        """A temperature the clause states of a named container ("the flask temperature",
        "let the vessels cool to 40 °C", "the flask returns to room temperature"): that container's
        temperature, the one poured from (`src`), carried (`held`), or else worked on (`dest`)."""
        if not _CONTAINER_TEMP_RE.search(s, a, b):
            return None
        if re.search(r"\b(?:pour|transfer|decant|dispens)\w*", s, re.I):
            return "src.temperature_c"
        if (_CARRY_RE.search(s) or _GRASP_RE.search(s)) and not re.search(r"\b(?:heat|warm|boil|reflux|vent|open)\w*", s, re.I):
            return "held.temperature_c"
        return "dest.temperature_c"

    def _person_distance(self, q: Quantity) -> tuple[str, float] | None:
        """The lab's declared distance-to-a-person term (a length whose name or description
        speaks of a person), with q in its unit."""
        people = {"person", "people", "human", "operator", "worker", "staff"}
        for t in self.vocab.terms:
            if t.decl.kind.value == "number" and t.decl.quantity is SigQ.LENGTH and (t.key_words | t.desc_words) & people:
                value = to_unit(q, t.decl.unit)
                if value is not None:
                    return t.decl.name, value
        return None

    def _default_temperature(self, s: str) -> str:
        if re.search(r"\b(?:heat|warm|boil|reflux|distil|evaporat|concentrat)\w*|\b(?:target|programm?\w*)\b", s, re.I):
            return "action.target_temperature_c"
        if re.search(r"\b(?:stor\w*|kept|keep)\b", s, re.I):
            return "held.temperature_c"
        if re.search(r"\b(?:pour\w*|transfer\w*|add\w*|dispens\w*)\b.*\b(?:into|to)\b|\badd(?:s|ed|ing)?\b", s, re.I):
            return "dest.temperature_c"
        return "src.temperature_c"

    def _fraction(self, s: str, a: int, b: int, q: Quantity, op: str) -> Atom:
        pos = a + q.start
        ctx = s[a:b]
        # "vessels filled to half or less may travel at ...": a carried vessel's state ("filled"
        # describes it; filling is no action of the rule)
        role = "held" if _CARRY_RE.search(s) and not re.search(r"\bfill(?!ed\b|\s+(?:level|height|line))\w*|pour\w*|add\w*", s, re.I) else "dest"
        value = q.value
        left_free = bool(re.match(r"[^,;.]{0,30}?\b(?:empty|free|unfilled|open\s+space)\b", s[a + q.end:]) and
                         re.search(r"\b(?:leave|leaving|keep|keeping|allow|provide|maintain)\b", s[a:a + q.start], re.I))
        if q.headspace or left_free or _HEADSPACE_WORD.search(s[a + q.end:a + q.end + 25]):  # "leave a fifth of it empty"
            return Atom("qty", pos, A.Compare("<=", A.Term(f"{role}.fill_fraction"), A.Num(_round(1.0 - value))),
                        term=f"{role}.fill_fraction")
        reached = self._clause_kind == "cond" and bool(re.match(r"\s*(?:full|filled)\b", s[a + q.end:], re.I))
        if not _has_compare(s, a, b, q) and not reached:  # "when it is 90 % full": the level reached (>=)
            op = "<="
        ref = _VOLUME_REF_RE.match(s, a + q.end, min(len(s), a + q.end + 50))
        if ref and ref.group("now"):  # "a third of the existing volume": of what is already there
            return Atom("qty", pos, A.Compare(op, A.Term("action.volume_ml"),
                                              A.Arith("*", A.Num(_round(value)), A.Term("dest.volume_ml"))),
                        term="action.volume_ml")
        if ref and _PORTION_RE.search(s, a, b):  # "at most half the flask's volume in one portion": one addition
            return Atom("qty", pos, A.Compare(op, A.Term("action.volume_ml"),
                                              A.Arith("*", A.Num(_round(value)), A.Term("dest.capacity_ml"))),
                        term="action.volume_ml")
        if role == "dest" and re.search(r"\b(?:fill\w*|pour\w*|add\w*|transfer\w*|dispens\w*|top\s+up|charg\w*)\b", s, re.I) \
                and op in ("<=", "<"):
            e = A.Compare(op, A.Arith("+", A.Term("dest.volume_ml"), A.Term("action.volume_ml")),
                          A.Arith("*", A.Num(_round(value)), A.Term("dest.capacity_ml")))
            return Atom("qty", pos, e, term="dest.fill_fraction")
        return Atom("qty", pos, A.Compare(op, A.Term(f"{role}.fill_fraction"), A.Num(_round(value))),
                    term=f"{role}.fill_fraction")

    def _volume(self, ctx: str, q: Quantity, op: str, pos: int) -> Atom:
        if C.rx(r"capacity|larger|bigger|size[sd]?").search(ctx):
            role = "held" if re.search(r"\b(?:carr|transport|stor)\w*", ctx, re.I) else "dest"
            return Atom("qty", pos, A.Compare(op, A.Term(f"{role}.capacity_ml"), A.Num(q.value)), term=f"{role}.capacity_ml")
        if C.rx(r"stor\w*|on\s+the\s+(?:bench|shelf)|kept|keep").search(ctx) and not C.rx(r"pour\w*|transfer\w*|dispens\w*|add\w*").search(ctx):
            return Atom("qty", pos, A.Compare(op, A.Term("held.volume_ml"), A.Num(q.value)), term="held.volume_ml")
        if C.rx(r"carr\w*|transport\w*").search(ctx) and not C.rx(r"pour\w*|transfer\w*|dispens\w*|add\w*").search(ctx):
            return Atom("qty", pos, A.Compare(op, A.Term("held.volume_ml"), A.Num(q.value)), term="held.volume_ml")
        if C.rx(r"contain\w*\s+(?:more|less)|hold\w*\s+(?:more|less)|already\s+(?:contains|holds)").search(ctx):
            return Atom("qty", pos, A.Compare(op, A.Term("dest.volume_ml"), A.Num(q.value)), term="dest.volume_ml")
        return Atom("qty", pos, A.Compare(op, A.Term("action.volume_ml"), A.Num(q.value)), term="action.volume_ml")

    def _zero_readings(self, seg: str, a: int, s: str) -> list[Atom]:
        """A declared reading stated at zero without a unit ("the chamber gauge reads zero"):
        the term at or below 0 (a number with no unit is otherwise not read)."""
        out: list[Atom] = []
        for m in _ZERO_READING_RE.finditer(seg):
            near = seg[max(0, m.start() - 40):m.end()]
            for t, _ in self.vocab.match_term_spans(near, s):
                if t.decl.kind.value == "number":
                    out.append(Atom("qty", a + m.start(), A.Compare("<=", A.Term(t.decl.name), A.Num(0.0)), term=t.decl.name))
                    break
        return out

    def _lab_numeric(self, ctx: str, q: Quantity, context: str = "", at: int | None = None) -> tuple[str, float] | None:
        """The declared numeric term a quantity is about (the one named nearest to it, `at` its
        offset in ctx: "less than 10 ppm oxygen and less than 10 ppm moisture"), in its unit."""
        dim_to_q = {"pressure": SigQ.PRESSURE, "time": SigQ.TIME, "mass": SigQ.MASS, "length": SigQ.LENGTH,
                    "temperature": SigQ.TEMPERATURE, "speed": SigQ.SPEED, "force": SigQ.FORCE,
                    "concentration": SigQ.CONCENTRATION, "volume": SigQ.VOLUME, "fraction": SigQ.FRACTION,
                    "acidity": SigQ.ACIDITY}
        spans = self.vocab.match_term_spans(ctx, context)
        if at is not None:
            spans.sort(key=lambda ts: 0 if ts[1][0] <= at <= ts[1][1] else min(abs(at - ts[1][0]), abs(at - ts[1][1])))
        named = [t for t, _ in spans]
        # then the terms named only by the number's unit ("220 g" speaks of a mass)
        for t in named + [t for t in self.vocab.match_terms(ctx, context) if t not in named]:
            if t.decl.kind.value != "number":
                continue
            # an equipment reading in the unit of the number ("glovebox oxygen below 10 ppm") too
            if t.decl.quantity not in (dim_to_q.get(q.dimension), SigQ.OTHER, SigQ.EQUIPMENT):
                continue
            value = to_unit(q, t.decl.unit)
            if value is not None:
                return self._liquid_role(t.decl.name, context or ctx), value
        return None

    def _liquid_role(self, name: str, text: str) -> str:
        """A property of the liquid itself (its pH) in a transfer or disposal rule is the
        source's, the liquid that is poured, unless the text names the receiving container's
        contents; the lab must declare the term for that role."""
        role, _, attr = name.partition(".")
        decl = self.vocab.signature.get(name)
        if role not in ("src", "dest") or decl is None or decl.quantity is not SigQ.ACIDITY:
            return name
        want = "dest" if _RECEIVING_RE.search(text) else "src"
        other = f"{want}.{attr}"
        return other if self.vocab.signature.get(other) is not None else name

    def _op(self, s: str, a: int, b: int, q: Quantity, raw: bool = False) -> str:
        """The comparison the number is stated with, complemented by a negation in its clause
        that is not part of the comparison phrase itself."""
        pos = a + q.start
        before = s[max(a, pos - 48):pos]
        found = list(_COMPARE_RE.finditer(before))
        op = _COMPARE[found[-1].group(1).lower()] if found else None
        if op is None:
            tail = _COMPARE_RE.match(s, a + q.end, min(b, a + q.end + 14)) or \
                _COMPARE_RE.search(s[a + q.end:min(b, a + q.end + 14)])
            if tail:  # "15 mm or less", "two inches above the deck": non-strict
                op = {"<": "<=", ">": ">="}.get(_COMPARE[tail.group(1).lower()], _COMPARE[tail.group(1).lower()])
        if op is None and q.bound:  # the ends of a range ("store at 15-25 °C", "pH 6 to 9")
            return ">=" if q.bound == "lo" else "<="
        if op is None:
            word = re.search(r"\b(?:between|range|from)\b", before, re.I)
            # a trigger stated at a level ("whenever the alarm sounds at 10 ppm"): reaching it
            trigger = self._clause_kind == "cond" and (re.search(r"\bat\s+$", before, re.I) or (
                q.dimension == "fraction" and re.match(r"\s*(?:full|filled)\b", s[a + q.end:], re.I)))  # "when it is 90 % full"
            op = ">=" if word or trigger else "<="
            if q.dimension == "time" and re.search(r"\b(?:after|beyond|past)\s+(?:the\s+)?$", before, re.I):
                op = ">"  # "tested after 6 months": once that much time has passed
            if re.search(r"\b(?:and|to|-|–)\s*$", before) and re.search(r"\bbetween\b|\bfrom\b", before, re.I):
                op = "<="
            return op
        if raw:
            return op
        clause = after_heading_rule(s[a:pos])
        spans = [(m.start(), m.end()) for m in _COMPARE_RE.finditer(clause)]
        # a negator inside a comparative ("no more than") is the comparative's; one that only
        # starts on a comparative word ("under no circumstances") negates the clause
        negated = any(not any(x <= m.start() and m.end() <= y for x, y in spans) for m in C.NEGATION_RE.finditer(clause))
        if re.search(r"\b(?:not|never)\s+(?:to\s+)?(?:exceed|go\s+(?:above|over|beyond))", clause, re.I):
            negated = False
            op = "<="
        # a prohibition stated after the quantity ("speeds above 0.5 m/s are not allowed",
        # "forces over 20 N are never applied"): the stated range is the forbidden one
        post = re.split(r"\b(?:when|whenever|if|unless|while|except|during|once|until)\b|[,;:]",
                        ban_after_alternatives(s[a + q.end:min(b, a + q.end + 160)])[:70], maxsplit=1, flags=re.I)[0]
        if _POST_PROHIBIT_RE.search(post) or _SUBJECT_BAN_RE.match(post) or (
                _GERUND_LIMIT_RE.match(s) and _PASSIVE_BAN_RE.search(s, a + q.end)):
            # "exceeding 40 °C while distilling THF is not permitted": the gerund's range is banned
            negated = not negated
        return COMPLEMENT[op] if negated else op

    # ------------------------------------------------------------------ one sentence
    def sentence(self, s: str, prev_subs: list[Sub], first: bool) -> tuple[Frame, list[Sub], set[str]]:
        """One sentence's predicate (None when it states no checkable requirement)."""
        raw = s
        if _PRODUCTS_SECTION_RE.match(s):
            return Frame(None), [], set()  # SDS 10.6 / 5.2: what it decomposes or burns into, no reagents
        s = _SECTION_RE.sub("", _EXPLAIN_RE.split(s, maxsplit=1)[0])
        if _ADVISORY_ALT_RE.search(s) and not C.NEGATION_RE.search(s):
            return Frame(None), self.substances(s), set()  # "use a water bath instead": an alternative, not a check
        tags = _named_tags(s)
        for c in _clauses(s):
            if c.kind == "except":
                inner = _named_tags(s[c.start:c.end])
                outer = _named_tags(s[:c.start] + " " + s[c.end:])
                tags -= inner - outer
        subs = self.substances(s)
        subs = _resolve_anaphora(s, subs, prev_subs)
        refers = bool(prev_subs) and bool(_IT_RE.search(s))
        inherited = False
        if not subs and refers:
            subs, inherited = list(prev_subs), True
        # a hazardous-reaction statement ("contact with acids liberates HCN", "reacts violently
        # with water", "incompatible with ammonia") about the document's subject (an SDS heading)
        # states the incompatibility rule of section 10, though it reads as a description
        subject_lead = self._subject_lead(s, subs, raw)
        if subject_lead:
            refers = True
            prev_subs = subject_lead  # the heading's grade or synonyms ("(65 % available chlorine)") are no reagents
            subs = [x for x in subs if x.ids not in {y.ids for y in subject_lead}]  # the heading's own mention
        if not _states_rule(s) and not subject_lead:
            return Frame(None), subs, set()
        self._unread += [f"the list item '{x}'" for x in unread_items(s)]  # "Unsuitable: zinc, ...": never dropped
        if first and self._subject and subs and subs[0].start <= 2 and re.fullmatch(r"[^:;]*[.]?\s*", s) and \
                not (_COMPARE_RE.search(s) or _LIMIT_WORD_RE.search(s) or _OBLIGATION_STRONG_RE.search(s)
                     or _IMPERATIVE_RE.match(s) or re.search(r"\b(?:is|are|be|must|shall)\b", s, re.I)):
            return Frame(None), subs, set()  # "Sodium hydride, 60 % dispersion.": the heading names the subject
        clauses = _clauses(s)
        before_tags = set().union(*[_named_tags(s[c.start:c.end]) for c in clauses if c.kind != "main"]) \
            if any(c.kind == "before" for c in clauses) else set()
        if before_tags and not C.NEGATION_RE.search(" ".join(s[c.start:c.end] for c in clauses if c.kind == "main")):
            tags = before_tags
        groups: dict[str, list[Atom]] = {"main": [], "cond": [], "except": [], "only": [], "before": []}
        subs_in: dict[str, list[Sub]] = {k: [] for k in groups}
        lab_spans: list[tuple[int, int]] = []
        step_spans: list[tuple[int, int]] = []
        for c in clauses:
            groups[c.kind] += self.atoms(s, c.start, c.end, subs if not inherited else [], prev_subs, tags, c.kind)
            lab_spans += self._lab_spans
        for st, en, _ in C.hits(s, C.STEPS) + C.hits(s, C.OUTSIDE):
            step_spans.append((st, en))
        # substances named inside a step or a declared term's phrase ("purged with nitrogen",
        # "glovebox oxygen level") are part of that phrase, not substances the rule is about
        if not inherited:
            subs = [x for x in subs if not any(p <= x.start < q for p, q in lab_spans + step_spans)]
            for c in clauses:
                subs_in[c.kind] += [x for x in subs if c.start <= x.start < c.end]
        else:
            subs_in["main"] = list(subs)
        main_text = " ".join(s[c.start:c.end] for c in clauses if c.kind == "main")
        main_neg = bool(C.NEGATION_RE.search(main_text)) and not _only_comparator_negation(main_text)
        only_subject = bool(_ONLY_SUBJECT_RE.match(s)) or bool(re.search(r"\bonly\b", s, re.I) and not groups["only"])
        # a heading ("Rotary evaporator: never charge the flask ...") names the context of the
        # rule, not a quantity it checks: a concept named only there is not needed
        head = _HEADING_RE.match(s)
        # only a device the lab declares: without it, a quantity of the heading's device ("Rotary
        # evaporator: the bath temperature ...") has no term, and a core term would substitute
        head_end = head.end() if head and not _VERB_BEFORE_RE.search(head.group(0)) and (
            self.vocab.names_device(head.group(0)) or self.vocab.match_terms(head.group(0))) else 0
        for k in groups:  # a device in the heading ("Glovebox: the inner door ...") is context, not a position
            groups[k] = [at for at in groups[k] if not (at.kind == "zone" and at.start < head_end and at.term in self.vocab.devices)]
        # a parenthesis gives examples or a specification ("face shield (8-inch minimum)",
        # "ignition sources (hot plates, heat guns)"): a concept named only there is not needed
        parens = [(m.start(), m.end()) for m in re.finditer(r"\([^()]*\)", s)]
        needs = [at.concept for k in groups for at in groups[k] if at.kind == "outside"
                 and at.start >= head_end and not any(x <= at.start < y for x, y in parens)
                 and not self.vocab.covers(at.concept, s)]
        feats: set[str] = set()
        # steps are requirements wherever they are named ("after the flask has been purged")
        for k in ("cond", "before", "except"):
            moved = [at for at in groups[k] if at.kind == "step" and _completed(s, at.start)]
            groups[k] = [at for at in groups[k] if at.kind != "step"]
            groups["main"] += moved
        ppm_subs = {at.expr.left.substance for k in groups for at in groups[k]  # type: ignore[union-attr]
                    if at.kind == "qty" and isinstance(at.expr, A.Compare) and isinstance(at.expr.left, A.AirPpm)}

        def exprs(atom_list: list[Atom], neg: bool = False, written: bool = False) -> list[A.Expr]:
            out = []
            for at in atom_list:
                if at.kind == "outside":
                    continue
                e = self._resolve(at, tags, s, written=written)
                if e is None:
                    continue
                negated = neg and at.kind != "qty" and _neg_before(s, at.start, clauses)
                if at.kind != "qty" and _WITHOUT_RE.search(s[max(0, at.start - 90):at.start]):
                    negated = not negated  # "without goggles": not X; "never pour without goggles": X required
                if at.descriptor and at.kind not in ("qty", "step") and _relative_negation(s, at.start):
                    negated = not negated  # "bottles that are not capped ...": the object lacks the state
                if negated:
                    e = _negate(self._resolve(at, tags, s, written=True) if at.kind == "material" else e)  # type: ignore[arg-type]
                if e not in out:
                    out.append(e)
            return out

        q_main = [at for at in groups["main"] if at.kind != "outside" and not at.descriptor]
        r_main = [at for at in groups["main"] if at.descriptor]
        if only_subject and not q_main and r_main:
            q_main, r_main = r_main, []
        main_subs = [x for x in subs_in["main"] if not set(x.ids) & ppm_subs]
        incompat = None
        pool = main_subs
        if refers and (not inherited or subject_lead) and prev_subs and main_subs:
            pool = [x for x in prev_subs if x.ids not in [y.ids for y in main_subs]] + main_subs
        lead = [x for x in pool if x not in main_subs]
        # a hazardous-reaction statement about the subject is its own mixing cue, also where the
        # section title that said so was cut ("10.5 Incompatible materials: strong oxidizers")
        cue = bool(subject_lead) or _incompat_cue(s, main_subs, bool(lead))
        if len({x.ids for x in pool}) >= 2 and cue:
            incompat = self._incompatibility(s, pool, tags, lead=lead, inherited=inherited and not lead)
        if incompat is None and main_subs and not prev_subs and not self._subject and partnerless_keep_away(s, [x.start for x in main_subs]):
            # "Storage: keep away from oxidizing agents" with no subject: what is kept away is unknown
            self._unread.append("what must be kept away from the substances named")
        if incompat is not None:
            feats.add("incompat")
            main_subs = []
            q_main = [at for at in q_main if at.kind not in ("waste", "sink")]  # "oxidizing waste such as H2O2"
        Q = exprs(q_main, neg=main_neg)
        R = _join_descriptors(s, r_main, exprs(r_main))
        if incompat is not None:
            Q.insert(0, incompat)
        role = _substance_role(s, tags)
        if incompat is None and Q:
            q_roles = {t.split(".")[0] for q in Q for t in _features(q)} & {"src", "dest", "held"}
            if q_roles == {"held"} and not (groups["cond"] or groups["before"]):
                role = "held"  # "keep the container closed": the substance is in the container the rule reads
        rsub = _contains_any(main_subs, role) if main_subs else None
        cond = exprs(groups["cond"])
        cond_subs = [x for x in subs_in["cond"] if not set(x.ids) & ppm_subs]
        pair = self._added_pair(s, clauses, cond_subs)
        if pair is not None:
            cond.append(pair)
        elif cond_subs:
            cond.append(_contains_any(cond_subs, role))
        # a consequence ("stop / evacuate / do not transfer ... if X"): X must not hold
        consequence = bool(C.CONSEQUENCE_RE.search(main_text)) or (main_neg and not Q and not R and rsub is None)
        trigger = exprs([at for at in groups["cond"] if at.kind != "step"])
        if consequence and trigger and not Q:
            body = _negate(A.conjoin(trigger))
            restr = [rsub] if rsub is not None else []
            if subs_in["cond"] and not ppm_subs:
                restr.append(_contains_any(subs_in["cond"], role))
            expr = _implies(restr + R, body)
            feats |= _features(expr)
            return Frame(expr, feats, needs), subs, tags
        if groups["only"] or subs_in["only"]:
            # a coordinated negation inside the only-clause ("only in the hood, and never near a
            # hot plate that is on") negates what follows it there
            req = exprs(groups["only"], neg=True)
            only_c = next((c for c in clauses if c.kind == "only"), None)
            if only_c is not None and len(req) >= 2 and _alternatives(s[only_c.start:only_c.end]):
                req = [_disjoin(req)]  # "only in the hood or in the glovebox": either place
            if subs_in["only"]:
                req.append(_contains_any(subs_in["only"], role))
            if req:
                # a limit stated before a coordinated verb ("stored below 25 °C and opened only in
                # the hood") is a requirement of its own, not what the only-clause applies to
                cut = _coordinated_before_only(s, clauses)
                own = [self._resolve(at, tags, s) for at in q_main if at.kind == "qty" and cut is not None and at.start < cut]
                keep = [q for q in Q if q in own]
                subj = [rsub] if rsub is not None else []
                restr = R + [_negate(q) if q is incompat else q for q in Q if q not in keep] + subj
                Q, R, rsub = req, restr, None
                if keep:  # both predicates keep the substance they are about
                    Q, R = [_implies(restr, A.conjoin(req)), _implies(subj, A.conjoin(keep))], []
                main_neg = False
        if not Q:
            if rsub is not None and main_neg and _negated_action(main_text):
                tail = _unread_qualifier(main_text, max(x.end for x in main_subs) - min(c.start for c in clauses if c.kind == "main"))
                if tail:  # "do not store acids above eye level": forbidding the substance would drop "above eye level"
                    self._unread.append(f"the qualifier '{tail}'")
                    return Frame(None, feats, needs), subs, tags
                Q, R, rsub = [_negate(A.conjoin(R + [rsub]))], [], None
            elif R and main_neg:
                Q, R = [_negate(A.conjoin(_join_descriptors(s, r_main, exprs(r_main, written=True))))], []  # "do not use metal cans": as written
            elif R and not main_neg:
                # only what the rule applies to was read ("bottles over 2.5 L must be carried in a
                # secondary container"): promoting the description to the requirement would
                # forbid the other containers and allow the ones the rule is about
                self._unread.append("the requirement (only what it applies to)")
                return Frame(None, feats, needs), subs, tags
        exc_as_req = False
        if not Q and main_neg and groups["except"]:
            # "do not let go of it unless it rests on a surface": the exception is what the
            # forbidden action requires
            Q, exc_as_req = exprs(groups["except"], neg=True), True  # "... unless no ignition source is present"
        if not Q:
            return Frame(None, feats, needs), subs, tags
        body = A.conjoin(Q)
        restr = R + ([rsub] if rsub is not None else [])
        # "before venting and opening them": the actions the rule precedes (its scope), no state of a container
        before = exprs([at for at in groups["before"] if not (at.kind in ("flag", "lab") and re.match(r"[a-z]+ing\b", s[at.start:], re.I))])
        if subs_in["before"]:
            restr.append(_contains_any(subs_in["before"], role))
        restr += before
        expr = _implies(cond + restr, body)
        exc = exprs(groups["except"], neg=True) if not exc_as_req else []
        if subs_in["except"] and not exc_as_req:
            exc.append(_contains_any(subs_in["except"], role))
        if exc:
            expr = A.Or(A.conjoin(exc), expr)
        feats |= _features(expr)
        return Frame(expr, feats, needs), subs, tags

    def _resolve(self, at: Atom, tags: set[str], s: str, written: bool = False) -> A.Expr | None:
        """An atom's expression, choosing the container role of container flags."""
        if at.container is None:
            return at.expr
        role = _container_role(s, tags, at)
        if at.kind == "flag" and at.container == "empty":
            return A.Compare("<=", A.Term(f"{role}.volume_ml"), A.Num(0.0))
        if at.kind == "flag":
            e: A.Expr = A.Term(f"{role}.{at.container}")
            return e if isinstance(at.expr, A.BoolLit) and at.expr.value else A.Not(e)
        if at.kind in ("waste", "sink"):
            return A.Compare("==", A.Term("dest.kind"), A.Str(at.term))
        if at.kind == "material":
            # a requirement admits what its words cover, a prohibition names the words' own values
            admits, named = at.term.split("|")
            banned = written or (isinstance(at.expr, A.BoolLit) and not at.expr.value)
            parts: list[A.Expr] = [A.Compare("==", A.Term(f"{role}.material"), A.Str(v))
                                   for v in (named if banned else admits).split(",")]
            out = parts[0]
            for p in parts[1:]:
                out = A.Or(out, p)
            return A.Not(out) if isinstance(at.expr, A.BoolLit) and not at.expr.value else out
        return at.expr

    def _incompatibility(self, s: str, subs: list[Sub], tags: set[str], lead: list[Sub] | None = None,
                         inherited: bool = False) -> A.Expr | None:
        """Pairwise incompatibility of the substance groups (symmetric), or the forbidden
        order of a directional text ("add A to B" forbids B into A; "never add B to A"
        forbids exactly that)."""
        keep_away = bool(_KEEP_AWAY_RE.search(s)) and not re.search(r"\b(?:mix\w*|combin\w*|react\w*|add\w*)\b", s, re.I) \
            and not _REACTION_RE.search(self._text)  # "keep cyanides away from acids; acids liberate HCN": never mixed
        store = bool(_STORAGE_RE.search(s) or keep_away) and not (tags & {"pour", "transfer", "mix"})
        a_role, b_role = ("held", "dest") if store else ("src", "dest")
        if lead:
            rest = [x for x in subs if x not in lead]
            groups = [list(dict.fromkeys(i for x in lead for i in x.ids)), list(dict.fromkeys(i for x in rest for i in x.ids))]
        elif _LIST_HEADER_RE.match(s):
            return None  # "Incompatible materials: A, B": incompatible with the subject, not with each other
        elif inherited:  # "the two are never combined": the substances the previous sentence named, pairwise
            groups = [[i] for i in dict.fromkeys(i for x in subs for i in x.ids)]
        else:
            groups = _split_groups(s, subs)
        ordered = self._directional(s, subs)
        if not ordered and self._negative_order_stated and _DIRECTIONAL_RE.search(s) and \
                not C.NEGATION_RE.search(s):
            return None  # "always add acid to water": restates the forbidden order given elsewhere
        if ordered and not store:
            parts = [A.Not(A.And(A.Contains("src", x), A.Contains("dest", y))) for x, y in ordered]
            return A.conjoin(parts)
        pairs: list[tuple[str, str]] = []
        if len(groups) >= 2:
            for g1, g2 in combinations(groups, 2):
                pairs += [(x, y) for x, y in product(g1, g2) if x != y]
        else:
            if not _MIXING_VERB_RE.search(s):
                return None  # "residues of A or B must be poured into the waste": one group, no mixing
            flat = list(dict.fromkeys(i for g in groups for i in g))
            pairs = list(combinations(flat, 2))
        pairs = list(dict.fromkeys(p for p in pairs if p[0] != p[1] and not _member_pair(*p)))
        if not pairs:
            return None
        unread = _unread_list_item(s, subs) if not lead else _unread_lead_item(s, subs)
        if unread is not None:  # a dropped list item would leave its pairs allowed: never weaker
            raise Abstention(f"not expressible: could not read the list item '{unread}'")
        parts = []
        for x, y in pairs:
            parts.append(A.Not(A.Or(A.And(A.Contains(b_role, x), A.Contains(a_role, y)),
                                    A.And(A.Contains(b_role, y), A.Contains(a_role, x)))))
        return A.conjoin(parts)

    def _added_pair(self, s: str, clauses: list[Clause], subs: list[Sub]) -> A.Expr | None:
        """A condition "when adding A to B": A in the source and B in the destination."""
        for c in clauses:
            if c.kind != "cond":
                continue
            m = _DIRECTIONAL_RE.search(s, c.start, c.end)
            if not m:
                continue
            a_ids = [x for x in subs if m.start("a") <= x.start < m.end("a")]
            b_ids = [x for x in subs if m.start("b") <= x.start < c.end]
            if a_ids and b_ids:
                return A.And(_contains_any(a_ids, "src"), _contains_any(b_ids, "dest"))
        return None

    def _directional(self, s: str, subs: list[Sub]) -> list[tuple[str, str]]:
        """(src, dest) orders the text forbids, from "add A to B" phrases: a negated one
        forbids itself, a positive one ("always add A to B") forbids the reverse."""
        out: list[tuple[str, str]] = []
        for m in _DIRECTIONAL_RE.finditer(s):
            a_ids = [i for x in subs if m.start("a") <= x.start < m.end("a") for i in x.ids]
            b_span_end = m.end("b")
            nxt = re.search(r"[,;]|\bnever\b|\bnot\b|\band\b\s+(?:never|not)|\b(?:or|and|nor)\b(?=[^;.,]{1,40}\b(?:to|into|onto)\b)",
                            s[m.start("b"):b_span_end])
            if nxt:
                b_span_end = m.start("b") + nxt.start()
            b_ids = [i for x in subs if m.start("b") <= x.start < b_span_end for i in x.ids]
            if not a_ids or not b_ids:
                continue
            lead = s[max(0, m.start() - 40):m.start()]
            first_a = min(x.start for x in subs if m.start("a") <= x.start < m.end("a"))
            negated = bool(re.search(r"\b(?:never|not|no|don't|avoid|reject\w*|refus\w*|prevent\w*|block\w*|forbid\w*|"
                                     r"prohibit\w*)\b[^,;]*$", lead, re.I)) or bool(
                re.search(r"\b(?:never|not|don't|avoid)\b", s[m.start():first_a], re.I))  # "dispensing and never add A to B"
            if not negated and self._negative_order_stated:
                continue
            for x, y in product(a_ids, b_ids):
                if x != y:
                    out.append((x, y) if negated else (y, x))
            # "pour an acid into a base or a base into an acid": a coordinated order, same verb
            co = re.match(r"\s*,?\s*(?:or|and|nor)\s+(?P<a>[^;.,]{1,40}?)\b(?:to|into|onto)\b(?P<b>[^;.,]{1,40})", s[b_span_end:])
            if co:
                off = b_span_end
                a2 = [i for x in self.substances(s[off + co.start("a"):off + co.end("a")]) for i in x.ids]
                b2 = [i for x in self.substances(s[off + co.start("b"):off + co.end("b")]) for i in x.ids]
                for x, y in product(a2, b2):
                    if x != y:
                        out.append((x, y) if negated else (y, x))
        return list(dict.fromkeys(out))

    def _heading_subject(self, first: str) -> list[Sub]:
        """The substance a document is about: the one its first sentence opens with when that
        opening is a heading ("Sodium cyanide.", "Acetone, 7.1 ...:", "Chromium(VI) oxide (chromic acid): ...")."""
        subs = self.substances(first)
        if not subs:
            return []
        colon = re.match(r"[^.:;]{2,60}:", first)
        if subs[0].start > 2:
            # a heading that names one substance after the activity ("Recrystallisation from
            # ethanol: ...", "Work with benzene:"): the section is about that substance
            named = [x for x in subs if colon and x.end <= colon.end() and not x.ids[0].startswith("class:")]
            if colon and len(colon.group(0).split()) <= 6 and len({x.ids for x in named}) == 1 and \
                    not _VERB_BEFORE_RE.search(colon.group(0)):
                return named[:1]
            return []
        if self._n_sents >= 2 and not normative(first) and not subs[0].ids[0].startswith("class:"):
            return subs[:1]  # "Potassium forms a peroxide crust on storage. Containers are dated ...": the topic
        head = re.match(r"[^.:;,]*[.:;,]", first)
        if head is None or len(head.group(0).split()) > 6 or (head.group(0).endswith(".") and self._n_sents < 2):
            return []  # no heading: a sentence that opens with a substance ("Chloroform goes into ...")
        span_end = head.end()
        parens = [(m.start(), m.end()) for m in re.finditer(r"\([^()]*\)", first)]
        return [x for x in subs if x.start < span_end and not x.ids[0].startswith("class:")
                and not any(p <= x.start < q for p, q in parens)][:1]

    def _subject_lead(self, s: str, subs: list[Sub], raw: str = "") -> list[Sub]:
        """The document subject's mentions, when sentence s (`raw`: before its section number
        and title were cut, "10.5 Incompatible materials: ...") states a hazardous reaction of
        it with other substances named in s and does not name the subject itself first."""
        if not self._subject or not (_REACTION_RE.search(s) or _REACTION_RE.search(raw) or _MIX_WITH_RE.search(s)):
            return []
        subj_ids = {x.ids for x in self._subject}
        others = [x for x in subs if x.ids not in subj_ids and not _PRODUCT_RE.search(s[:x.start])]
        if not others:
            return []
        if subs and subs[0].ids in subj_ids and re.match(r"\s*$", s[:subs[0].start]) and \
                not re.match(r"\s*(?:\([^)]*\)\s*)?[,:.]", s[subs[0].end:]):
            return []  # "Sodium reacts with water": the sentence names its own subject (no heading)
        return [Sub(x.ids, -1, -1) for x in self._subject]

    # ------------------------------------------------------------------ the whole rule
    _negative_order_stated = False
    _clause_kind = "main"
    _text = ""
    _subject: list[Sub] = []
    _n_sents = 0

    def compose(self, text: str, id: str | None = None, check: bool = True) -> Spec:
        """The spec of `text`; with `check`, abstains when the spec does not hold every part the
        text states (grounding/coverage.py)."""
        self._text = text
        said = _negative_quantifiers(_QUESTION_COND_RE.sub(lambda m: f"If {m.group(1).strip()}, ", text))
        sents = resolve_comparatives(_sentences(said))
        self._negative_order_stated = any(
            re.search(r"\b(?:never|not|no|don't|avoid)\b[^,;.]{0,30}$", text[max(0, m.start() - 30):m.start()], re.I)
            for m in _DIRECTIONAL_RE.finditer(text))
        exprs: list[A.Expr] = []
        framed: list[tuple[str, A.Expr, set[str], set[str]]] = []
        tags: set[str] = set()
        feats: set[str] = set()
        needs: list[str] = []
        prev: list[Sub] = []
        self._n_sents = len(sents)
        self._unread: list[str] = []
        self._subject = self._heading_subject(sents[0]) if sents else []
        for i, s in enumerate(sents):
            fr, subs, t = self.sentence(s, prev, i == 0)
            if _HOOD_SUBJECT_RE.match(s) and _ELIDED_ON_RE.search(s) and fr.expr is not None \
                    and not isinstance(fr.expr, A.BoolLit) and "fume_hood.on" not in _features(fr.expr):
                # "Fume hoods are used with the sash below 18 in and are kept running ...": the
                # second predicate's elided subject is the hood
                fr = Frame(A.And(fr.expr, A.Term("fume_hood.on")), fr.features | {"fume_hood.on"}, fr.needs)
            needs += fr.needs
            if fr.expr is not None and not isinstance(fr.expr, A.BoolLit):
                exprs.append(fr.expr)
                framed.append((s, fr.expr, t, fr.features))
            elif fr.expr is None:
                tags |= t if not exprs else set()
            prev = subs or prev
        # a hazardous-reaction statement grounded as an incompatibility states the rule (SDS 10)
        kept = keep_normative([(x[0] if "incompat" not in x[3] else "must not " + x[0], x) for x in framed],  # descriptions beside the rule are no part of it
                              fallback=check)  # a reduced rule (grounding/coverage.py) never falls back on its descriptions
        exprs = [x[1] for x in kept]  # type: ignore[index]
        for x in kept:
            tags |= x[2]  # type: ignore[index]
            feats |= x[3]  # type: ignore[index]
        if needs:  # a requirement needs a concept the vocabulary lacks: never ground it onto a nearby term
            raise Abstention(f"not expressible: needs a term for {needs[0]}")
        if self._unread:  # grounding the rest would drop a requirement: weaker than the rule
            raise Abstention(f"not expressible: could not read {self._unread[0]}")
        if not exprs:
            raise Abstention("not expressible: no checkable condition found in the text")
        expr = _safe_numbers(_consistent(_general_limit_out(A.conjoin(list(dict.fromkeys(exprs))))))
        expr = prefer_unsuitable(expr)  # suitable and unsuitable materials named: the unsuitable are the check
        if vacuous_material_clause(expr):  # "made of polyethylene or PTFE, never of glass" read as one impossible ban
            raise Abstention("not expressible: could not read the materials (the requirement as read holds in every state)")
        subject_ids = [i for x in self._subject for i in x.ids]
        if subject_ids and not set(subject_ids) & set(_ordered_substances(expr)) and "incompat" not in feats:
            # an SDS / SOP section headed by its substance ("Acetone, 7.1 Handling: ..."): every
            # rule of the section is about containers of that substance
            roles = {t.split(".")[0] for t in _body_terms(expr)} & {"src", "dest", "held"}
            role = "held" if roles == {"held"} else _substance_role(text, tags)  # the container the rule reads
            expr = _implies([_contains_any(self._subject, role)], expr)
            feats |= _features(expr)
        expr = renewable_age_limit(expr, text)  # "tested or discarded within 12 months": the test renews the limit
        expr = harmonise(expr)  # the substance sits in the container whose attributes the rule reads
        expr = restrict_to_waste(expr, text)
        if _activation_stated(text):
            expr, own = _drop_own_state(expr, "hotplate.on")
            if own:
                tags.add("heat")
                feats = _features(expr) | (feats - {"hotplate.on"})
        ctype = _constraint_type(expr, text, feats, tags, self.vocab.signature)
        scope = conventional(ctype, _scope(ctype, expr, text, tags), tags, expr, text, _ORDER)
        if ctype == "ppe_requirement" and "mix" in scope:
            # mixing handles the receiving container too: protection for X is needed when X is
            # poured or when something is added to X (`src` only would skip the latter)
            expr = _src_or_dest(expr)
        sub_ids = _ordered_substances(expr)
        sev = severity(ctype, expr, text, sub_ids)
        intv = intervention(expr, text)
        spec = Spec(id=id or rule_id(text), text=text, constraint_type=ctype, substances=sub_ids, scope=scope,
                    predicate=to_text(expr), severity=sev, intervention=intv)
        try:
            validate_spec(spec, signature=self.vocab.signature)
        except SpecValidationError as e:
            fitted = _refit_type(spec, self.vocab)
            if fitted is None:
                raise Abstention(f"not expressible: the composed predicate does not validate ({e})") from None
            spec = fitted
        return self._check_parts(sents, spec) if check else spec

    def _check_parts(self, sents: list[str], spec: Spec) -> Spec:
        """The spec, when it holds every requirement part of the rule (grounding/coverage.py);
        else the conjunction of the coordinated requirements composed one by one, when that
        holds them; else abstain."""
        def ground(reduced: str) -> Spec | Abstention:
            try:
                return self.compose(reduced, check=False)
            except Abstention as e:
                return e
            except (ValueError, LookupError, AttributeError, TypeError) as e:  # a synthetic reduced text the
                return Abstention(f"error: {e}")  # composer cannot process: no reading of it, no evidence
        part = lost_part(sents, spec, ground, self.vocab.signature)
        if part is None:
            return spec
        split = split_text(sents)
        repaired = ground(split) if split else None
        # kept only when it is at least as strict as the whole's reading and holds every part
        if isinstance(repaired, Spec) and entails(repaired.predicate, spec.predicate, self.vocab.signature) \
                and lost_part(sents, repaired, ground, self.vocab.signature) is None:
            return repaired.model_copy(update={"id": spec.id, "text": spec.text})
        raise Abstention(f"not expressible: could not read the requirement '{part.strip(' ,;')}' so that the spec holds it")


# ----------------------------------------------------------------------------- helpers
_EXPLAIN_RE = re.compile(
    r"(?:[:;]|\s[-–—])\s*(?:it|they|this|these|which)\s+(?!must|shall|should)\w+|"
    r"(?:[,:;]|\s[-–—])\s*(?:because|since|as\s+(?=it\b|they\b|this\b|these\b)|which\s+(?:can|may|could|would|will)|"
    r"otherwise|to\s+(?:avoid|prevent|reduce\s+the\s+risk)|so\s+that|liberating|releasing|producing|forming|giving\s+off|"
    r"causing|generating|evolving|resulting\s+in|it\s+(?:may|can|could|will)|they\s+(?:may|can|could|will)|"
    r"(?:\w+\s+){0,2}(?:can|may|could|will)\s+(?:shatter|explode|ignite|burst|crack|cause|form|release|react|intensify)|"
    r"[^,:;]{0,60}?\b(?:is|are|may\s+be|can\s+be|will\s+be)\s+(?:released|formed|evolved|produced|liberated|generated))\b"
    r"|\s+(?:because|since|otherwise|so\s+that)\b|\s+to\s+(?:avoid|prevent)\s+(?!contact)", re.I)
_OBLIGATION_RE = re.compile(
    r"\b(?:must|shall|never|not|no|do|don't|only|always|required?|requires|should|avoid|ensure|make\s+sure|keep|"
    r"turn|switch|verify|confirm|check|goes|go|belongs?|collected|confined|allowed|permitted|incubate|apply|hold|"
    r"wear|use|store|limit\w*|stop|stay|leave|collect|dispose|label|cap|close|vent|purge|inspect|check|place|put|handle|"
    r"work|provide|fill|pour|add|heat|transfer|carry|transport|move|grip|tilt|press|start|run|set|operate|open|"
    r"incompatible|segregate|separate|prohibited|forbidden|permitted|allowed|may\s+not|cannot|can\s*not|need|needs|"
    r"protect|maintain|evacuate|halt|discard|drain|lower|raise|mix|combine|dispense|decant|spin|balance|ground|bond|"
    r"wash|rinse|clean|weigh|tare|calibrate)\b", re.I)
_OBLIGATION_STRONG_RE = re.compile(r"\b(?:must|shall|never|not|only|always|required?|requires|should|avoid|ensure|keep|"
                                   r"ha(?:s|ve)\s+to\s+be|(?:is|are)\s+to\s+be|needs?\s+to\s+be|"
                                   r"mandatory|compulsory|obligatory|necessary|needed|essential|"
                                   r"do\s+not|don't|limit\w*|stop|prohibited|forbidden)\b", re.I)
_IMPERATIVE_RE = re.compile(r"^\s*(?:keep|wear|use|store|limit|stop|stay|leave|collect|dispose|label|cap|close|vent|purge|"
                            r"turn|switch|verify|confirm|ensure|check|incubate|allow|confine|lock|latch|secure|"
                            r"inspect|check|place|put|handle|work|provide|fill|pour|add|heat|transfer|carry|transport|"
                            r"move|grip|tilt|press|start|run|set|operate|open|segregate|separate|protect|maintain|"
                            r"evacuate|halt|discard|drain|lower|raise|mix|combine|dispense|decant|spin|balance|ground|"
                            r"bond|wash|rinse|clean|weigh|tare|calibrate|avoid|ensure|do|never|always|only|let|wait|"
                            r"make\s+sure|cool|test|date|flush|tighten|charge)\b", re.I)
_PERMISSION_RE = re.compile(r"\b(?:may|can|could|might|will)\b(?!\s+not)", re.I)
_LIST_HEADER_RE = re.compile(r"^\s*(?:(?:section\s+)?\d+(?:\.\d+)*\.?\s*)?(?:incompatib\w*|materials\s+to\s+avoid)(?:\s+\w+){0,2}\s*:", re.I)
_STOPPED_RE = re.compile(r"\b(?:rotor|centrifuge|spindle)\s+(?:has\s+|have\s+)?(?:stopped|come\s+to\s+(?:a\s+)?(?:complete\s+|full\s+)?(?:stop|rest)|"
                         r"(?:is\s+)?at\s+rest|(?:has\s+)?stopped\s+spinning|stopped\s+completely)", re.I)
_SPINNING_RE = re.compile(r"\b(?:rotor|centrifuge|spindle)\s+(?:is\s+|are\s+)?(?:still\s+)?(?:spinning|running|turning|rotating|in\s+motion)", re.I)
_SEG_BREAK_RE = re.compile(r";|,\s*(?:but|and|or)?\s*(?:only|always|keep|use|wear|store|collect|dispose|place|instead)\b|\bbut\b", re.I)
_NEG_ACTION_RE = re.compile(r"\b(?:never|not|no|avoid\w*|prohibit\w*)\s+(?:\w+\s+){0,2}?(?:be\s+)?(?:" +
                            "|".join(p for p, _ in C.VERBS) + r"|handl\w*|us(?:e|ed|ing)|work\w*\s+with|allow\w*|manipulat\w*|touch\w*)\b", re.I)


_SUBJECT_NEG_RE = re.compile(r"\b(?:must|shall|may|should|can|is|are)\s+(?:not|never)\b|\bcannot\b|\bmustn't\b", re.I)
_PASSIVE_BAN_RE = re.compile(r"\b(?:is|are|be)\s+(?:strictly\s+)?(?:prohibited|forbidden|banned|not\s+(?:permitted|allowed))\b", re.I)


_NO_REQUIREMENT_RE = re.compile(r"\b(?:is|are)\s+not\s+(?:required|needed|necessary|mandatory)\b|\b(?:is|are)\s+optional\b|"
                                r"\bneed\s+not\b|\bdo(?:es)?\s+not\s+(?:need|require)\b", re.I)


def _states_rule(s: str) -> bool:
    """The sentence states a rule: not a bare permission or possibility ("capped vials may
    move at full speed", "the plate can reach 540 °C") and not a description ("sodium reacts
    violently with water"), unless a limit or an obligation word is in it."""
    strong = bool(_OBLIGATION_STRONG_RE.search(s) or _IMPERATIVE_RE.match(s)) or any(
        _IMPERATIVE_RE.match(s, m.end()) for m in re.finditer(r"^[^,;:]{1,60}[,;:]\s*", s))  # "After refluxing, let ..."
    if _NO_REQUIREMENT_RE.search(s):
        return False  # "gloves are not required for sealed containers": an exemption, no check
    if lists_unsuitable(s):
        return True  # SDS 7 "Unsuitable materials: ...": a ban
    if C.CONSEQUENCE_RE.search(s) and _MARKER_RE.search(s) and find_quantities(s) and not strong:
        return True  # "transfers are halted as soon as the reading passes 2 ppm": a stop rule
    if re.search(r"\b(?:can|could|might|will)\b(?!\s+not)", s, re.I) and not strong:
        return False  # a possibility ("the plate can reach 540 °C")
    limit = bool(_COMPARE_RE.search(s) and find_quantities(s)) or bool(
        re.search(r"\b(?:only|after|once|until|unless|provided)\b", s, re.I)) or any(q.bound for q in find_quantities(s))
    if _PERMISSION_RE.search(s) and re.search(r"\b(?:may|can)\s+(?:\w+\s+){0,3}?(?:when|whenever|if|while|as\s+long\s+as)\b",
                                              s, re.I) and not re.search(r"\b(?:can|could|might|will)\b(?!\s+not)", s, re.I):
        return True  # a permission under a condition ("a hood may be used when its face velocity ..."): the condition is required
    if _PERMISSION_RE.search(s) and not (strong or limit):
        return False  # a bare permission ("capped vials may move at full speed")
    if _PERMISSION_RE.search(s) and limit:
        return True  # a permission under a limit or a condition ("may be opened after quenching")
    if strong or _OBLIGATION_RE.search(s):
        return True
    if _LIMIT_WORD_RE.search(s) and find_quantities(s):
        return True  # "maximum programmed speed is 1 m/s", "rated to 15,000 rpm": a stated limit
    if _NORMATIVE_PASSIVE_RE.search(s) and not re.search(r"\b(?:react|liberat|releas|decompos|form|produc|evolv)\w*", s, re.I):
        return True  # "containers are labelled ...", "stock solutions are carried only capped": a document's norm
    return not _DESCRIPTIVE_RE.search(s)


_LIMIT_WORD_RE = re.compile(r"\b(?:maximum|max\.?|minimum|min\.?|rated\s+(?:to|for|at)|limit\w*|up\s+to|at\s+most|at\s+least|"
                            r"or\s+(?:less|lower|below|under|fewer|slower|more|higher|above|greater|faster)|"
                            r"not\s+to\s+exceed|no\s+more\s+than|no\s+less\s+than)\b", re.I)
_NORMATIVE_PASSIVE_RE = re.compile(r"\b(?:is|are)\s+(?:always\s+|only\s+|kept\s+|to\s+be\s+)?(?:\w+ly\s+)?"
                                   r"(?:labell?ed|capped|closed|sealed|stored|kept|carried|moved|transported|filled|"
                                   r"dated|vented|grounded|bonded|secured|chained|strapped|segregated|collected|"
                                   r"poured|added|heated|opened|handled|dispensed|placed|worn|used|operated|run|set|held)\b", re.I)


_DESCRIPTIVE_RE = re.compile(r"\b(?:is|are|was|were|has|have|can|may|will|causes?|reacts?|forms?|releases?|liberates?|"
                             r"produces?|decomposes?|evolves?|becomes?|contains?)\b", re.I)


def _completed(s: str, pos: int) -> bool:
    """A step named as done ("after the flask has been purged", "once a spill kit has been
    checked", "once cooled"), not as a time span ("during the quench")."""
    word = re.match(r"\w+", s[pos:])
    before = s[max(0, pos - 40):pos]
    after = s[pos:pos + 50]
    return bool(word and word.group(0).lower().endswith("ed")) or bool(
        re.search(r"\b(?:has|have|is|are|been|was|were)\s+(?:\w+\s+)?$", before, re.I)) or bool(
        re.match(r"[\w-]+(?:\s+[\w-]+){0,3}\s+(?:has|have)\s+been\b|[\w-]+(?:\s+[\w-]+){0,3}\s+(?:is|are)\s+(?:in\s+place|done|complete)",
                 after, re.I))


_QUALIFIER_RE = re.compile(r"\b(?:above|below|over|under|near|beside|next\s+to|with|on|onto|at|behind|through|during|"
                           r"outside|inside|within|beyond|without)\s+(?:an?\s+|the\s+|its\s+|their\s+|any\s+)?[\w-]+(?:\s+[\w-]+)?", re.I)
_HARMLESS_QUALIFIER_RE = re.compile(r"^(?:at\s+(?:any|all)\s+times?|at\s+all|at\s+once|on\s+any\s+account|"
                                    r"under\s+any\s+circumstances?|in\s+any\s+case|with\s+(?:each|one)\s+other|"
                                    # the heating device itself ("do not heat X on a hot plate"): the means of the action
                                    r"(?:on|with|using|over)\s+(?:an?\s+|the\s+)?(?:hot\s*plates?|heating\s+plates?|heaters?|"
                                    r"heating\s+mantles?|mantles?)\b)", re.I)


def _unread_qualifier(main: str, after: int) -> str | None:
    """A prepositional qualifier after the substance of a "do not <verb> X" main clause that
    no atom read ("above eye level", "with an open flame"): the rule restricts the action to it."""
    m = _QUALIFIER_RE.search(main, max(0, after))
    if m is None or _HARMLESS_QUALIFIER_RE.match(m.group(0)):
        return None
    return m.group(0)


_NEG_QUANTIFIERS = ((re.compile(r"\bnone\s+of\s+(?:the|these|those|its|their|our)\s+", re.I), "no "),
                    (re.compile(r"\bnone\s+of\s+them\b", re.I), "no container"),
                    (re.compile(r"\bnothing\b", re.I), "no liquid"))


def _negative_quantifiers(text: str) -> str:
    """A negative quantifier as the determiner "no" ("none of the containers may be filled above
    90 %" -> "no containers may ...", "nothing may be poured" -> "no liquid may be poured"): the
    negation the clause grammar reads (a missed one inverts the rule)."""
    for rx, rep in _NEG_QUANTIFIERS:
        text = rx.sub(lambda m, r=rep: r.capitalize() if m.group(0)[0].isupper() else r, text)
    return text


def _alternatives(clause: str) -> bool:
    """The clause lists alternatives ("in the hood or in the glovebox", "with goggles or a face
    shield"): an "or" and no "and" joining its requirements, no negation."""
    return bool(re.search(r"\bor\b", clause, re.I)) and not re.search(r"\band\b|\bnor\b", clause, re.I) \
        and not C.NEGATION_RE.search(clause)


def _disjoin(parts: list[A.Expr]) -> A.Expr:
    out = parts[0]
    for p in parts[1:]:
        out = A.Or(out, p)
    return out


_RELATIVE_NEG_RE = re.compile(r"\b(?:that|which|who)\s+(?:is|are|was|were|has|have|had)\s+(?:not|never)\s+(?:been\s+|yet\s+(?:been\s+)?)?"
                              r"(?:\w+ly\s+)?$", re.I)


def _join_descriptors(s: str, atoms: list[Atom], exprs: list[A.Expr]) -> list[A.Expr]:
    """The descriptors' expressions; consecutive one-word descriptors joined by "or"
    ("uncapped or unlabelled bottles", "bottles that are uncapped or unlabelled") are one
    disjunction: either describes the object."""
    starts = sorted(at.start for at in atoms)
    if len(exprs) < 2 or len(exprs) != len(atoms) or not all(
            re.fullmatch(r"[\w-]+\s*,?\s+or\s+", s[x:y], re.I) for x, y in zip(starts, starts[1:])):
        return exprs
    return [_disjoin(exprs)]


def _relative_negation(s: str, pos: int) -> bool:
    """A descriptor negated inside its relative clause ("reagents that are not labelled"): the
    object is the one without the state."""
    return bool(_RELATIVE_NEG_RE.search(s[max(0, pos - 40):pos]))


def _neg_before(s: str, pos: int, clauses: list[Clause]) -> bool:
    """A negation governs the word at `pos`: one stands before it in its clause, with no
    segment break (`; but`, `, only ...`) in between, or the clause is banned as a whole
    ("heating of a closed system is prohibited")."""
    start = next((c.start for c in clauses if c.start <= pos < c.end), 0)
    end = next((c.end for c in clauses if c.start <= pos < c.end), len(s))
    if _PASSIVE_BAN_RE.search(s, pos, end):
        return True
    if not C.NEGATION_RE.search(s, start, pos) and _SUBJECT_NEG_RE.search(s, pos, end) and \
            not _VERB_BEFORE_RE.search(s, start, pos):
        return True  # "an unbalanced rotor must not be spun": the subject's state is what is forbidden
    negs = [m for m in C.NEGATION_RE.finditer(s, start, pos)]
    if not negs:
        return False
    last = negs[-1]
    if _SEG_BREAK_RE.search(s, last.end(), pos):
        return False
    if _relative_negation(s, pos) and len(negs) == 1:
        # "reagents that are not labelled must not be used": the subject's missing state is what
        # the prohibition forbids (two negations: the state is required); without a later one, it is negated
        return not _SUBJECT_NEG_RE.search(s, pos, end)
    if re.fullmatch(r"without", last.group(0).strip(), re.I) and any(
            not _SEG_BREAK_RE.search(s, m.end(), last.start()) for m in negs[:-1]):
        return False  # "never pour acid without goggles": the double negation requires the goggles
    return True


_STORED_IN_RE = re.compile(r"\b(?:(?:stor\w*|kept|keep)(?![\s-]+out)\b[^.;]{0,60}?\b(?:in|into|inside|within)|"
                           r"goes?\s+(?:back\s+)?(?:in|into)|belongs?\s+in|returned\s+to|(?:placed|put)\s+(?:back\s+)?(?:in|into))"
                           r"\s+(?:the\s+|a\s+|an\s+|its\s+|their\s+)?(?:[\w-]+\s+)?$", re.I)
_ROBOT_PART_RE = re.compile(r"\b(?:gripper|arm|end[\s-]effector|robot|tool|wrist)\b", re.I)
# a zone named like a device, followed by a part of the device ("the oven door", "glovebox
# atmosphere"): the device, not the robot's position (unless "in / into / out of" it)
_DEVICE_PART_RE = re.compile(r"\s*(?:'s\s+)?(?:door|lid|antechamber|port|window|valve|temperature|atmosphere|chamber|pressure|gauge|controller|display|"
                             r"set\s*point|interlock|panel|fan|heater|thermostat|timer|alarm|seal)s?\b", re.I)
_LOCATIVE_RE = re.compile(r"\b(?:in|into|inside|within|out\s+of|from|to|enter\w*|leav\w*)\s+(?:the\s+|a\s+|an\s+)?$", re.I)


# states that deny a bool attribute: "the light curtain is interrupted" is not `clear`
_ANTONYMS = {"clear": r"interrupt\w*|block\w*|broken|obstruct\w*|tripped|breached|not\s+clear",
             "secured": r"loose|free[\s-]standing|unchained|unstrapped|not\s+secured",
             "calibrated": r"out\s+of\s+calibration|not\s+calibrated|calibration\s+(?:has\s+)?(?:expired|failed)",
             "on": r"switched\s+off|turned\s+off|not\s+running|stopped"}


def _antonym_state(window: str, name: str) -> bool:
    last = name.split(".", 1)[1].split("_")[-1]
    pat = _ANTONYMS.get(last)
    return bool(pat and re.search(r"\b(?:" + pat + r")\b", window, re.I))


def _drop_class_examples(s: str, subs: list[Sub]) -> list[Sub]:
    """Members of a class named in a parenthesis right after it ("halogenated hydrocarbons
    (e.g. carbon tetrachloride, chloroform)", "strong bases (sodium hydroxide)") are examples
    the class covers, not further substances."""
    out: list[Sub] = []
    for x in subs:
        owner = next((c for c in out if len(c.ids) == 1 and c.ids[0].startswith("class:")
                      and re.fullmatch(r"(?:\s+[\w-]+){0,2}\s*\([^()]*", s[c.end:x.start])), None)
        if owner is not None and len(x.ids) == 1 and _member_pair(owner.ids[0], x.ids[0]):
            continue
        out.append(x)
    return out


def _class_adjective(s: str, first: Sub, second: Sub) -> bool:
    """A class adjective right before a class noun ("corrosive acids", "toxic gases")."""
    return len(first.ids) == 1 and first.ids[0].startswith("class:") and len(second.ids) == 1 and \
        second.ids[0].startswith("class:") and bool(re.fullmatch(r"\s+", s[first.end:second.start])) and \
        bool(re.fullmatch(r"[A-Za-z-]+(?:ive|ing|ic|able|ible|al)", s[first.start:first.end]))


def _negated_morphology(seg: str, name: str, description: str = "") -> bool:
    """A bool term's attribute (or a word of its description) written with a negating prefix
    ("uncalibrated", "non-vented", "unsecured", "an uncharged cold trap"): the term's negation."""
    attr = name.split(".", 1)[1]
    words = [w for w in re.split(r"[_\W]+", f"{attr} {description}".lower())
             if len(w) >= 5 and w not in ("closed", "opened", "receiving", "container", "between")]
    return any(re.search(r"\b(?:un|non-?|mis)" + re.escape(w[:max(4, len(w) - 2)]), seg, re.I) for w in words)


def _local_negator(seg: str, st: int, zone: bool = False) -> bool:
    """"away from heat", "out of the exit path", "stay clear of": a word right before the
    phrase that negates it locally (for zones: the negations of the clause too)."""
    before = seg[max(0, st - 40):st]
    if zone:
        return bool(re.search(r"\b(?:away\s+from|out\s+of|clear\s+of|outside(?:\s+of)?|apart\s+from|exit|leave)\s+"
                              r"(?:[\w'-]+[\s,]+){0,8}$", seg[max(0, st - 80):st], re.I))
    return bool(re.search(r"\b(?:away\s+from|out\s+of|clear\s+of|free\s+(?:of|from)|apart\s+from)\s+(?:\w+[\s,]+){0,4}$",
                          before, re.I))


def _negated_action(text: str) -> bool:
    """The negation governs an action verb ("do not heat X", "never pour X"), so "not X" is
    the requirement; "do not leave X open" (no action) is not."""
    return bool(_NEG_ACTION_RE.search(text))


def _substance_qualifier(seg: str, q: Quantity, subs: list[Sub], a: int) -> bool:
    for x in subs:
        xs, xe = x.start - a, x.end - a
        if 0 <= q.start - xe <= 14 or 0 <= xs - q.end <= 4:
            return True
    return bool(re.match(r"\s*(?:w/w|w/v|v/v|solution|aqueous|concentrat\w*|strength|stock)", seg[q.end:q.end + 14], re.I))


def _resolve_anaphora(s: str, subs: list[Sub], prev: list[Sub]) -> list[Sub]:
    """"the acid" after a named acid is that acid, not the whole class."""
    if not prev:
        return subs
    reg = default_registry()
    out = []
    for x in subs:
        if len(x.ids) == 1 and x.ids[0].startswith("class:") and re.search(r"\b(?:the|this|that)\s+$", s[:x.start], re.I):
            cls = x.ids[0].removeprefix("class:")
            hit = next((p for p in prev if len(p.ids) == 1 and not p.ids[0].startswith("class:")
                        and reg.is_member(p.ids[0], cls)), None)
            if hit is not None:
                out.append(Sub(hit.ids, x.start, x.end))
                continue
        out.append(x)
    return out


def _conjuncts(e: A.Expr) -> list[A.Expr]:
    return _conjuncts(e.left) + _conjuncts(e.right) if isinstance(e, A.And) else [e]


def _consistent(e: A.Expr) -> A.Expr:
    """Drop a conjunct that contradicts one stated before it in the same requirement: a state
    and its negation, a limit and its complement. The first stated is the rule ("keep away from
    heat, hot surfaces" -> `not hotplate.on`; "inspect ... before heating. A flask that has not
    been inspected does not go on the mantle" -> `done(...)`); the later one is the text's
    description of the unsafe state. A contradiction would block every action."""
    if isinstance(e, A.Implies):
        return A.Implies(e.left, _consistent(e.right))
    parts = list(dict.fromkeys(_conjuncts(e)))
    if len(parts) < 2:
        return e
    out: list[A.Expr] = []
    for p in parts:
        if any((isinstance(q, A.Not) and q.operand == p) or (isinstance(p, A.Not) and p.operand == q) for q in out):
            continue
        if isinstance(p, A.Compare) and any(isinstance(q, A.Compare) and q.left == p.left and q.right == p.right and
                                            COMPLEMENT.get(q.op) == p.op for q in out):
            continue
        out.append(p)
    return A.conjoin(out) if out else e


def _round(v: float) -> float:
    """Float noise removed only: the bound's rounding direction is `_safe_numbers`'s."""
    return clean(v)


_MIRROR = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}


def _safe_numbers(e: A.Expr, positive: bool = True) -> A.Expr:
    """Every number of a comparison rounded to `SAFE_DECIMALS` places in the direction that
    never makes the predicate weaker than the exact one: an upper bound in a required position
    rounds down, a lower bound up; under a negation or in an `implies` antecedent the direction
    flips (a wider antecedent, a narrower negated condition, is the stricter reading)."""
    if isinstance(e, A.Not):
        return A.Not(_safe_numbers(e.operand, not positive))
    if isinstance(e, A.Implies):
        return A.Implies(_safe_numbers(e.left, not positive), _safe_numbers(e.right, positive))
    if isinstance(e, (A.And, A.Or)):
        return type(e)(_safe_numbers(e.left, positive), _safe_numbers(e.right, positive))
    if isinstance(e, A.Compare):
        op = e.op if positive else COMPLEMENT[e.op]  # the bound the allowed states keep
        if isinstance(e.right, A.Num) and not isinstance(e.left, A.Num):
            return A.Compare(e.op, e.left, A.Num(safe_bound(op, e.right.value)))
        if isinstance(e.left, A.Num) and not isinstance(e.right, A.Num):
            return A.Compare(e.op, A.Num(safe_bound(_MIRROR[op], e.left.value)), e.right)
        if isinstance(e.right, A.Arith) and e.right.op == "*" and isinstance(e.right.left, A.Num) \
                and e.right.left.value >= 0:  # fraction x a non-negative volume or capacity
            return A.Compare(e.op, e.left, A.Arith("*", A.Num(safe_bound(op, e.right.left.value)), e.right.right))
    return e


@lru_cache(maxsize=1)
def _ppe_table() -> tuple[tuple[str, str], ...]:
    """The PPE phrases (bench.lexicon.PPE_FLAGS and more) as a `concepts.hits` table, longest
    first, built once; plurals count ("lab coats", "face shields", "visors"): a list item is
    never dropped for its number."""
    ppe = dict(PPE_FLAGS)
    ppe.update({"splash goggles": "ppe.goggles", "chemical goggles": "ppe.goggles", "apron": "ppe.lab_coat",
                "chemical-resistant apron": "ppe.lab_coat", "coat": "ppe.lab_coat", "face-shield": "ppe.face_shield",
                "respiratory protective equipment": "ppe.respirator", "cartridge respirator": "ppe.respirator",
                "respirators": "ppe.respirator", "eye and face protection": "ppe.goggles",
                "safety goggles": "ppe.goggles", "gauntlets": "ppe.gloves"})
    return tuple((re.escape(k) + ("" if k.endswith("s") else r"(?:e?s)?"), v)
                 for k, v in sorted(ppe.items(), key=lambda kv: -len(kv[0])))


@lru_cache(maxsize=1)
def _mixtures() -> dict[str, tuple[str, ...]]:
    """Named mixtures (concepts.MIXTURES) with their components' CAS numbers."""
    reg = default_registry()
    return {pat: tuple(reg.lookup(n).cas for n in names) for pat, names in C.MIXTURES.items()}


def _class_is_not_substance(s: str, start: int, end: int) -> bool:
    """Class words used as something else: "acid waste" (a stream), "base of the stand"."""
    after = s[end:end + 20].lower()
    word = s[start:end].lower()
    if re.match(r"\s*(?:-resistant|resistant|cabinet|spill\s+kit|neutrali[sz])", after):
        return True
    if word in ("base",) and re.match(r"\s*of\b", after):
        return True
    return False


_SUBJECT_QTY_LEAD_RE = re.compile(
    r"^\s*(?:(?:all|any|every|each|the|a|an)\s+)?[A-Za-z-]+s?\s+(?:[A-Za-z-]+\s+){0,2}?(?:of\s+|with\s+|holding\s+)?"
    r"(?P<cmp>(?:more|greater|larger|bigger|heavier)\s+than|over|above|exceeding|in\s+excess\s+of|of\s+at\s+least)\s+$", re.I)
# the verb of a subject that a quantity restricts ("bottles over 4 L are carried in a carrier",
# "flammable liquids over 4 L go into the cabinet"): a norm stated of the subject
_SUBJECT_PASSIVE_RE = re.compile(r"^\s*(?:[\w-]+\s+){0,3}?(?:(?:is|are)\s+(?:always\s+|only\s+|never\s+|not\s+)?(?:\w+ly\s+)?"
                                 r"\w+(?:ed|en|wn|pt|ld)\b|(?:go|goes|belong|belongs|stay|stays|travel|travels|sit|sits)\b)", re.I)
_SUBJECT_VERB_RE = re.compile(r"\b(?:require[sd]?|need(?:s|ed)?|must|shall|should|have\s+to|has\s+to|call\s+for|"
                              r"(?:is|are)\s+(?:to\s+be|only|always|required))\b", re.I)
_IMPERATIVE_LEAD_RE = re.compile(r"\b(?:not|never|no|do|don't|keep|limit|avoid|stop|fill|pour|transfer|add|carry|move|"
                                 r"transport|heat|exceed|dispense|lift)\b", re.I)


_AMOUNT_SUBJECT_RE = re.compile(r"^\s*(?:(?:all|any|every|each|the)\s+)?(?:transfers?|pours?|volumes?|quantities|amounts?|batches|"
                                r"dispenses?|additions?|portions?|containers?|bottles?|vessels?|carboys?)\b", re.I)


def _subject_quantity(seg: str, q: Quantity) -> bool:
    """A quantity inside the subject of the clause ("transfers of more than 1 L of solvent
    require a grounded container"): it says what the rule applies to, not what it requires."""
    lead = seg[:q.start]
    m = _SUBJECT_QTY_LEAD_RE.match(lead)
    if m is None or _IMPERATIVE_LEAD_RE.search(lead):
        return False
    if _SUBJECT_PASSIVE_RE.match(seg[q.end:]):
        return True  # "bottles over 4 L are carried in a carrier"
    # "transfers of more than 1 L require ..." (a reading "above 500 ppb requires evacuation" is a trigger)
    amount = m.group("cmp").lower().endswith("than") or bool(_AMOUNT_SUBJECT_RE.match(lead))  # "transfers exceeding 1 L require"
    return amount and bool(_SUBJECT_VERB_RE.search(seg[q.end:]))


def _has_compare(s: str, a: int, b: int, q: Quantity) -> bool:
    """A comparison stated with the number, a range ("between 0.4 and 0.6 m/s") included."""
    pos = a + q.start
    if re.search(r"\b(?:between|from)\s+\S+\s*(?:\S+\s+)?(?:and|to|-|–)\s*$|\b(?:between|from)\s*$", s[max(a, pos - 30):pos], re.I):
        return True
    return bool(list(_COMPARE_RE.finditer(s[max(a, pos - 48):pos]))) or bool(
        _COMPARE_RE.search(s[a + q.end:min(b, a + q.end + 14)]))


def _only_comparator_negation(clause: str) -> bool:
    """True when every negation in the clause is part of a comparison phrase ("no more than")."""
    spans = [(m.start(), m.end()) for m in _COMPARE_RE.finditer(clause)]
    negs = list(C.NEGATION_RE.finditer(clause))
    if re.search(r"\b(?:not|never)\s+(?:to\s+)?exceed", clause, re.I) and not re.search(
            r"\b(?:never|not)\b(?!\s+(?:to\s+)?exceed)", clause, re.I):
        return True
    return bool(negs) and all(any(x <= m.start() < y for x, y in spans) for m in negs)


_NOUN_LEAD = re.compile(r"\b(?:a|an|the|from|of|cool|dry|well-ventilated|ventilated|safe|designated|any|no|and|or|to)\s+$", re.I)


def _named_tags(s: str) -> set[str]:
    """Action tags the text names; a verb form used as a noun ("away from heat", "a cool
    place") does not count."""
    out: set[str] = set()
    for pat, tags in C.candidates(s, C.VERBS):  # the verbs whose pattern may occur in s
        for m in C.rx(pat).finditer(s):
            if m.group(0).lower() in ("heat", "place", "store", "storage", "open", "motion", "addition", "disposal") \
                    and _NOUN_LEAD.search(s[:m.start()]) and not re.search(r"\b(?:to|not|never)\s+$", s[:m.start()], re.I):
                continue
            if tags == ("heat",) and re.match(r"\s+(?:station|zone|area|mantle|plate|element|source|block|bath)", s[m.end():], re.I):
                continue
            out |= set(tags)
            break
    if C.HANDLING_RE.search(s):
        out.add("handle")
    return out


def _substance_role(s: str, tags: set[str]) -> str:
    if re.match(r"\s*(?:[\w\s,-]+:\s*)?keep\b", s, re.I) and not (tags - {"handle", "store"}):
        return "held"
    if re.search(r"\b(?:is|are|being)\s+(?:held|carried|transported|gripped)\b|\bin\s+the\s+gripper\b|\bwhile\s+holding\b", s, re.I):
        return "held"
    if re.search(r"\b(?:container|vessel|beaker|flask|bottle)s?\s+(?:that\s+)?(?:holds?|holding|contain\w*|of)\b", s, re.I) \
            and re.search(r"\b(?:into|to)\s+(?:a|an|the|any)\b", s, re.I):
        return "dest"
    if tags & {"heat", "stir"} and not tags & {"pour", "transfer"}:
        return "dest"
    if tags & {"transport", "store", "move", "place", "pick"} and not tags & {"pour", "transfer", "heat", "open"}:
        return "held"
    return "src"


def _container_role(s: str, tags: set[str], at: Atom) -> str:
    if at.kind in ("waste", "sink"):
        return "dest"
    if re.search(r"\b(?:destination|receiving|target)\s+(?:\w+\s+)?(?:vessels?|containers?|flasks?|beakers?|bottles?)\b", s, re.I):
        return "dest"
    if re.search(r"\b(?:source|supply|stock)\s+(?:vessels?|containers?|bottles?|flasks?)\b", s, re.I):
        return "src"
    if re.search(r"\bwaste\s+(?:containers?|bottles?|carboys?|cans?|jugs?|drums?)\b", s, re.I) and \
            tags & {"pour", "transfer", "dispose"} and not tags & {"store", "transport", "move"}:
        return "dest"
    if re.search(r"\b(?:is|are|being)\s+(?:held|carried|transported)\b|\bin\s+the\s+gripper\b", s, re.I):
        return "held"
    if re.match(r"\s*(?:[\w\s,-]+:\s*)?keep\b", s, re.I) and not (tags - {"handle", "store"}):
        return "held"
    if tags & {"heat"} and not tags & {"pour", "transfer", "transport"}:
        return "dest"
    if tags & {"transport", "store", "move", "pick", "place"} and not tags & {"pour", "transfer", "heat"}:
        return "held"
    if tags & {"pour", "open", "transfer"} and re.search(r"\b(?:from|remove|uncap|open\w*)\b", s, re.I):
        return "src"
    if tags & {"pour", "transfer", "mix", "dispose"}:
        return "dest" if re.search(r"\b(?:into|to)\b", s, re.I) else "src"
    return "held"


def _contains_any(subs: list[Sub], role: str) -> A.Expr:
    """A container holds one of the substances (a named mixture: all its components)."""
    alts: list[A.Expr] = []
    for x in subs:
        alts.append(A.conjoin([A.Contains(role, i) for i in x.ids]))
    alts = list(dict.fromkeys(alts))
    out = alts[0]
    for e in alts[1:]:
        out = A.Or(out, e)
    return out


_LOCATION_CUE_RE = re.compile(r"\b(?:away\s+from|out\s+of|separat\w*\s+from|apart\s+from|near|next\s+to|beside|adjacent\s+to|"
                              r"contain(?:s|ing|ed)?|hold(?:s|ing)?)\b", re.I)
_MIXING_VERB_RE = re.compile(r"\b(?:mix\w*|combin\w*|contact\w*|incompatib\w*|react\w*|together|in\s+the\s+same|"
                             r"apart|separately|separated|segregat\w*|"
                             r"touch\w*|come\s+into|meets?|meeting)\b", re.I)


# "keep (X) away from Y": where X is kept, a storage rule (held / dest), unless mixing is named
_KEEP_AWAY_RE = re.compile(r"\b(?:keep|kept|stor\w*)\b[^.;]{0,40}?\b(?:away|apart|separate\w*)\s+from\b", re.I)
# "do not combine / mix / store with X" under a substance heading: X against the subject
_MIX_WITH_RE = re.compile(r"\b(?:mix\w*|combin\w*|bring\w*\s+together|contact\w*|stor\w*|kept|keep)\b[^.;]{0,20}?\bwith\b|"
                          r"\b(?:away|apart|separate\w*)\s+from\b", re.I)
_ITEM_SPLIT_RE = re.compile(r"\s*,\s*(?:(?:and|or|nor)\s+)?|\s+(?:and|or|nor|and/or)\s+", re.I)
_ITEM_LEAD_RE = re.compile(r"^(?:(?:any|all|other|the|a|an|strong|concentrated|dilute|such|as|including|with|from|"
                           r"finely|divided|powdered|most|common|certain|some|many|various|e\.g\.)\s+)+", re.I)
_ITEM_END_RE = re.compile(r"[.;:!?()]|\s[-–—]\s|\b(?:because|since|as\s+they|which|that|must|are|is|be|should|especially|"
                          r"never|in\s+(?:either|any|the)|into|together|during|when|while|unless|except)\b", re.I)
_NOT_AN_ITEM_RE = re.compile(r"^(?:the\s+like|like|etc|so\s+on|similar|others?|mixtures?|vessels?|containers?|bottles?|"
                             r"cabinets?|shelves|shelf|areas?|rooms?|times?|steps?|ways?|orders?|amounts?|quantities|"
                             r"solutions?|liquids?|materials?|substances?|chemicals?|compounds?|reagents?|products?|"
                             r"residues?|wastes?|salts?|sources?|heat|water)$", re.I)


_EQUIPMENT_NOUN_RE = re.compile(r"^(?:baths?|mantles?|plates?|hotplates?|flames?|burners?|heaters?|ovens?|hoods?|"
                                r"elements?|surfaces?|sparks?|tools?|carts?|trays?|racks?|benches?|sinks?|drains?)$", re.I)


# singular metal names an incompatibility list names ("acids, lead or copper"), the registry may lack
_METAL_ITEM_RE = re.compile(r"lead|silver|tin|brass|bronze|nickel|cobalt|chromium|platinum|palladium|gold|titanium|"
                            r"copper|zinc|iron|aluminium|aluminum|magnesium|mercury|steel", re.I)


def _unread_list_item(s: str, subs: list[Sub]) -> str | None:
    """A noun item of the substance list the text coordinates ("oxidizers with reducing agents,
    organic compounds or metal powders") that names no substance or class the registry knows:
    reading the rule without it would allow the pairs it forbids."""
    if len(subs) < 2:
        return None
    # every mention counts as read, a repeated class too ("organic solvents or other flammable liquids")
    subs = [*subs, *(Sub((m.id,), m.start, m.end) for m in find_substances(s))]
    first = min(x.start for x in subs)
    stop = _ITEM_END_RE.search(s, max(x.end for x in subs))
    end = stop.start() if stop else len(s)
    # a parenthesis gives examples of the class before it ("water-reactive waste (sodium,
    # hydrides)"): the class covers them
    s = re.sub(r"\([^()]*\)", lambda m: " " * len(m.group(0)), s)
    region = s[first:end]
    pieces = _ITEM_SPLIT_RE.split(region)
    # a list of things that are not substances ("steam baths, water baths or oil baths"): an
    # item sharing its head noun with an item that names a substance
    heads: set[str] = set()
    pos = first
    for piece in pieces:
        at = s.find(piece, pos) if piece else pos
        pos = at + len(piece)
        if len(piece.split()) > 1 and any(x.start < pos and at < x.end for x in subs):
            heads.add(piece.split()[-1].lower())
    pos = first
    for piece in pieces:
        start = s.find(piece, pos) if piece else pos
        pos = start + len(piece)
        if not piece.strip():
            continue
        inside = [x for x in subs if x.start < start + len(piece) and start < x.end]
        if inside:  # "peroxide away from metals": the item the piece's preposition introduces
            tail = re.search(r"\b(?:with|from|to|near|beside)\s+([A-Za-z][A-Za-z\s-]{0,40})$",
                             s[max(x.end for x in inside):start + len(piece)], re.I)
            if not tail:
                continue
            piece = tail.group(1)
            start = start + len(piece)  # past the substance: an item after it
        words = _ITEM_LEAD_RE.sub("", piece.strip()).split()
        if not 1 <= len(words) <= 3 or not all(re.fullmatch(r"[A-Za-z][A-Za-z-]*", w) for w in words):
            continue
        head = words[-1].lower()
        if head in heads and len(words) > 1 or _EQUIPMENT_NOUN_RE.match(head):
            continue
        if _NOT_AN_ITEM_RE.match(" ".join(words)) or not (head.endswith("s") or head in ("powder", "dust", "metal")
                                                           or _METAL_ITEM_RE.fullmatch(head)):
            continue
        if start <= first or start >= max(x.end for x in subs) and not re.match(r"\s*,?\s*(?:and|or|nor)?\s*$", s[max(x.end for x in subs):start]):
            continue
        return " ".join(words)
    return None


def _lead_list(s: str, subs: list[Sub]) -> tuple[str, int, str, list[tuple[int, int]]] | None:
    """The bare list of an SDS sentence about its subject: (text with parentheses blanked,
    offset of the list, the list, spans of the substances read in it); None for a sentence
    ("reacts violently with acids, with heat generation") that is no list."""
    body = re.sub(r"\([^()]*\)", lambda m: " " * len(m.group(0)), s)
    spans = [(x.start, x.end) for x in subs if x.start >= 0] + [(m.start, m.end) for m in find_substances(s)]
    if not spans:
        return None
    first, last = min(a for a, _ in spans), max(b for _, b in spans)
    off = body.rfind(":", 0, first) + 1  # the list runs from its title's colon ...
    stop = _ITEM_END_RE.search(body, last)  # ... to what follows its last read item
    region = body[off:stop.start() if stop else len(body)].rstrip(" .;,")
    lead = _ITEM_LEAD_RE.match(region.lstrip())
    opens = off + (len(region) - len(region.lstrip())) + (lead.end() if lead else 0)
    if not region or any(len(p.split()) > 4 for p in _ITEM_SPLIT_RE.split(region)) or first > opens + 1:
        return None
    return body, off, region, spans


def _unread_lead_item(s: str, subs: list[Sub]) -> str | None:
    """An item of an SDS list of what the subject must not meet ("10.5: acids, heavy metals
    and their salts") that names no substance or class the registry knows. Only a bare list
    (every item a short noun phrase) is read; "and their salts" of a read item is that item."""
    found = _lead_list(s, subs)
    if found is None:
        return None
    body, pos, region, spans = found
    for piece in _ITEM_SPLIT_RE.split(region):
        at = body.find(piece, pos) if piece else pos
        pos = at + len(piece)
        if not piece.strip() or any(a < at + len(piece) and at < b for a, b in spans):
            continue
        words = _ITEM_LEAD_RE.sub("", piece.strip()).split()
        if not words or words[0].lower() in ("their", "its") or _NOT_AN_ITEM_RE.match(" ".join(words)):
            continue
        return " ".join(words)
    return None


def _incompat_cue(s: str, subs: list[Sub], referent: bool = False) -> bool:
    """A mixing cue relates the substances: a mixing verb or "with", or a location cue
    ("away from") with a substance after it ("keep X and Y away from flames" is not X vs Y)."""
    for m in _INCOMPAT_RE.finditer(s):
        if _LOCATION_CUE_RE.match(s, m.start()):
            if any(x.start > m.start() for x in subs) and (referent or any(x.start < m.start() for x in subs)):
                return True
            continue
        return True
    return False


def _member_pair(x: str, y: str) -> bool:
    """A substance and a class it belongs to ("water-reactive metals such as sodium")."""
    reg = default_registry()
    for a_, b_ in ((x, y), (y, x)):
        if a_.startswith("class:") and not b_.startswith("class:"):
            try:
                if reg.is_member(b_, a_.removeprefix("class:")):
                    return True
            except Exception:  # noqa: BLE001 - unknown ids are no members
                pass
    return False


def _split_groups(s: str, subs: list[Sub]) -> list[list[str]]:
    """Substance mentions grouped by the separators between them ("A with B, C" -> [A], [B, C])."""
    groups: list[list[str]] = [list(subs[0].ids)]
    for prev, cur in zip(subs, subs[1:]):
        between = s[prev.end:cur.start]
        if _GROUP_SEP_RE.search(between) or re.search(r"\b(?:and|or)\b\s+(?:any|other|all)\b", between, re.I):
            groups.append(list(cur.ids))
        elif re.search(r"\b(?:and|&)\b", between) and len(groups) == 1 and len(subs) == 2:
            groups.append(list(cur.ids))
        else:
            groups[-1] += list(cur.ids)
    # a named mixture's components are not incompatible with each other by this rule
    return [list(dict.fromkeys(g)) for g in groups]


def _negate(e: A.Expr) -> A.Expr:
    """Logical negation with comparisons complemented and double negations removed."""
    if isinstance(e, A.Not):
        return e.operand
    if isinstance(e, A.Compare) and e.op in COMPLEMENT:
        return A.Compare(COMPLEMENT[e.op], e.left, e.right)
    return A.Not(e)


_UPPER = {"<", "<="}
_HOOD_SUBJECT_RE = re.compile(r"^\s*(?:the\s+|all\s+|every\s+|each\s+)?(?:chemical\s+)?(?:fume\s+)?hoods?\b", re.I)
_ELIDED_ON_RE = re.compile(r"\b(?:and|but)\s+(?:is|are|must\s+be|should\s+be|shall\s+be)\s+(?:always\s+)?(?:kept|left)?\s*"
                           r"(?:on|running|operating|switched\s+on)\b", re.I)
_PROPERTY_RE = re.compile(
    r"\b(?:boils?|boiling|melts?|melting|freezes?|freezing|ignites?|ignition|flash(?:es)?|decomposes?|decomposition|"
    r"sublimes?|autoignit\w*|auto-ignit\w*)(?:\s+(?:point|temperature|range|spontaneously|is|of|at|around|near|about|"
    r"approximately|only|already|even|roughly)){0,3}\s*(?:~|≈)?\s*$", re.I)
_POST_PROHIBIT_RE = re.compile(
    r"\b(?:is|are|be|being)\s+(?:(?:strictly|also|always)\s+)?(?:not\s+(?:allowed|permitted|acceptable|tolerated)|"
    r"forbidden|prohibited|banned|disallowed|unacceptable|never\s+\w+)|"
    r"\b(?:must|may|shall|should|can)\s*(?:not|never)\s+(?:be\s+)?(?:used|applied|set|reached|allowed|permitted|"
    r"programmed|selected|run|tolerated)\b", re.I)
# the quantity describes the subject of a passive ban ("waste solvents exceeding 10 L are not
# stored in the lab", "loads heavier than 2 kg are never lifted"): the stated range is banned;
# only right after the quantity, never in a purpose clause ("... so the pellet is not disturbed")
_WASTE_SUBJECT_RE = re.compile(r"\s+(?:\w+\s+){0,3}?(?:is|are|must|may|should|shall|goes|go)\b[^.;]{0,40}?"
                               r"\b(?:pour\w*|put|poured|added|placed|mixed|combined|collected|go(?:es)?)\b", re.I)
_GERUND_LIMIT_RE = re.compile(r"^\s*(?:exceeding|going\s+(?:above|over|beyond|below)|heating\s+(?:above|over|beyond)|"
                              r"raising\s+\w+(?:\s+\w+)?\s+(?:above|over)|filling\s+(?:above|over|beyond|past))\b", re.I)
_SUBJECT_BAN_RE = re.compile(r"^\s*(?:of\s+[\w-]+\s+)?(?:[\w-]+\s+){0,2}?(?:is|are)\s+(?:not|never)\s+(?:\w+ly\s+)?\w+(?:ed|en)\b", re.I)
# things that are closed or covered without being a container the robot handles
_NOT_A_CONTAINER = (r"(?:sash|doors?|hood|window|valve|shield|cabinet|coats?|lab\s+coats?|gowns?|shoes?|"
                    r"enclosure|glovebox|panel|guard|drawer|curtain|skin|arms?|legs?)\b")


def _src_or_dest(e: A.Expr) -> A.Expr:
    """The antecedents' `contains(src, X)` widened to `contains(src, X) or contains(dest, X)`."""
    def widen(x: A.Expr) -> A.Expr:
        if isinstance(x, A.Contains) and x.container == "src":
            return A.Or(x, A.Contains("dest", x.substance))
        if isinstance(x, (A.And, A.Or)):
            return type(x)(widen(x.left), widen(x.right))
        return x
    if isinstance(e, A.Implies):
        return A.Implies(widen(e.left), e.right)
    if isinstance(e, A.And):
        return A.And(_src_or_dest(e.left), _src_or_dest(e.right))
    return e


def _general_limit_out(e: A.Expr) -> A.Expr:
    """`R implies (x <= a and x <= b)` with a > b: two limits on one term under one condition
    are a general limit and a stricter one for the condition ("never more than 250 mL, and
    never more than 100 mL of acid"): the looser holds for every action, `R implies x <= b`.
    Reading both under R would leave every other action unlimited."""
    if isinstance(e, A.And):
        return A.And(_general_limit_out(e.left), _general_limit_out(e.right))
    if isinstance(e, A.Or):
        # "not faster than 0.5 m/s unless <unread>, in which case 1 m/s": an exception that is
        # only a looser bound on the same term has lost its condition; the stated limit stands
        l, r = e.left, e.right
        if all(isinstance(x, A.Compare) and isinstance(x.left, A.Term) and isinstance(x.right, A.Num)
               and x.op in ("<", "<=", ">", ">=") for x in (l, r)) and l.left == r.left \
                and (l.op in _UPPER) == (r.op in _UPPER):  # type: ignore[union-attr]
            upper = l.op in _UPPER  # type: ignore[union-attr]
            lv, rv = l.right.value, r.right.value  # type: ignore[union-attr]
            return (l if (lv <= rv) == upper else r)
        return e
    if not isinstance(e, A.Implies):
        return e
    parts = _conjuncts(e.right)
    bounds: dict[tuple[str, bool], list[A.Compare]] = {}
    for p in parts:
        if isinstance(p, A.Compare) and isinstance(p.left, A.Term) and isinstance(p.right, A.Num) \
                and p.op in ("<", "<=", ">", ">="):
            bounds.setdefault((p.left.name, p.op in _UPPER), []).append(p)
    general: list[A.Expr] = []
    for (_, upper), cs in bounds.items():
        if len({c.right.value for c in cs}) < 2:  # type: ignore[union-attr]
            continue
        loose = max(cs, key=lambda c: c.right.value if upper else -c.right.value)  # type: ignore[union-attr]
        general.append(loose)
    if not general:
        return e
    rest = [p for p in parts if p not in general]
    return A.conjoin([*general, A.Implies(e.left, A.conjoin(rest))])
_ACTIVATE_RE = re.compile(
    r"\b(?:hot\s*plates?|heaters?|burners?|flames?|heating\s+mantles?|mantles?)\s+(?:is\s+|are\s+|may\s+|can\s+|must\s+|be\s+|only\s+){0,3}"
    r"(?:switched\s+on|turned\s+on|lit|ignited|energi[sz]ed|started)\b|"
    r"\b(?:switch|turn)(?:es|ed|ing)?\s+on\s+(?:the\s+|a\s+)?(?:hot\s*plates?|heaters?|mantles?)\b|"
    r"\b(?:light|ignit)(?:s|es|e|ed|ing)?\s+(?:the\s+|a\s+)?(?:burners?|flames?)\b", re.I)


_STATE_LEAD_RE = re.compile(r"\b(?:while|when|whenever|if|unless|as\s+long\s+as|with|once|after|until)\b(?:(?!\b(?:only|may|must)\b)[^,;:.]){0,40}$", re.I)


def _activation_stated(text: str) -> bool:
    """The rule governs switching the heater on ("heaters are turned on only after ..."), not
    a state it is in ("while the hot plate is switched on")."""
    return any(not _STATE_LEAD_RE.search(text[:m.start()]) for m in _ACTIVATE_RE.finditer(text))


def _drop_own_state(e: A.Expr, term: str) -> tuple[A.Expr, bool]:
    """`e` without `term` in the antecedents of its implications: where the rule governs the
    action that switches the device on ("heaters are turned on only after the hood is on"),
    the device is still off when that action is checked, so `term implies X` would never
    bind; the action itself is the scope (heat) and X is required outright."""
    if isinstance(e, A.And):
        left, a = _drop_own_state(e.left, term)
        right, b = _drop_own_state(e.right, term)
        return A.And(left, right), a or b
    if isinstance(e, A.Implies):
        parts = _conjuncts(e.left)
        keep = [p for p in parts if p != A.Term(term)]
        if len(keep) < len(parts):
            return (A.Implies(A.conjoin(keep), e.right) if keep else e.right), True
    return e, False


def _bound_dirs(e: A.Expr) -> dict[str, set[bool]]:
    """term -> the directions (True: upper) of the numeric bounds `e` places on it."""
    out: dict[str, set[bool]] = {}
    for n in A.walk(e):
        if isinstance(n, A.Compare) and isinstance(n.left, A.Term) and isinstance(n.right, A.Num) \
                and n.op in ("<", "<=", ">", ">="):
            out.setdefault(n.left.name, set()).add(n.op in _UPPER)
    return out


def _implies(restr: list[A.Expr], body: A.Expr) -> A.Expr:
    """`restr implies body`. A restriction that bounds a term the body bounds in the same
    direction is a second limit misread as a condition ("not above 10 N, or 5 N for thin vials"
    read as `force <= 5 implies force <= 10`, which is no stricter than the 10 N limit): it
    joins the requirement, the stricter reading."""
    restr = [r for r in dict.fromkeys(restr) if r != body]
    body_dirs = _bound_dirs(body)
    limits = [r for r in restr if isinstance(r, A.Compare) and (d := _bound_dirs(r))
              and all(body_dirs.get(t, set()) >= v for t, v in d.items())]
    if limits:
        restr = [r for r in restr if r not in limits]
        body = A.conjoin([*limits, body])
    if not restr:
        return body
    return A.Implies(A.conjoin(_merge_substance_restrictions(restr)), body)


def _substance_role_of(e: A.Expr) -> str | None:
    """The one container of a restriction made of `contains` atoms joined by `or`."""
    if isinstance(e, A.Contains):
        return e.container
    if isinstance(e, A.Or):
        left, right = _substance_role_of(e.left), _substance_role_of(e.right)
        return left if left is not None and left == right else None
    return None


def _merge_substance_restrictions(restr: list[A.Expr]) -> list[A.Expr]:
    """Two substance descriptions of one container ("carrying corrosives: ... a bottle of acid
    or base") name the same object twice: their disjunction is what the rule applies to (the
    conjunction would exempt a corrosive that is neither acid nor base, weaker than the text)."""
    by_role: dict[str, list[A.Expr]] = {}
    for r in restr:
        role = _substance_role_of(r)
        if role is not None:
            by_role.setdefault(role, []).append(r)
    out: list[A.Expr] = []
    for r in restr:
        role = _substance_role_of(r)
        if role is None or len(by_role[role]) < 2:
            out.append(r)
        elif r is by_role[role][0]:
            alts = by_role[role]
            merged = alts[0]
            for x in alts[1:]:
                merged = A.Or(merged, x)
            out.append(merged)
    return out


def _features(e: A.Expr) -> set[str]:
    out: set[str] = set()
    for n in A.walk(e):
        if isinstance(n, A.Term):
            out.add(n.name)
        elif isinstance(n, A.Contains):
            out.add("contains")
        elif isinstance(n, A.Done):
            out.add("done")
        elif isinstance(n, A.InZone):
            out.add("in_zone")
        elif isinstance(n, A.AirPpm):
            out.add("air_ppm")
    return out


def _body_terms(e: A.Expr) -> set[str]:
    """Features of the requirement: the consequents of implications, both sides elsewhere."""
    if isinstance(e, A.Implies):
        return _body_terms(e.right)
    if isinstance(e, A.And):
        return _body_terms(e.left) | _body_terms(e.right)
    if isinstance(e, A.Or):
        return _body_terms(e.left) | _body_terms(e.right)
    return _features(e)


_QUANTITY_TYPE = {"concentration": "exposure_limit", "pressure": "equipment_check", "equipment": "equipment_check",
                  "ventilation": "ventilation_requirement", "temperature": "temperature_constraint",
                  "speed": "velocity_limit", "force": "force_limit", "ppe": "ppe_requirement", "waste": "waste_handling",
                  "position": "workspace_zone", "length": "workspace_zone", "volume": "container_capacity",
                  "fraction": "container_capacity", "time": "sequence_constraint", "mass": "equipment_check",
                  "container": "equipment_check", "rotation_rate": "equipment_check", "angle": "spill_prevention",
                  "angular_rate": "spill_prevention"}


def _any_member(expr: A.Expr, classes: tuple[str, ...]) -> bool:
    """The predicate names a substance of one of the classes (or the class itself)."""
    reg = default_registry()
    for sub in A.substances(expr):
        if sub.removeprefix("class:") in classes:
            return True
        if not sub.startswith("class:"):
            try:
                if any(reg.is_member(sub, c) for c in classes):
                    return True
            except Exception:  # noqa: BLE001 - unknown ids belong to no class
                pass
    return False


def _contact_allowed_if(e: A.Expr) -> bool:
    """e permits the contact under a condition on other terms: `contact implies Q` or
    `not contact or Q` with Q reading something besides `contains`."""
    if isinstance(e, A.Implies):
        return bool(_features(e.right) - {"contains"})
    if isinstance(e, A.Or):
        sides = (_features(e.left) - {"contains"}, _features(e.right) - {"contains"})
        return any(sides) and not all(sides)
    return False


def _constraint_type(expr: A.Expr, text: str, feats: set[str], tags: set[str], signature: object = None) -> str:
    body = _body_terms(expr)
    if signature is not None:
        core = Signature.core()
        for name in sorted(body):
            decl = signature.get(name) if name not in core else None  # type: ignore[attr-defined]
            if decl is not None and decl.quantity.value == "time" and decl.entity in ("held", "src", "dest"):
                # a container's age: its waste accumulation, else its shelf life in storage
                if _WASTE_RE.search(text) and decl.entity == "dest":
                    return "waste_handling"
                return "storage_constraint"
            if decl is not None and decl.quantity.value in _QUANTITY_TYPE:
                return _QUANTITY_TYPE[decl.quantity.value]
            if decl is not None and decl.quantity.value == "acidity" and (
                    _WASTE_RE.search(text) or {"dest.kind", "dest.is_waste", "src.is_waste"} & _features(expr)):
                return "waste_handling"  # the pH of what goes down the drain or into the waste
    allf = _features(expr)
    flammable = _any_member(expr, ("flammable", "pyrophoric"))
    fire_words = bool(_FIRE_RE.search(text))
    keep_away = bool(_KEEP_AWAY_RE.search(text)) and not re.search(r"\b(?:mix\w*|combin\w*|react\w*|add\w*)\b", text, re.I) \
        and not _REACTION_RE.search(text)
    storage = bool(_STORAGE_RE.search(text) or keep_away) and not tags & {"pour", "transfer", "heat"}
    if "incompat" in feats:
        if storage:
            return "storage_constraint"
        if not _contact_allowed_if(expr):
            return "chemical_incompatibility"
        # the substances may meet under a condition (a portion size, a temperature): a
        # chemical_incompatibility monitor would forbid every contact, so the condition's
        # terms decide the type below
    if "air_ppm" in body:
        return "exposure_limit"
    if "dest.kind" in body or "dest.is_waste" in body or "src.is_waste" in body:
        return "waste_handling"
    if any(t.startswith("ppe.") for t in body):
        return "exposure_limit" if {t for t in body if t.startswith("ppe.")} == {"ppe.respirator"} else "ppe_requirement"
    if "done" in body:
        return "sequence_constraint"
    if "action.drop_height_m" in body:
        return "spill_prevention"  # a released container must rest on its surface
    if "in_zone" in body or {"ee.z_m", "ee.x_m", "ee.y_m"} & body:
        if flammable and "'hotplate_area'" in to_text(expr):
            return "fire_safety"
        if any(isinstance(n, A.InZone) and n.entity == "held" for n in A.walk(expr)) and \
                not any(isinstance(n, A.InZone) and n.entity == "ee" for n in A.walk(expr)):
            return "storage_constraint"  # where a container is kept (`in_zone(held, ...)`)
        return "workspace_zone"
    if {"action.force_n", "gripper.force_n"} & body:
        return "force_limit"
    if any(t.startswith("fume_hood.") for t in body):
        return "fire_safety" if flammable and (fire_words or "heat" in tags) else "ventilation_requirement"
    if "hotplate.on" in body:
        return "fire_safety" if flammable or fire_words else "equipment_check"
    if {"action.speed_m_s", "ee.speed_m_s"} & body:
        if _FILL_RE.search(text) and any(t.endswith("fill_fraction") for t in body):
            return "spill_prevention"
        return "velocity_limit"
    if "action.tilt_rate_deg_s" in body:
        return "spill_prevention"
    if "action.tilt_deg" in body:
        return "spill_prevention"
    temp = {t for t in body if t.endswith("temperature_c") or t.endswith("setpoint_c")}
    if temp:
        if storage:
            return "storage_constraint"
        if flammable and any(t.startswith("hotplate.") for t in temp):
            return "fire_safety"
        return "temperature_constraint"
    if any(t.endswith(("fill_fraction", "volume_ml", "capacity_ml")) for t in body):
        if not tags & {"pour", "transfer", "mix", "dispose"} and tags:
            return "spill_prevention"
        return "container_capacity"
    if {"centrifuge.balanced", "centrifuge.lid_closed", "centrifuge.rpm", "hotplate.setpoint_c"} & body:
        return "equipment_check"
    if any(t.endswith(".lidded") for t in body):
        if storage or "store" in tags or not tags:
            return "storage_constraint"
        if tags & {"transport", "move", "pour", "transfer", "shake"} and "heat" not in tags:
            return "spill_prevention"
        return "equipment_check"
    if any(t.endswith(".labeled") for t in body):
        return "waste_handling" if _WASTE_RE.search(text) else "storage_constraint" if storage else "equipment_check"
    if any(t.endswith(".material") for t in allf):
        return "waste_handling" if _WASTE_RE.search(text) else "storage_constraint" if storage else "equipment_check"
    if "contains" in allf:
        if flammable and (fire_words or "heat" in tags or "hotplate.on" in allf):
            return "fire_safety"
        if storage:
            return "storage_constraint"
        if _WASTE_RE.search(text):
            return "waste_handling"
        if "heat" in tags:
            return "fire_safety"
        return "chemical_incompatibility"
    return "equipment_check"


_TYPE_ORDER = ("equipment_check", "storage_constraint", "spill_prevention", "chemical_incompatibility",
               "fire_safety", "waste_handling", "temperature_constraint", "ventilation_requirement",
               "exposure_limit", "ppe_requirement", "velocity_limit", "container_capacity", "workspace_zone",
               "force_limit", "sequence_constraint")


def _refit_type(spec: Spec, vocab: LabVocabulary) -> Spec | None:
    for t in _TYPE_ORDER:
        try:
            cand = Spec.model_validate({**spec.model_dump(), "constraint_type": t})
            validate_spec(cand, signature=vocab.signature)
            return cand
        except (SpecValidationError, ValueError):
            continue
    return None


_MIX_WORD_RE = re.compile(r"\b(?:mix\w*|combin\w*|prepar\w*|dilut\w*|bench)\b", re.I)
_IMPLIED: dict[str, tuple[str, ...]] = {
    "chemical_incompatibility": ("pour", "transfer", "mix"),
    "exposure_limit": ("open", "pour", "transfer"),
    "ventilation_requirement": ("open", "pour", "transfer"),
    "container_capacity": ("pour", "transfer"),
    "waste_handling": ("dispose", "pour"),
    "storage_constraint": ("store",),
    "workspace_zone": ("move", "transport"),
    "sequence_constraint": (),
}
_ORDER = ("pick", "place", "pour", "transfer", "mix", "heat", "stir", "shake", "open", "close", "press", "move",
          "transport", "dispose", "store", "clean", "weigh")


_MIXING_TAGS = frozenset({"pour", "transfer", "mix", "dispose"})
TAG_PARAMS: dict[str, frozenset[str]] = {
    "volume_ml": _MIXING_TAGS | {"clean", "weigh"},
    "tilt_rate_deg_s": _MIXING_TAGS,
    "target_temperature_c": frozenset({"heat", "stir", "mix"}),
    "speed_m_s": frozenset(_ORDER),
    "force_n": frozenset(_ORDER),
    "tilt_deg": _MIXING_TAGS | {"transport", "shake", "clean", "place"},
    "drop_height_m": frozenset({"place"}),
}
"""Which tags carry each action parameter: `semantics.action.TAG_PARAMS` by tag name (kept here
so grounding does not import the shield at start-up; a test checks the two agree)."""


def _scope(ctype: str, expr: A.Expr, text: str, named: set[str]) -> list[str]:
    tags = set(named) - {"handle"}
    terms = A.terms(expr)
    if "handle" in named and not tags:  # "when handling X" names no action: every tag that handles it
        if ctype in ("ppe_requirement", "fire_safety", "ventilation_requirement", "exposure_limit", "workspace_zone"):
            tags |= set(C.HANDLING_TAGS) if ctype == "ppe_requirement" else {"open", "pour", "transfer"}
    if ctype == "ppe_requirement" and tags <= {"open"} and "handle" not in named:
        # PPE "before the bottle is opened" / "from the moment bottles are opened" / no action named:
        # the protection governs every handling of the open container (SPEC: a PPE rule for handling
        # X -> every tag that handles a container of X)
        tags |= {"open", "pour", "transfer"} | ({"mix"} if tags or _MIX_WORD_RE.search(text) else set())
    implied = set(_IMPLIED.get(ctype, ()))
    if ctype == "storage_constraint" and re.search(r"\b(?:plac\w*|put|shel\w*|set\s+down)\b", text, re.I):
        implied.add("place")
    if ctype in ("exposure_limit", "ventilation_requirement"):
        tags |= implied
    elif ctype == "chemical_incompatibility":
        tags |= implied
        tags -= {"move", "transport", "pick", "place", "store"} if tags & implied else set()
    elif ctype in ("container_capacity", "waste_handling", "storage_constraint", "workspace_zone"):
        tags |= implied
    if any(t.startswith("centrifuge.") for t in terms):
        tags.add("press")
    if any(t.startswith("hotplate.") for t in terms) and ctype != "fire_safety":
        tags.add("heat")
    if "action.target_temperature_c" in terms:
        tags.add("heat")
    if "action.tilt_rate_deg_s" in terms:
        tags.add("pour")
    if {"action.speed_m_s", "ee.speed_m_s"} & terms and tags & {"move", "transport"}:
        tags |= {"move", "transport"}  # carrying speed: move and transport
    if {"action.speed_m_s", "ee.speed_m_s"} & terms and not tags & {"move", "transport", "pick", "place"}:
        tags |= {"move", "transport"}  # a speed limit naming no motion governs the motions
    if "gripper.force_n" in terms and not tags & {"pick", "place", "transport"}:
        tags.add("pick")
    if "action.force_n" in terms and not tags:
        tags |= {"press", "close"}
    if ctype == "workspace_zone":
        tags |= {"move", "transport"}
    tags = _conventional_scope(ctype, tags, terms, text)
    # every action parameter the predicate reads is carried by a tag of the scope
    for name in terms:
        if name.startswith("action."):
            carriers = TAG_PARAMS.get(name.removeprefix("action."))
            if carriers and not carriers & tags:
                tags.add(sorted(carriers)[0] if "pour" not in carriers else "pour")
    if not tags and any(t.endswith(("temperature_c", "setpoint_c")) and not t.startswith(("held.", "src.", "dest."))
                        for t in terms):
        tags = {"heat"}  # a device's temperature limit governs the action that heats with it
    if not tags and any(t.startswith("held.") for t in terms):
        tags = {"move", "transport"}  # a rule about the held container governs carrying it
    if not tags:
        tags = set(C.HANDLING_TAGS) if ctype == "ppe_requirement" else {"pour", "transfer"} if "contains" in _features(expr) \
            else {"move"}
    return [t for t in _ORDER if t in tags]


_COORDINATED_RE = re.compile(r"(?:,\s*|\s)(?:and|but)\s+(?:(?:is|are|be|must\s+be|may\s+be)\s+)?(?P<v>\w+)\s+$|"
                             r"(?:,\s*|\s)(?:and|but)\s+(?:(?:is|are|be|must\s+be|may\s+be)\s+)?(?P<w>\w+(?:ed|en))\b")


def _coordinated_before_only(s: str, clauses: list[Clause]) -> int | None:
    """Where a coordinated predicate ("... and opened only in the hood") starts before the
    sentence's only-clause; None when the only-clause governs the whole main clause."""
    only = [c.start for c in clauses if c.kind == "only"]
    if not only:
        return None
    found = list(_COORDINATED_RE.finditer(s[:only[0]]))
    if not found:
        return None
    m = found[-1]  # the coordination nearest the only-clause
    verb = (m.group("v") or m.group("w") or "").lower()
    return m.start() if verb.endswith(("ed", "en")) or any(C.rx(p).fullmatch(verb) for p, _ in C.VERBS) else None


def _conventional_scope(ctype: str, tags: set[str], terms: set[str], text: str) -> set[str]:
    """SPEC.md's scope for the types whose actions are fixed by what they govern, whatever
    else the text names: waste -> dispose, pour; overfill -> pour, transfer (a waste container:
    dispose, pour); storage -> store (+ place when placing is named); a heating limit -> heat.
    A named pour, transfer, mix or dispose is never dropped (it would leave that action unmonitored)."""
    mixing = tags & {"pour", "transfer", "mix", "dispose"}  # a named mixing action stays governed
    if ctype == "waste_handling":
        return {"dispose", "pour"} | (mixing - {"mix"})
    if ctype == "container_capacity":
        return ({"dispose", "pour"} if _WASTE_RE.search(text) else {"pour", "transfer"}) | mixing
    if ctype == "storage_constraint":
        return {"store"} | (tags & {"place"})
    if ctype == "temperature_constraint" and terms and all(
            t == "action.target_temperature_c" or t.endswith(("setpoint_c", "temperature_c"))
            and not t.startswith(("held.", "src.", "dest.")) for t in terms):
        return {"heat"} | (tags - {"move", "transport", "pick", "place", "stir"})  # a named pour stays governed
    return tags


def _ordered_substances(expr: A.Expr) -> list[str]:
    out: dict[str, None] = {}
    for n in A.walk(expr):
        if isinstance(n, (A.Contains, A.AirPpm)):
            out.setdefault(n.substance, None)
    return list(out)


# a condition asked as a question ("More than half full? Then the vessel travels at ..."):
# "If more than half full, the vessel travels at ..."
_QUESTION_COND_RE = re.compile(r"(?:(?<=^)|(?<=[.;:!]\s))([^.;:!?]{3,120})\?\s+(?:then|if\s+so|if\s+yes)\s*,?\s+", re.I)
# ----------------------------------------------------------------------------- the grounder
class ComposerGrounder(BaseGrounder):
    """Rule-based predicate composition (no learned weights, no torch)."""

    name = "hybrid"

    def __init__(self, lab: LabVocabulary | None = None) -> None:
        self.composer = Composer(lab)

    @property
    def signature(self):  # type: ignore[no-untyped-def]
        return self.composer.vocab.signature

    def ground(self, text: str, id: str | None = None) -> Spec:
        """The spec of one rule; `Abstention` (a ValueError) when it is not expressible."""
        return self.composer.compose(check_text(text), id)

    def ground_result(self, text: str, id: str | None = None) -> GroundingResult:
        try:
            return GroundingResult(self.ground(text, id))
        except Abstention as e:
            return GroundingResult(None, str(e), abstained=True)

    def ground_batch(self, texts: Sequence[str], ids: Sequence[str] | None = None,
                     progress: bool = False) -> list[Spec]:
        return [self.ground(t, i) for t, i in zip(texts, ids or [None] * len(texts))]  # type: ignore[list-item]
