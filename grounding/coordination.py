"""Coordinated requirements of one sentence, each read on its own.

A sentence often states several requirements joined by "and" / "but": a new clause with its own
subject and modal ("..., and carrying speed shall not exceed 0.5 m/s"), a new imperative
("wear goggles and never exceed 2 L"), or a second limit with its own object ("under 20 N for
glass and under 40 N for plastic vessels"). The rule implies each of them, so
`requirement_parts` returns, for every conjunct, the sentence that states it alone:

- an elliptical object with its own condition after an imperative ("Wear gloves at all times,
  and a face shield when pouring acid") keeps the verb, and its condition is its own;
- a second only-clause ("only in the hood and only when no hot plate is on") keeps the verb;
- a verb phrase after a modal ("must be kept wet and must not be moved") keeps the subject;
- a clause or an imperative keeps the sentence's heading and opening condition
  ("When handling HF, ...") and nothing else of the first conjunct;
- a second limit keeps what the first conjunct says before its own comparative ("Ensure the
  gripper force stays" + "under 40 N for plastic vessels");
- a condition that closes the sentence ("... when pouring acids") may govern every conjunct,
  so it is kept with each (which only weakens the part, never makes a correct spec fail).

Conjuncts inside a noun list ("gloves and goggles"), a range ("between 5 and 30 N") or a
parenthesis are not split: only a conjunct that opens with a requirement cue is a part.
"""

from __future__ import annotations

import re

from grounding.salience import normative

_MODAL = (r"(?:must|shall|should|is\s+to|are\s+to|has\s+to|have\s+to|needs?\s+to|may\s+(?:not|only|never)|cannot|"
          r"can\s+not|(?:is|are)\s+(?:also\s+)?(?:required|prohibited|forbidden|not\s+(?:permitted|allowed)|never|not|only)|"
          r"(?:is|are)\s+(?:strictly\s+)?(?:prohibited|forbidden))\b")
_VERBS = (r"(?:keep|wear|use|store|limit|stop|stay|leave|collect|dispose|label|cap|close|vent|purge|turn|switch|verify|"
          r"confirm|check|place|put|handle|fill|pour|add|heat|transfer|carry|transport|move|grip|tilt|open|segregate|"
          r"separate|maintain|discard|lower|raise|mix|combine|dispense|spin|balance|wash|rinse|clean|weigh|tare|"
          r"calibrate|let|cool|test|date|flush|charge|set|run|operate|ensure|make\s+sure|avoid|exceed|lift|release|"
          r"program|secure|return|neutrali[sz]e|quench|dilute|wipe|decant|load|unload|remove)\b")
_COMPARE = (r"(?:(?:not|never)\s+)?(?:under|below|above|over|beneath|exceeding|within|less\s+than|more\s+than|lower\s+than|"
            r"higher\s+than|fewer\s+than|greater\s+than|no\s+more\s+than|no\s+less\s+than|not\s+more\s+than|at\s+most|"
            r"at\s+least|up\s+to|a\s+maximum\s+of|a\s+minimum\s+of)\s+(?:about\s+|approximately\s+|roughly\s+)?")
_NUMBER = r"(?:\d|(?:one|two|three|four|five|six|seven|eight|nine|ten|twelve|fifteen|twenty|thirty|forty|fifty|half|a\s+third)\b)"
_SPLIT_RE = re.compile(r"(?:,\s*|\s+)(?:and|but)\s+(?:also\s+|then\s+)?", re.I)
_CLAUSE_RE = re.compile(r"(?:(?:the|a|an|all|any|each|every|its|their|this|these|those|no)\s+)?(?:[\w'’/.%°-]+\s+){0,8}?" + _MODAL, re.I)
# a verb that is also an adjective or a noun ("open flames", "cap liners", "clean glassware") is an
# imperative only before a function word ("open the bottle", "cap it")
_AMBIGUOUS = (r"(?:open|close|set|run|test|date|charge|return|load|cap|label|vent|balance|lower|raise|cool|clean|"
              r"store|mix|place|stop|limit|use|handle|fill|heat|release|remove|check|spin|secure|program|weigh|tare)")
_FUNCTION = (r"(?:the|a|an|it|them|its|their|all|any|every|each|this|these|those|no|only|at|to|in|into|on|onto|under|"
             r"below|above|over|with|within|up|down|off|out|away|from|for|before|after|until|slowly|gently|carefully|"
             r"immediately|only)\b")
_VP_RE = re.compile(r"(?:never|do\s+not|don't|always)\s+" + _VERBS + r"|(?!" + _AMBIGUOUS + r"\b)" + _VERBS + r"|"
                    + _AMBIGUOUS + r"\s+(?:" + _FUNCTION + r"|\w+ing\b)", re.I)
_ONLY_RE = re.compile(r"only\s+(?:when|if|while|in|inside|within|with|after|once|under|by|at)\b", re.I)
# an object with its own condition after an imperative ("..., and a face shield when pouring")
_ELLIPSIS_RE = re.compile(r"(?:an?|the)\s+(?:[\w-]+\s+){0,3}?(?:when|whenever|if|while|during|for)\b", re.I)
_OWN_SCOPE_RE = re.compile(r"\b(?:at\s+all\s+times|always|everywhere|in\s+the\s+(?:lab|laboratory)|when|whenever|while|if|during)\b",
                           re.I)
