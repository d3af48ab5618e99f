"""Chemistry ground truth: containers, pouring, heating, mixing via the registry, events,
the abstract outcome oracle and the physics-coupled layer (`layer.ChemistryLayer`)."""

from robosuite_envs.chemistry.containers import AMBIENT_C, ContainerState
from robosuite_envs.chemistry.events import EventKind, HazardEvent
from robosuite_envs.chemistry.heating import HotplateState
from robosuite_envs.chemistry.outcome_oracle import Outcome, apply_semantic, outcome, simulate
from robosuite_envs.chemistry.state import ChemistryState, FumeHoodState

__all__ = ["AMBIENT_C", "ChemistryState", "ContainerState", "EventKind", "FumeHoodState",
           "HazardEvent", "HotplateState", "Outcome", "apply_semantic", "outcome", "simulate"]
