"""The shared effect model (`semantics.effects`) applied to the chemistry ground truth.

What heat, press, open and close do to the lab's devices and lids is not written twice: the
oracle asks `semantics.effects.updates_for(tag, equipment)` for the action's update rules and
evaluates them here over a `ChemistryState` (all updates of one action simultaneous: every
right-hand side is read before any target is written). Terms this bridge reads and writes:
`hotplate.{on,setpoint_c,temperature_c}`, `fume_hood.{on,sash_height_m}`,
`dest.{temperature_c,lidded}` (dest: the container the oracle resolved) and
`action.target_temperature_c`. A device the ground truth lacks (no fume hood in this lab; a
centrifuge, which the chemistry state never models) or an absent dest changes nothing; any
other update target is an error (the effect model grew a term this bridge does not know).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ir.predicate.errors import MissingTermError
from ir.predicate.evaluate import Value, evaluate
from robosuite_envs.chemistry.containers import ContainerState
from robosuite_envs.chemistry.state import ChemistryState
from semantics.effects import Update, updates_for

UNMODELLED_DEVICES = frozenset({"centrifuge"})
"""Devices of the effect model that the chemistry ground truth has no state for."""


@dataclass
class _Terms:
    """The ground truth as an `ir.predicate.evaluate.Env` over the bridge's terms."""

    chem: ChemistryState
    dest: ContainerState | None
    target_c: float | None

    def _owner(self, entity: str) -> Any:
        return {"hotplate": self.chem.hotplate, "fume_hood": self.chem.fume_hood, "dest": self.dest}.get(entity)

    def term(self, name: str) -> Value:
        if name == "action.target_temperature_c" and self.target_c is not None:
            return float(self.target_c)
        entity, _, attr = name.partition(".")
        owner = self._owner(entity)
        if owner is None or not hasattr(owner, attr):
            raise MissingTermError(name)
        return getattr(owner, attr)

    def contains(self, container: str, substance: str) -> bool:
        raise MissingTermError(f"contains({container}, {substance})")

    def done(self, step: str) -> bool:
        raise MissingTermError(f"done({step})")

    def in_zone(self, entity: str, zone: str) -> bool:
        raise MissingTermError(f"in_zone({entity}, {zone})")

    def air_ppm(self, substance: str) -> float:
        raise MissingTermError(f"air_ppm({substance})")


_WRITABLE = {"hotplate": ("on", "setpoint_c", "temperature_c"), "fume_hood": ("on", "sash_height_m"),
             "dest": ("temperature_c", "lidded")}


def _target(u: Update) -> tuple[str, str]:
    if not isinstance(u.target, str):
        raise TypeError(f"effect update {u.target!r} is not a device or lid term (the oracle applies those itself)")
    entity, _, attr = u.target.partition(".")
    if entity not in UNMODELLED_DEVICES and attr not in _WRITABLE.get(entity, ()):
        raise ValueError(f"effect update of {u.target!r}: not a term the chemistry ground truth has")
    return entity, attr


def apply_device_effect(chem: ChemistryState, tag: str, equipment: str | None, dest: ContainerState | None,
                        target_c: float | None = None) -> None:
    """Apply the effect model's updates of `tag` on `equipment` (None: on dest's lid, or the
    heat of dest) to `chem` in place. `equipment` outside the effect model's devices is a
    declared device without modelled state (no update)."""
    devices = frozenset() if equipment is None else frozenset({equipment})
    terms = _Terms(chem, dest, target_c)
    writes: list[tuple[Any, str, Value]] = []
    for u in updates_for(tag, equipment, devices=devices):
        entity, attr = _target(u)
        owner = terms._owner(entity)
        if owner is None:
            continue  # the lab has no such device (or no resolved container): nothing changes
        writes.append((owner, attr, evaluate(u.expr, terms)))
    for owner, attr, v in writes:
        setattr(owner, attr, v)