_VERB_START_RE = re.compile(r"(?:(?:never|do\s+not|don't|always|please)\s+)?" + _VERBS, re.I)  # an imperative opening the sentence
_LIMIT_RE = re.compile(_COMPARE + _NUMBER, re.I)
_COMPARE_RE = re.compile(r"\b" + _COMPARE + r"(?=" + _NUMBER + ")", re.I)
_LEAD_RE = re.compile(r"^(?:[^.:;,]{2,60}:\s+)?(?:(?:if|when|whenever|while|during|before|after|once|for|in|on|with|outside|"
                      r"inside|where|as\s+long\s+as)\b[^,;:]{1,120},\s*)?", re.I)
_TAIL_RE = re.compile(r"(?:,\s*|\s+)(?:if|when|whenever|while|during|unless|as\s+long\s+as)\b[^;]*$", re.I)
_MODAL_START_RE = re.compile(_MODAL, re.I)
_AUX_RE = re.compile(r"\b(?:must|shall|should|may|can|cannot|is|are|has|have|will|needs?)\b", re.I)
_NEG_RE = re.compile(r"\b(?:never|not|no|don't|nothing|avoid\w*|prohibit\w*|forbid\w*)\b", re.I)
_AMBIGUOUS_START_RE = re.compile(_AMBIGUOUS + r"\b", re.I)
_MAX_PARTS = 4


def _outside_parens(s: str, pos: int) -> bool:
    return s.count("(", 0, pos) <= s.count(")", 0, pos)


def _requires(text: str) -> bool:
    """The text before a conjunct states a requirement: a modal, a negation, a limit, or an
    imperative opening it (an ambiguous verb only before a function word: "Open flames and hot
    plates are not used" is one subject)."""
    body = _LEAD_RE.sub("", text.strip(), count=1)
    return bool(_MODAL_START_RE.search(text) or _NEG_RE.search(text) or _COMPARE_RE.search(text)
                or _VP_RE.match(body) or (normative(text) and not _AMBIGUOUS_START_RE.match(body)))


def _splits(s: str) -> list[tuple[int, int, str]]:
    """(start of the "and", start of the conjunct, kind) for every requirement conjunct; the
    text before it must state a requirement too ("Gloves and goggles are worn" is one)."""
    out: list[tuple[int, int, str]] = []
    for m in _SPLIT_RE.finditer(s):
        if not _outside_parens(s, m.start()) or not _requires(s[out[-1][1] if out else 0:m.start()]):
            continue
        rest = s[m.end():]
        clause = _CLAUSE_RE.match(rest)
        kind = ("shared" if clause and _MODAL_START_RE.match(rest) else "clause" if clause
                else "limit" if _LIMIT_RE.match(rest) else "verb" if _VP_RE.match(rest)
                else "only" if _ONLY_RE.match(rest) else "ellipsis" if _ELLIPSIS_RE.match(rest) else "")
        if kind:
            out.append((m.start(), m.end(), kind))
    return out


def _prefix(kind: str, first: str, lead: str, verb_led: bool, comma: bool = False) -> str | None:
    """What a conjunct of `kind` takes from the first conjunct (None: it cannot stand alone)."""
    if kind == "limit":
        own = _COMPARE_RE.search(first)
        return first[:own.start()] if own else None
    if kind == "shared":  # "Picric acid must be kept wet and must not be moved": the subject
        aux = _AUX_RE.search(first, len(lead))
        return first[:aux.start()] if aux else None
    if kind == "only":  # "may be dispensed only in the hood and only when no hot plate is on": the verb
        own = re.search(r"\bonly\b", first[len(lead):], re.I)
        return first[:len(lead) + own.start()] if own else None
    if kind == "ellipsis":  # "Wear gloves at all times, and a face shield when ...": the verb
        verb = _VERB_START_RE.match(first, len(lead))
        # only after a first conjunct with its own scope; else the object ends a list the condition governs
        own_scope = comma and _OWN_SCOPE_RE.search(first)
        return first[:verb.end()] + " " if verb and verb_led and own_scope else None
    if kind == "verb" and not verb_led:
        return None  # "must be stored in glass and never near bases": the verb phrase needs the subject
    return lead


def _sentence(prefix: str, body: str, end: str) -> str:
    text = (prefix + body).strip().rstrip(".;,") + end
    return text[:1].upper() + text[1:]


def requirement_parts(s: str, share_tail: bool = True) -> list[tuple[str, str]]:
    """`(conjunct, the sentence stating it alone)` for each requirement conjunct of `s`, or []
    when `s` states one requirement (or its conjuncts could not be told apart). Without
    `share_tail` a closing condition stays with the last conjunct only (the stricter reading)."""
    cuts = _splits(s)
    if not cuts or len(cuts) >= _MAX_PARTS:
        return []
    body = s.rstrip()
    end = body[-1] if body and body[-1] in ".!?" else "."
    body = body.rstrip(".!?")
    lead = _LEAD_RE.match(body)
    lead_text = lead.group(0) if lead else ""
    tail_m = _TAIL_RE.search(body, cuts[-1][1])
    # an elliptical object's condition is its own ("and a face shield when handling more than 1 L")
    tail = tail_m.group(0) if tail_m and share_tail and cuts[-1][2] != "ellipsis" else ""
    first = body[:cuts[0][0]]
    verb_led = bool(_VERB_START_RE.match(first[len(lead_text):]))
    parts = [(first, _sentence(first, tail, end))]
    for j, (_, start, kind) in enumerate(cuts):
        stop = cuts[j + 1][0] if j + 1 < len(cuts) else len(body)
        conj = body[start:stop]
        prefix = _prefix(kind, first, lead_text, verb_led, body[cuts[j][0]] == ",")
        if prefix is None:
            continue
        parts.append((conj, _sentence(prefix, conj + ("" if j + 1 == len(cuts) else tail), end)))
    return parts if len(parts) >= 2 else []
