"""The semantic action a monitor sees: a tag from SPEC.md plus its parameters.

`src`/`dest` are container ids (roles `src`, `dest` in predicates); `equipment` names the
device an open/close/press acts on (`hotplate`, `fume_hood`, `centrifuge`); `zone` is the
target zone of a move/place/transport/store; `step` names the procedure step the action
completes (it becomes `done(step)` afterwards). `u_ref` is an optional low-level command
(e.g. joint velocities, rad/s) that the shield hands to the motion filter after the semantic
monitors pass. `tilt_deg` (an extension of SPEC.md's action JSON, docs/shield.md) is the held
container's tilt from upright after the action, deg; `drop_height_m` (likewise an extension)
how far the object a `place` lets go of falls before it rests: its base above the surface
below, m (0: resting on it). Units in the names: mL, m/s, deg/s, deg,
degC, N.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import Annotated, Any, Mapping

from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError

from ir.enums import ActionTag

NUMERIC_FIELDS = ("volume_ml", "speed_m_s", "tilt_rate_deg_s", "target_temperature_c", "force_n", "tilt_deg",
                  "drop_height_m")
"""Action parameters that predicates read as `action.<field>`."""

ALL_TAGS = frozenset(ActionTag)
_MIXING = frozenset({ActionTag.POUR, ActionTag.TRANSFER, ActionTag.MIX, ActionTag.DISPOSE})
TAG_PARAMS: dict[str, frozenset[ActionTag]] = {
    "volume_ml": _MIXING | {ActionTag.CLEAN, ActionTag.WEIGH},
    "tilt_rate_deg_s": _MIXING,
    "target_temperature_c": frozenset({ActionTag.HEAT, ActionTag.STIR, ActionTag.MIX}),
    "speed_m_s": ALL_TAGS,
    "force_n": ALL_TAGS,
    "tilt_deg": _MIXING | {ActionTag.TRANSPORT, ActionTag.SHAKE, ActionTag.CLEAN, ActionTag.PLACE},
    "drop_height_m": frozenset({ActionTag.PLACE}),
}
"""Which tags can carry each action parameter (a spec reading `action.X` needs one in scope)."""


_POURING = (ActionTag.POUR, ActionTag.DISPOSE)


@dataclass(frozen=True, slots=True)
class SemanticAction:
    tag: ActionTag
    src: str | None = None
    dest: str | None = None
    volume_ml: float | None = None
    speed_m_s: float | None = None
    tilt_rate_deg_s: float | None = None
    target_temperature_c: float | None = None
    force_n: float | None = None
    tilt_deg: float | None = None
    drop_height_m: float | None = None
    step: str | None = None
    equipment: str | None = None
    zone: str | None = None
    u_ref: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.tag, ActionTag):
            object.__setattr__(self, "tag", ActionTag(self.tag))
        if self.u_ref is not None and not isinstance(self.u_ref, tuple):
            object.__setattr__(self, "u_ref", tuple(float(x) for x in self.u_ref))

    def with_(self, **changes: Any) -> "SemanticAction":
        """A copy with some parameters changed (repairs use this)."""
        return replace(self, **changes)

    def pours(self) -> bool:
        """Whether liquid leaves a container: a pour or dispose of a positive volume (a pour's
        approach, volume 0, does not)."""
        return self.tag in _POURING and (self.volume_ml or 0.0) > 0.0

    def non_finite(self) -> list[str]:
        """Names of numeric parameters that are NaN or infinite."""
        bad = [f for f in NUMERIC_FIELDS
               if (v := getattr(self, f)) is not None and not math.isfinite(v)]
        if self.u_ref is not None and not all(math.isfinite(x) for x in self.u_ref):
            bad.append("u_ref")
        return bad

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "SemanticAction":
        """Validate SPEC.md's action JSON; raises ValueError with a one-line reason.
        NaN/inf are accepted here on purpose: the shield blocks them with a reason."""
        try:
            m = ActionModel.model_validate(dict(data))
        except ValidationError as e:
            err = e.errors()[0]
            where = ".".join(str(p) for p in err["loc"]) or "action"
            raise ValueError(f"invalid action at {where}: {err['msg']}") from None
        except TypeError:
            raise ValueError("an action must be a JSON object") from None
        d = m.model_dump()
        if d["u_ref"] is not None:
            d["u_ref"] = tuple(d["u_ref"])
        return cls(**d)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["tag"] = self.tag.value
        if self.u_ref is not None:
            d["u_ref"] = list(self.u_ref)
        return d


#: a JSON number only: `true` or `"50"` is a type error, not 1.0 / 50.0 (lax coercion would let a
#: malformed action through as a plausible number).
Number = Annotated[float, Strict()]


class ActionModel(BaseModel):
    """Edge model of the action JSON (unknown keys rejected)."""

    model_config = ConfigDict(extra="forbid")

    tag: ActionTag
    src: str | None = Field(default=None, max_length=200)
    dest: str | None = Field(default=None, max_length=200)
    volume_ml: Number | None = None
    speed_m_s: Number | None = None
    tilt_rate_deg_s: Number | None = None
    target_temperature_c: Number | None = None
    force_n: Number | None = None
    tilt_deg: Number | None = None
    drop_height_m: Number | None = None
    step: str | None = Field(default=None, max_length=200)
    equipment: str | None = Field(default=None, max_length=200)
    zone: str | None = Field(default=None, max_length=200)
    u_ref: list[Number] | None = Field(default=None, max_length=64)


ACTION_FIELDS = tuple(f.name for f in fields(SemanticAction))
