"""What a monitor's meaning depends on besides the state: the action key (tag, device, zone)."""

from __future__ import annotations

from ir.enums import ActionTag
from semantics.action import SemanticAction
from semantics.effects import ZONE_TAGS

ActionKey = tuple[ActionTag, str | None, str | None]
"""(tag, equipment, target zone): a meaning, its closure, plan and repair are cached per key."""


def action_key(action: SemanticAction) -> ActionKey:
    """The key of an action: its tag, device and (for the tags that move to one) target zone."""
    zone = action.zone if action.tag in ZONE_TAGS else None
    return action.tag, action.equipment, zone

