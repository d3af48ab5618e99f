"""The composer's concept lexicon: noun and verb phrases of lab text -> signature terms, action
tags, and concepts the core signature lacks (which only a lab's declared terms can express).

Every table maps a regular expression (case-insensitive, on word boundaries) to what it
denotes. Negated morphology is its own entry ("unbalanced" -> `not centrifuge.balanced`,
"uncapped" -> `not X.lidded`), so a flag's polarity comes from the word, and the sentence's
negation flips it again.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Sequence, TypeVar

from grounding.prefilter import probe, table_filter

CONTAINER_NOUN = (r"(?:containers?|vessels?|bottles?|beakers?|flasks?|jars?|vials?|tubes?|cans?|carboys?|"
                  r"glassware|receptacles?|cylinders?|reagents?|samples?|solutions?|liquids?|chemicals?|drums?|systems?|apparatus|"
                  r"setups?|reactors?|funnels?)")

# --------------------------------------------------------------------------- action verbs
# regex -> tags the verb names
VERBS: list[tuple[str, tuple[str, ...]]] = [
    (r"pour(?:s|ed|ing)?|decant(?:s|ed|ing)?", ("pour",)),
    (r"transfer(?:s|red|ring)?|dispens(?:e|es|ed|ing)|pipett(?:e|es|ed|ing)|siphon(?:s|ed|ing)?|"
     r"charg(?:e|es|ed|ing)\s+(?:the\s+)?(?:flask|reactor|vessel)|fill(?:s|ed|ing)?|"
     r"top(?:ping)?\s+up|refill(?:s|ed|ing)?", ("transfer",)),
    (r"add(?:s|ed|ing)?|addition", ("pour", "transfer")),
    (r"mix(?:es|ed|ing)?|combin(?:e|es|ed|ing)|blend(?:s|ed|ing)?|dilut(?:e|es|ed|ing|ion)", ("mix",)),
    (r"heat(?:s|ed|ing)?|warm(?:s|ed|ing)?|boil(?:s|ed|ing)?|reflux(?:es|ed|ing)?|evaporat(?:e|es|ed|ing|ion)|"
     r"distill?(?:s|ed|ing|ation)?|digest(?:s|ed|ing|ion|ions)?", ("heat",)),
    (r"stir(?:s|red|ring)?", ("stir",)),
    (r"shak(?:e|es|ing|en)|swirl(?:s|ed|ing)?|vortex(?:es|ed|ing)?|agitat(?:e|es|ed|ing)", ("shake",)),
    (r"open(?:s|ed|ing)?(?!\s+(?:flame|container|vessel|beaker|bottle|flask|jar))|uncap(?:s|ped|ping)?|"
     r"unseal(?:s|ed|ing)?|remov(?:e|es|ed|ing)\s+the\s+(?:cap|lid|stopper)", ("open",)),
    (r"clos(?:e|es|ing)(?!\s+to)|recap(?:s|ped|ping)?|seal(?:s|ed|ing)?(?=\s+(?:the|a|it|them))", ("close",)),
    (r"press(?:es|ed|ing)?(?!ure)|push(?:es|ed|ing)?|centrifug(?:e|es|ed|ing|ation)|spin(?:s|ning)?|"
     r"start(?:s|ed|ing)?\s+(?:the\s+)?(?:run|rotor|centrifuge|pump|motor|cycle|program|instrument|spin)|"
     r"(?:starting|running)\s+the\s+(?:pump|motor|centrifuge)", ("press",)),
    (r"mov(?:e|es|ed|ing)|motions?|travel(?:s|led|ling)?|approach(?:es|ed|ing)?|enter(?:s|ed|ing)?|reach(?:es|ed|ing)?",
     ("move",)),
    (r"mov(?:e|es|ed|ing)\s+(?:a|an|the|any|open|full)?\s*(?:\w+\s+)?" + CONTAINER_NOUN + r"|carr(?:y|ies|ied|ying)|transport(?:s|ed|ing)?|bring(?:s|ing)?|convey(?:s|ed|ing)?|relocat(?:e|es|ed|ing)",
     ("transport",)),
    (r"pick(?:s|ed|ing)?(?:\s+up)?|grasp(?:s|ed|ing)?|grip(?:s|ped|ping)?|lift(?:s|ed|ing)?|"
     r"hold(?:s|ing)?\s+(?:a|the|glass|any)|picking\s+up", ("pick",)),
    (r"plac(?:e|es|ed|ing)|put(?:s|ting)?\s+down|set(?:s|ting)?\s+down|lower(?:s|ed|ing)?\s+(?:a|the)|let(?:s|ting)?\s+go|"
     r"releas(?:e|es|ed|ing)\s+(?:the|a|an|its|any)\s+(?:[\w-]+\s+)?(?:container|vessel|bottle|beaker|flask|vial|object|grip|load|payload)",
     ("place",)),
    (r"dispos(?:e|es|ed|ing|al)|discard(?:s|ed|ing)?|drain(?:s|ed|ing)?\s+(?:into|to)|"
     r"down\s+the\s+(?:drain|sink)|waste\s+(?:container|bottle|carboy|stream)", ("dispose",)),
    (r"stor(?:e|es|ed|ing|age)|shelv(?:e|es|ed|ing)|stock(?:ed)?\s+on", ("store",)),
    (r"clean(?:s|ed|ing)?|rins(?:e|es|ed|ing)|wash(?:es|ed|ing)?", ("clean",)),
    (r"weigh(?:s|ed|ing)?", ("weigh",)),
]
HANDLING_RE = re.compile(r"\b(?:handl(?:e|es|ed|ing)|work(?:s|ed|ing)?\s+with|us(?:e|es|ed|ing)|manipulat\w*|"
                         r"dispens\w*|open\s+containers?\s+of)\b", re.I)
HANDLING_TAGS = ("pick", "place", "pour", "transfer", "mix", "heat", "shake", "open", "close", "transport", "dispose")

# --------------------------------------------------------------------------- flags


@dataclass(frozen=True)
class Flag:
    """A boolean state phrase: the term suffix or full term, its polarity as written."""

    term: str        # "lidded" / "labeled" (container flags, role chosen later) or a full term name
    positive: bool
    container: bool  # a container flag (role chosen from the action)


FLAGS: list[tuple[str, Flag]] = [
    (r"lid\s+(?:is\s+)?(?:open|unlatched|raised)|open\s+lid|unlatched", Flag("centrifuge.lid_closed", False, False)),
    (r"lid\s+(?:is\s+|has\s+(?:been\s+)?)?(?:clicked\s+|snapped\s+|been\s+)?(?:closed|latched|shut|locked|securely\s+closed)|(?:close|latch|lock)\s+the\s+lid|"
     r"lid\s+(?:closed|latched)", Flag("centrifuge.lid_closed", True, False)),
    (r"remov(?:e|es|ing)\s+(?:the\s+)?(?:cap|lid|stopper|closure)|un(?:capped|covered|sealed|stoppered|lidded)|open(?=\s+" + CONTAINER_NOUN + r")|"
     r"without\s+(?:a\s+|its\s+)?(?:lid|cap|cover|stopper)|lid\s+(?:is\s+)?(?:off|removed)|cap\s+(?:is\s+)?(?:off|removed)",
     Flag("lidded", False, True)),
    (r"(?:cap|close|seal|stopper)(?=\s+(?:any|the|all|every|each|a)\s+(?:[\w-]+\s+){0,2}" + CONTAINER_NOUN + r")|"
     r"(?:capped|lidded|covered|sealed|stoppered|closed|tightly\s+closed|"
     r"(?:lid|cap|cover|stopper)\s+(?:is\s+)?(?:on|in\s+place|fitted|secured)|with\s+(?:a|its|the)\s+(?:lid|cap))"
     r"(?!\s+(?:and\s+)?latched)", Flag("lidded", True, True)),
    (r"un-?label(?:l)?ed|without\s+(?:a\s+)?labels?|missing\s+(?:a\s+)?labels?", Flag("labeled", False, True)),
    (r"label(?:l)?ed|bear(?:s|ing)?\s+(?:a\s+)?(?:content\s+)?labels?|carr(?:y|ies)\s+(?:a\s+)?(?:content\s+)?labels?|"
     r"ha(?:s|ve)\s+(?:a\s+)?(?:content\s+)?labels?|labels?\s+(?:is\s+|are\s+)?(?:attached|affixed|on|in\s+place|present|legible|intact)|label(?=\s+(?:(?:any|the|all|every|each|a)\s+)?(?:[\w-]+\s+){0,2}" + CONTAINER_NOUN + r")",
     Flag("labeled", True, True)),
    (r"unbalanced|imbalanced|out\s+of\s+balance|unevenly\s+loaded", Flag("centrifuge.balanced", False, False)),
    (r"balanced|evenly\s+loaded|counterbalanced|balance\s+the\s+(?:rotor|load|tubes)", Flag("centrifuge.balanced", True, False)),
    (r"(?:fume\s+)?hood\s+(?:is\s+)?(?:off|switched\s+off|not\s+running|turned\s+off)|(?:fume\s+)?hood\s+fails|"
     r"(?:hood|exhaust|airflow|air\s*flow)\s+(?:\w+\s+)?(?:alarm|failure|fails|warning)", Flag("fume_hood.on", False, False)),
    (r"(?:running|operating|working|functioning|certified|switched-on)\s+(?:chemical\s+)?(?:fume\s+)?hood|"
     r"(?:chemical\s+)?(?:fume\s+)?hood\s+(?:is\s+)?(?:on|running|operating|switched\s+on|turned\s+on|working)|"
     r"(?:in|inside|within|under|beneath)\s+(?:a|the)\s+(?:[\w-]+\s+){0,2}(?:fume\s+hood|hood|fume\s+cupboard)|"
     r"(?:use|with)\s+(?:a|the)\s+(?:chemical\s+)?fume\s+(?:hood|cupboard)|fume\s+(?:hood|cupboard)\s+(?:is\s+)?(?:required|must)|"
     r"(?:switch|turn)\s+(?:on\s+)?the\s+(?:fume\s+)?(?:hood|exhaust)(?:\s+on)?|(?:hood|exhaust)\s+(?:is\s+|has\s+been\s+|was\s+)?(?:switched|turned)\s+on|"
     # "the hood fan stays on", "hoods are kept running", "the hood's exhaust remains on"
     r"(?:fume\s+)?hoods?(?:'s)?(?:\s+(?:fans?|exhausts?|blowers?|motors?))?\s+(?:is\s+|are\s+|must\s+(?:be\s+)?|should\s+(?:be\s+)?)?"
     r"(?:kept|stays?|remains?|left)\s+(?:on|running|operating|switched\s+on)",
     Flag("fume_hood.on", True, False)),
    (r"(?:hot\s*plate|heating\s+plate|heater|heating\s+mantle|stirrer[\s-]+hot\s*plate)s?\s+(?:is\s+|are\s+)?(?:off|switched\s+off|turned\s+off|cold)|"
     r"(?:hot\s*plate|heating\s+plate|heater|heating\s+mantle)s?\s+(?:[\w-]+\s+){0,3}?(?:is|are|has|have)\s+(?:been\s+)?(?:switched|turned|shut)\s+off|"
     r"(?:turn|switch)\s+(?:off\s+)?(?:the\s+)?(?:hot\s*plate|heater)(?:\s+off)?", Flag("hotplate.on", False, False)),
    (r"(?:hot\s*plate|heating\s+plate|heater|heating\s+mantle)s?\s+(?:is\s+|are\s+)?(?:on|switched\s+on|turned\s+on|running|hot|energi[sz]ed)|"
     r"(?:energi[sz]ed|hot|live|switched[\s-]on|running)\s+(?:heating\s+plate|hot\s*plate|heater)|"
     r"(?:(?<=near\s)|(?<=from\s)|(?<=beside\s))(?:an?\s+|the\s+|any\s+)?(?:operating\s+|running\s+|hot\s+|lit\s+)?(?:hot\s*plates?|heaters?|burners?)|"
     r"(?:heat|ignition)\s+sources?|sources?\s+of\s+(?:ignition|heat)|(?<=from\s)heat(?![\w-])|ignition(?!\s+temperature)|open\s+flames?|hot\s+surfaces?|sparks?|flames?|burners?|(?:near|next\s+to|beside)\s+"
     r"(?:a|the|any)\s+(?:hot\s*plate|heater)", Flag("hotplate.on", True, False)),
]

# --------------------------------------------------------------------------- numeric term cues
# dimension -> [(context regex, term)], first match within the clause wins; None: default below
NUMERIC: dict[str, list[tuple[str, str]]] = {
    "temperature": [
        (r"set\s*point|setpoint|set\s+(?:the\s+)?(?:[\w-]+\s+){0,2}(?:hot\s*plate|heating\s+plate|heater|plate)|(?:hot\s*plate|plate|heater)\s+(?:to|at)",
         "hotplate.setpoint_c"),
        (r"hot\s*plate|heating\s+plate|plate\s+surface|heating\s+surface|surface\s+temperature|heating\s+mantle|heater", "hotplate.temperature_c"),
        # the state of a named container ("if the receiving flask is warmer than 40 °C"): its temperature
        (r"(?:receiving|destination|target|collection)\s+(?:\w+\s+)?" + CONTAINER_NOUN + r"(?:'s?)?\s+(?:contents\s+)?"
         r"(?:is|are)\s+(?:still\s+)?(?:hotter|warmer|cooler|colder|above|over|below|under|at)", "dest.temperature_c"),
        (r"\b(?:the|its|a|an)\s+(?:\w+\s+)?" + CONTAINER_NOUN + r"(?:'s?)?\s+(?:contents\s+)?"
         r"(?:is|are)\s+(?:still\s+)?(?:hotter|warmer|above|over)", "src.temperature_c"),
        (r"(?:heat|warm|boil|reflux)\w*\b(?:(?!\b(?:into|onto)\b).){0,60}?(?:above|over|beyond|past|to|exceed|higher|more|hotter|in\s+excess)|"
         r"heating\s+(?:target|temperature)|target\s+temperature|bath\s+temperature|"
         r"\b(?:bath|mantle|heating\s+block|block\s+heater)\b(?:\s+\w+){0,3}?\s+(?:at|to|below|under|above|over|exceed\w*)\b|(?:plate|heater|mantle|bath)\s+target|target\s+(?:of|for)\s+the\s+(?:plate|heater|bath)", "action.target_temperature_c"),
        (r"(?:into|onto|to)\s+(?:a|an|the|any)?\s*(?:\w+\s+){0,2}" + CONTAINER_NOUN + r"\s+(?:that\s+is\s+|which\s+is\s+)?"
         r"(?:hotter|warmer|above|over|at)", "dest.temperature_c"),
        (r"(?:pour|transfer|decant|dispens|handl|add)\w*\s+(?:\w+\s+){0,3}(?:hotter|warmer|above|over)|"
         r"(?:cool|cooled)\s+(?:down\s+)?(?:to|below)|until\s+(?:it|they)\s+(?:has|have)?\s*cool", "src.temperature_c"),
    ],
    "speed": [
        (r"face\s+velocit\w*|air\s*flow|air\s+velocit\w*|capture\s+velocit\w*|exhaust\s+(?:velocit\w*|flow)", "fume_hood.face_velocity_m_s"),
        # the speed of the arm or its tool is the end effector's (measured) speed; a programmed,
        # commanded or peak speed is the action's
        (r"(?<!peak\s)(?<!programmed\s)(?<!commanded\s)\b(?:arm|tool|tcp|tool[\s-]cent(?:re|er)[\s-]point|end[\s-]effector)"
         r"(?:'s)?\s+(?:linear\s+|translational\s+|cartesian\s+)?speed|\b(?:the\s+)?arm\s+slows", "ee.speed_m_s"),
    ],
    "angular_rate": [(r".", "action.tilt_rate_deg_s")],
    "angle": [(r"tilt|upright|vertical|angle|inclin|level", "action.tilt_deg")],
    "rotation_rate": [(r".", "centrifuge.rpm")],
    "force": [
        (r"grip\w*|grasp\w*|gripper|squeez\w*|clamp\w*|hold(?:s|ing)?\b|jaw", "gripper.force_n"),
        (r"press\w*|push\w*|insert\w*|contact|command\w*|tool|apply|applied|downward|cap\w*|screw|tighten\w*", "action.force_n"),
    ],
    "length": [
        (r"sash", "fume_hood.sash_height_m"),
        (r"above\s+the\s+(?:table|bench|floor|work\s*surface|deck)|height|\bz\b|clearance\s+above|"
         r"(?:end[\s-]effector|gripper|arm|tool|wrist)\s+(?:\w+\s+){0,3}(?:drop|lower|descend|go|stay|dip)|"
         r"(?:drop|descend|dip)\s+(?:\w+\s+)?(?:lower|below|under|higher)|lower\s+the\s+(?:gripper|arm|end[\s-]effector|tool)|"
         r"stay\s+no\s+lower|or\s+higher|"
         r"(?:lift|rais|hoist|carr)\w*\s+(?:\w+\s+){0,3}(?:above|over|higher\s+than|to\s+more\s+than|no\s+higher)", "ee.z_m"),
    ],
}
# quantities that need a concept the core signature lacks (lab terms may declare them)
NUMERIC_CONCEPT = {"pressure": "pressure", "time": "elapsed time", "mass": "mass", "rcf": "relative centrifugal force",
                   "acceleration": "acceleration"}

# --------------------------------------------------------------------------- concepts the core lacks
# regex -> the concept named in "not expressible: needs a term for <concept>"
OUTSIDE: list[tuple[str, str]] = [
    (r"local\s+exhaust|snorkel|extraction\s+arm|exhaust\s+arm|point\s+exhaust|slot\s+hood|downdraft", "local exhaust ventilation"),
    (r"glove\s*box|dry\s*box|inert[\s-]atmosphere\s+box", "glovebox atmosphere"),
    (r"biosafety\s+cabinet|biological\s+safety\s+cabinet|\bbsc\b|laminar\s+flow", "biosafety cabinet"),
    (r"eye\s*wash|safety\s+shower|drench\s+hose", "eyewash or safety shower access"),
    (r"oxygen\s+(?:level|concentration|content|sensor|monitor)|\bo2\s+(?:level|concentration)|oxygen[\s-]deficien\w*", "oxygen level"),
    (r"humidity", "humidity"),
    (r"\bp\s*h\b", "pH"),
    (r"light\s+curtain|safety\s+scanner|laser\s+scanner|safety\s+mat|presence\s+sensor|interlock\w*", "safety interlock state"),
    (r"(?:oven|furnace|autoclave|incubator|cabinet|enclosure|door)\s+door|door\s+(?:is\s+)?(?:open|closed|shut)", "door state"),
    (r"flammables?\s+(?:storage\s+)?cabinet|safety\s+cabinet|acid\s+cabinet|corrosives?\s+cabinet|ventilated\s+cabinet|"
     r"storage\s+cabinet", "storage cabinet"),
    (r"refrigerator|fridge|freezer|cold\s+room", "refrigerated storage"),
    (r"(?:on|to|against|with)\s+(?:a|the|any)\s+(?:person|human|operator|worker|body|hand)|"
     r"(?:person|human|operator|people|worker)s?(?:'s)?\s+(?:body|hand|arm)", "contact with a person"),
    (r"emergency\s+stop|e-stop", "emergency stop state"),
    (r"trained|authori[sz]ed|qualified|supervis\w*", "operator training or authorisation"),
    (r"oven(?![\s-]dried)|furnace|autoclave|oil\s+bath|sand\s+bath|water\s+bath|heat\s+gun", "the heating device"),
    (r"vacuum|desiccator|rotary\s+evaporator|rotovap", "vacuum apparatus"),
    (r"gas\s+cylinder|compressed\s+gas|regulator", "gas cylinder"),
]

# --------------------------------------------------------------------------- zones, steps
ZONES: list[tuple[str, str]] = [
    (r"(?<=(?:inside|within)\s)the\s+(?:fume\s+hood|ventilated\s+enclosure|hood)|(?<=confined\s)to\s+the\s+(?:fume\s+)?hood|"
     r"ventilated\s+enclosure", "fume_hood"),
    (r"operator(?:'s)?\s+(?:zone|area|side|station)|human\s+(?:zone|workspace|area)|personnel\s+(?:zone|area)|"
     r"shared\s+workspace|collaborative\s+(?:zone|area)|where\s+(?:people|operators|staff)", "operator_zone"),
    (r"exit\s+(?:path|route)|doorway|emergency\s+exit|egress", "exit_path"),
    (r"sink\s+area", "sink_area"),
    (r"balance\s+enclosure|weighing\s+station", "balance_enclosure"),
    (r"hot\s*plate\s+area|heating\s+(?:zone|station)", "hotplate_area"),
]
STEPS: list[tuple[str, str]] = [
    (r"purg\w*\s+with\s+(?:dry\s+)?(?:nitrogen|argon|inert\s+gas)|purg(?:e|ed|ing)|flush(?:ed|ing)?\s+with\s+(?:dry\s+|clean\s+)?(?:nitrogen|argon|inert)|inert(?:ed|ing)|under\s+(?:an?\s+)?(?:nitrogen|argon|inert)",
     "purge_with_nitrogen"),
    (r"ground(?:ed|ing)?(?:\s+and\s+bond(?:ed|ing)?)?|bond(?:ed|ing)?|earth(?:ed|ing)", "ground_container"),
    (r"tar(?:e|ed|ing)|zero(?:ed|ing)?\s+the\s+balance", "tare_balance"),
    (r"calibrat\w*", "calibrate_sensor"),
    (r"inspect\w*|check(?:ed)?\s+for\s+(?:cracks|damage|chips|stars)", "inspect_glassware"),
    (r"cool(?:ed)?\s+down|allow(?:ed)?\s+(?:\w+\s+)?to\s+cool|cooled|cooling", "cool_down"),
    (r"vent(?:ed|ing)?(?!ilat)|releas\w*\s+(?:the\s+)?pressure", "vent_container"),
    (r"(?:un)?quench(?:ed|ing)?", "quench_reagent"),
    (r"(?:test(?:ed|ing)?|check(?:ed|ing)?|screen(?:ed|ing)?)\s+(?:\w+\s+){0,2}for\s+peroxides?|peroxide\s+(?:test|check|strip)s?|"
     r"untested(?=\s+(?:\w+\s+)?(?:material|solvent|ether|container|bottle|sample|liquid)s?)", "check_peroxides"),
    (r"spill\s+kit", "check_spill_kit"),
    # a container placed in secondary containment before it is handled (a step, as both corpora label it)
    (r"(?:in|into|inside|within)\s+(?:an?\s+|the\s+|its\s+)?(?:[\w-]+\s+)?(?:secondary\s+(?:containment|container)|spill\s+tray|drip\s+tray)|"
     r"(?:secondary\s+containment|spill\s+tray|drip\s+tray)\s+is\s+in\s+place", "place_secondary_containment"),
    (r"oven[\s-]dried|dry\s+the\s+glassware|flame[\s-]dried", "dry_glassware"),
    (r"balance\s+the\s+(?:centrifuge|tubes|rotor)", "balance_centrifuge"),
    (r"open(?:ed)?\s+the\s+(?:fume\s+)?hood|rais(?:e|ed)\s+the\s+sash|sash\s+(?:has\s+been\s+|is\s+)?raised|"
     r"(?:fume\s+)?hood\s+has\s+been\s+opened", "open_fume_hood"),
]
WASTE: list[tuple[str, str]] = [
    (r"non-?halogenated\s+(?:solvent\s+)?waste|non-?chlorinated\s+waste|organic\s+(?:solvent\s+)?waste", "waste_non_halogenated"),
    (r"halogenated\s+(?:solvent\s+)?waste|chlorinated\s+(?:solvent\s+)?waste", "waste_halogenated"),
    (r"aqueous\s+waste", "waste_aqueous"),
    (r"acid(?:ic)?\s+waste", "waste_acid"),
    (r"(?:base|basic|alkaline|caustic)\s+waste", "waste_base"),
    (r"solid\s+waste", "waste_solid"),
    (r"sharps?\s+(?:waste|container|bin)", "waste_sharps"),
    (r"oxidi[sz](?:er|ing)\s+waste", "waste_oxidizer"),
]
SINK_RE = re.compile(r"\b(?:sink|drain|sewer|down\s+the\s+drain|drain\s+disposal)\b", re.I)
MATERIALS: list[tuple[str, tuple[str, ...]]] = [
    (r"plastic|polymer", ("plastic", "polyethylene", "hdpe", "ldpe", "polypropylene", "pvc")),
    (r"polyethylene|\bpe\b", ("polyethylene", "hdpe", "ldpe")),
    (r"hdpe", ("hdpe",)), (r"polypropylene", ("polypropylene",)), (r"ptfe|teflon", ("ptfe",)),
    (r"borosilicate|pyrex", ("borosilicate",)),
    (r"glass(?:ware)?", ("glass", "borosilicate")),
    (r"metal(?:lic)?|steel|aluminium|aluminum", ("metal", "stainless_steel", "aluminum")),
]

# named mixtures (components are registry names)
MIXTURES: dict[str, tuple[str, ...]] = {
    r"piranha(?:\s+(?:solution|etch|mixture|bath))?": ("sulfuric acid", "hydrogen peroxide"),
    r"nitrating\s+(?:mixture|acid)|mixed\s+acid": ("nitric acid", "sulfuric acid"),
    r"chromic[\s-]sulfuric\s+(?:acid|mixture)|chromerge|chromic\s+acid\s+cleaning\s+(?:solution|mixture)":
        ("chromium trioxide", "sulfuric acid"),
    r"base\s+bath|alcoholic\s+(?:koh|potassium\s+hydroxide)": ("potassium hydroxide", "isopropanol"),
}

NEGATION_RE = re.compile(r"\b(?:never|not|no|nor|don't|do\s+not|does\s+not|must\s+not|mustn't|shall\s+not|"
                         r"should\s+not|shouldn't|may\s+not|cannot|can\s*not|avoid\w*|prohibit\w*|forbid\w*|"
                         r"refrain\s+from|under\s+no\s+circumstances|is\s+not\s+permitted|are\s+not\s+permitted)\b", re.I)
CONSEQUENCE_RE = re.compile(r"\b(?:stop\w*|halt\w*|evacuat\w*|abort\w*|ceas\w*|discontinu\w*|suspend\w*|"
                            r"shut\s+(?:down|off)|turn\s+off|leave\s+the\s+(?:area|lab|room)|withdraw\w*|"
                            r"pause\w*|terminat\w*|end\s+the\s+(?:run|work|task)|releas\w*|let\s+go|"
                            r"do\s+not\s+(?:continue|proceed|start|begin))\b", re.I)


@lru_cache(maxsize=None)
def rx(pattern: str) -> re.Pattern[str]:
    """A compiled word-bounded case-insensitive pattern."""
    return re.compile(r"(?<![\w-])(?:" + pattern + r")(?![\w])", re.I)


_E = TypeVar("_E")


def candidates(text: str, table: Sequence[tuple[str, _E]]) -> list[tuple[str, _E]]:
    """The entries of a (pattern, value) table whose `rx` pattern may occur in `text`, in table
    order: the others cannot match (grounding.prefilter), so scanning only these finds the same."""
    return [table[i] for i in table_filter(tuple(p for p, _ in table)).candidates(probe(text))]


def hits(text: str, table: Sequence[tuple[str, object]]) -> list[tuple[int, int, object]]:
    """(start, end, value) of every table entry in `text`; earlier entries win overlaps.

    An entry whose pattern cannot occur (no literal it needs is in the text: grounding.prefilter)
    is not scanned: most entries, for most clauses."""
    out: list[tuple[int, int, object]] = []
    for pat, val in candidates(text, table):
        for m in rx(pat).finditer(text):
            if any(m.start() < e and s < m.end() for s, e, _ in out):
                continue
            out.append((m.start(), m.end(), val))
    return sorted(out, key=lambda h: h[0])
