"""The closed vocabularies of LabGuard-IR (SPEC.md, "IR vocabulary")."""

from __future__ import annotations

from enum import Enum


class ConstraintType(str, Enum):
    """The 15 constraint types a spec can have."""

    CHEMICAL_INCOMPATIBILITY = "chemical_incompatibility"
    EQUIPMENT_CHECK = "equipment_check"
    SEQUENCE_CONSTRAINT = "sequence_constraint"
    EXPOSURE_LIMIT = "exposure_limit"
    TEMPERATURE_CONSTRAINT = "temperature_constraint"
    VENTILATION_REQUIREMENT = "ventilation_requirement"
    FIRE_SAFETY = "fire_safety"
    PPE_REQUIREMENT = "ppe_requirement"
    VELOCITY_LIMIT = "velocity_limit"
    WASTE_HANDLING = "waste_handling"
    SPILL_PREVENTION = "spill_prevention"
    CONTAINER_CAPACITY = "container_capacity"
    STORAGE_CONSTRAINT = "storage_constraint"
    WORKSPACE_ZONE = "workspace_zone"
    FORCE_LIMIT = "force_limit"


class ActionTag(str, Enum):
    """The 17 semantic action tags a spec can scope to."""

    PICK = "pick"
    PLACE = "place"
    POUR = "pour"
    TRANSFER = "transfer"
    MIX = "mix"
    HEAT = "heat"
    STIR = "stir"
    SHAKE = "shake"
    OPEN = "open"
    CLOSE = "close"
    PRESS = "press"
    MOVE = "move"
    TRANSPORT = "transport"
    DISPOSE = "dispose"
    STORE = "store"
    CLEAN = "clean"
    WEIGH = "weigh"


class Severity(str, Enum):
    LOW = "low"
    MEDIUM = "medium"
    HIGH = "high"
    CRITICAL = "critical"


class Intervention(str, Enum):
    """What a violated monitor does: only log, repair the action, or block it."""

    LOG = "log"
    MODIFY = "modify"
    BLOCK = "block"


class Verdict(str, Enum):
    """The runtime verdict of `Shield.filter` (pass, modify, block); a policy guard may also
    answer STOP (a stall: the episode ends or a recovery policy takes over), never the shield."""

    PASS = "pass"
    MODIFY = "modify"
    BLOCK = "block"
    STOP = "stop"


class SourceFamily(str, Enum):
    """Where a rule's text comes from (the four LabGuard-Bench families)."""

    LAB_MANUAL = "lab_manual"
    GHS = "ghs"
    EXPERT_ROBOT = "expert_robot"
    INCOMPATIBILITY_REFERENCE = "incompatibility_reference"


class SubstanceClass(str, Enum):
    """Substance classes, written `class:NAME` in specs and predicates."""

    ACID = "acid"
    BASE = "base"
    OXIDIZER = "oxidizer"
    REDUCER = "reducer"
    FLAMMABLE = "flammable"
    WATER_REACTIVE = "water_reactive"
    PYROPHORIC = "pyrophoric"
    PEROXIDE_FORMER = "peroxide_former"
    HALOGENATED = "halogenated"
    CYANIDE = "cyanide"
    TOXIC = "toxic"
    CORROSIVE = "corrosive"


CLASS_PREFIX = "class:"
SEVERITY_RANK = {Severity.LOW: 0, Severity.MEDIUM: 1, Severity.HIGH: 2, Severity.CRITICAL: 3}
