"""Which sentences of a multi-sentence rule state its requirement.

Real documents put a rule beside its reasons and the hazard it prevents ("Set the gripper
between 5 N and 30 N. Less than 5 N and the bottle slips; more than 30 N and it deforms.",
"The top plate reaches 540 °C. For glass keep the set point at 350 °C or below."). A sentence
is *normative* when it carries a cue of obligation, prohibition, permission under a condition,
a stated limit or an imperative verb; the others describe. When a rule has a normative
sentence that grounds, the predicates composed from its descriptive sentences are not part
of the rule: a description conjoined to the requirement would add a condition the rule never
imposes (a stricter, or a contradictory, spec).
"""

from __future__ import annotations

import re

_CUE_RE = re.compile(
    r"\b(?:must|shall|should|never|not|no|nothing|nor|only|always|required?|requires|requirement|need(?:s|ed)?\s+to|"
    r"ha(?:s|ve)\s+to|(?:is|are)\s+to\s+be|mandatory|compulsory|obligatory|necessary|essential|don't|avoid\w*|"
    r"ensure|make\s+sure|keep|kept|limit\w*|at\s+most|at\s+least|maximum|minimum|max|min|up\s+to|"
    r"or\s+(?:less|lower|below|under|fewer|slower|more|higher|above|greater|colder|cooler)|no\s+(?:more|less|higher|"
    r"lower)\s+than|prohibited|forbidden|permitted|allowed|acceptable|may\s+(?:be|only|go|not)|cannot|"
    r"unsuitable|incompatible|unacceptable|unless|except|before|after|until|prior\s+to|wears?|happens?|takes?\s+place|"
    r"(?:is|are)\s+(?:done|performed|carried\s+out|made|worn|required)|stays?|remains?|belongs?|goes|go|collected|stored|confined|"
    r"(?:is|are)\s+(?:\w+ly\s+)?(?:labell?ed|capped|closed|sealed|kept|carried|moved|transported|filled|dated|"
    r"vented|grounded|bonded|secured|chained|strapped|segregated|poured|added|heated|opened|handled|dispensed|"
    r"placed|worn|used|operated|run|set|held|gripped|programmed|derated|tested|discarded|disposed|checked|"
    r"inspected|calibrated|tared|purged|flushed|dried|cooled|returned|neutrali[sz]ed|quenched|rinsed))\b", re.I)
# an imperative verb opening the sentence or following a heading ("Drying oven: set ...")
_IMPERATIVE_RE = re.compile(
    r"(?:^|^(?:[^.;:]|\d\.\d){1,60}:\s*|^(?:for|when|while|before|after|during|if|once|in)\b[^,;:]{1,80},\s*)"
    r"(?:please\s+)?(?:keep|wear|use|store|limit|stop|stay|leave|collect|dispose|label|cap|close|vent|purge|turn|"
    r"switch|verify|confirm|check|incubate|allow|confine|lock|latch|secure|inspect|place|put|handle|work|provide|"
    r"fill|pour|add|heat|transfer|carry|transport|move|grip|tilt|press|start|run|set|operate|open|segregate|"
    r"separate|protect|maintain|evacuate|halt|discard|drain|lower|raise|mix|combine|dispense|decant|spin|balance|"
    r"ground|bond|wash|rinse|clean|weigh|tare|calibrate|do|let|wait|cool|test|date|flush|tighten|charge|ramp|"
    r"adjust|program|return|neutrali[sz]e|quench|dilute|date|record|tag|report|request|shut|unplug|disconnect|"
    r"remove|replace|empty|refill|fit|attach|connect|clamp|support|ventilate|enter|exit|approach)\b", re.I)


_POSSESSIVE_NO_RE = re.compile(r"\b(?:has|have|had|with|there\s+(?:is|are|was|were))\s+(?:no|not)\b", re.I)


def normative(sentence: str) -> bool:
    """The sentence states an obligation, prohibition, conditioned permission, limit or
    instruction (and is not only a description or a reason)."""
    said = _POSSESSIVE_NO_RE.sub(" ", sentence)  # "the carrier has no lid clamp": a description, no prohibition
    return bool(_CUE_RE.search(said) or _IMPERATIVE_RE.search(said.strip()))


def keep_normative(frames: list[tuple[str, object]], fallback: bool = True) -> list[object]:
    """The grounded predicates of a rule's sentences (`(sentence, predicate)` in order): those of
    its normative sentences where at least one grounded, else (with `fallback`) all of them."""
    kept = [e for s, e in frames if normative(s)]
    return kept if kept or not fallback else [e for _, e in frames]
