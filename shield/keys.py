"""What a monitor's meaning depends on besides the state: the action key (tag, device, zone)."""

from __future__ import annotations

from ir.enums import ActionTag
from shield.action import SemanticAction
from shield.effects import ZONE_TAGS, Update, updates_for

ActionKey = tuple[ActionTag, str | None, str | None]
"""(tag, equipment, target zone): a meaning, its closure, plan and repair are cached per key."""


def action_key(action: SemanticAction) -> ActionKey:
    """The key of an action: its tag, device and (for the tags that move to one) target zone."""
    zone = action.zone if action.tag in ZONE_TAGS else None
    return action.tag, action.equipment, zone


def post_updates(tag: ActionTag, equipment: str | None = None, zone: str | None = None) -> list[Update]:
    """The required updates of an action with this tag, device and target zone (the step it
    completes is left out: an action is not credited with its own step)."""
    try:
        ups = updates_for(tag, equipment, zone=zone)
    except ValueError:
        ups = updates_for(tag, zone=zone)
    return [u for u in ups if u.required]
