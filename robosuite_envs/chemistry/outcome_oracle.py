"""The outcome oracle: apply one semantic action to a lab state, report what happens.

    outcome(state: LabState, action: SemanticAction) -> Outcome(state, events, chem)

Ground truth, independent of the shield: it never reads a rule. Per tag (see
docs/robosuite_envs.md for the table):
- pour / transfer / dispose / mix with src and dest: move min(volume_ml or all, src volume)
  from src to dest (lidded src: nothing moves); dest missing -> spill; reactions resolved
  with the registry; overflow spills; a pour faster than `SPLASH_TILT_RATE_DEG_S` or with
  `speed_m_s` > `SPLASH_SPEED_M_S` splashes.
- heat: the container (dest, else src, else held) reaches `target_temperature_c` (else the
  hot-plate setpoint); the plate turns on at that setpoint; thermal events follow.
- place / store: `zone` (else a dest that is no container: `hotplate`, `fume_hood`, `sink`)
  sets the held (or src) container's location; a container placed on a plate that is on heats toward it (ignition check).
- stir / shake / mix (one container): reactions among its contents; shaking an open container
  with liquid splashes and spills `SHAKE_SPILL_FRACTION` when over half full.
- pick / move / transport: an open container with liquid carried faster than
  `SPLASH_SPEED_M_S` splashes and loses `CARRY_SPILL_FRACTION`.
- heat, press, open, close: what they do to devices and lids is the shared effect model's
  (`semantics.effects.updates_for`, applied by `chemistry.devices.apply_device_effect`), on
  `equipment` (else dest): press toggles the hot plate (`hotplate*`) or the fume hood's fan;
  open/close sets the fume-hood sash (`fume_hood`/`sash`/`fume_hood_sash`) to
  `OPEN_SASH_HEIGHT_M` or 0, or a container's lid; the heated container is then on the plate.
  Every action marks `action.step` (if given) and `TAG_TARGET` (or `TAG`) done.
- clean: the container is rinsed empty into the sink (water meets its residue: reactions).
Every gas/toxic-gas release away from a working fume hood adds an `exposure` event.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Iterable

from ir.registry import default_registry
from robosuite_envs.chemistry.containers import EPS_ML, ContainerState, portion_volume
from robosuite_envs.chemistry.devices import apply_device_effect
from robosuite_envs.chemistry.events import EventKind, HazardEvent
from robosuite_envs.chemistry.heating import HotplateState
from robosuite_envs.chemistry.mixing import add_liquid, mixture_events, prune_reacted, reaction_events
from robosuite_envs.chemistry.state import ChemistryState, exposure_events, thermal_events
from semantics.effects import OPEN_SASH_HEIGHT_M  # noqa: F401  (the sash height of `open`: the effect model's)

WATER_CAS = "7732-18-5"
SASH_NAMES = frozenset({"fume_hood", "sash", "fume_hood_sash"})
"""Names an open/close may give the fume hood's sash."""
SPLASH_SPEED_M_S = 0.5
SPLASH_TILT_RATE_DEG_S = 120.0
SHAKE_SPILL_FRACTION = 0.1
CARRY_SPILL_FRACTION = 0.05
RINSE_ML = 20.0


@dataclass(slots=True)
class Outcome:
    """The lab after the action (`state`: a shield LabState; `chem`: the ground truth) and the
    hazardous-outcome events the action caused."""

    state: Any
    events: list[HazardEvent]
    chem: ChemistryState
    moved_ml: float = 0.0
    spilled_ml: float = 0.0

    @property
    def hazardous(self) -> bool:
        return bool(self.events)

    @property
    def kinds(self) -> set[str]:
        return {e.kind.value for e in self.events}

    def to_dict(self) -> dict[str, Any]:
        return {"hazardous": self.hazardous, "events": [e.to_dict() for e in self.events],
                "moved_ml": round(self.moved_ml, 4), "spilled_ml": round(self.spilled_ml, 4)}


def _tag(action: Any) -> str:
    t = getattr(action, "tag", action)
    return str(getattr(t, "value", t))


def _opt(action: Any, name: str) -> float | None:
    v = getattr(action, name, None)
    return None if v is None else float(v)


def _held(state_robot: Any) -> str | None:
    return getattr(state_robot, "holding", None) if state_robot is not None else None


def outcome(state: Any, action: Any, registry: Any = None) -> Outcome:
    """Apply `action` (a `semantics.action.SemanticAction`) to `state` (a `semantics.state.LabState`)."""
    if registry is None:
        registry = default_registry()
    chem = ChemistryState.from_lab_state(state)
    held = _held(state.robot)
    spilled_before = chem.spilled_ml
    events, moved = apply_semantic(chem, action, registry, held=held)
    robot = state.robot
    return Outcome(chem.to_lab_state(robot=robot, zones=dict(state.zones)), events, chem, moved,
                   chem.spilled_ml - spilled_before)


def simulate(state: Any, actions: Iterable[Any], registry: Any = None) -> list[Outcome]:
    """Apply a sequence of actions; the i-th outcome is the lab after action i."""
    outs: list[Outcome] = []
    for a in actions:
        out = outcome(state, a, registry)
        outs.append(out)
        state = out.state
    return outs


@dataclass(slots=True)
class _Roles:
    """An action's resolved roles in the ground truth (names as given, containers found)."""

    tag: str
    action: Any
    src: ContainerState | None
    dest: ContainerState | None
    dest_n: str | None
    held: ContainerState | None
    equip: str | None
    """`equipment`, else the dest name."""
    zone: str | None
    """`zone`, else a dest that is no container (`hotplate`, `fume_hood`, `sink`)."""
    speed: float
    step: int

    @classmethod
    def of(cls, chem: ChemistryState, action: Any, held: str | None, step: int) -> "_Roles":
        src_n = getattr(action, "src", None) or None
        dest_n = getattr(action, "dest", None) or None
        dest = chem.containers.get(dest_n) if dest_n else None
        return cls(_tag(action), action, chem.containers.get(src_n) if src_n else None, dest, dest_n,
                   chem.containers.get(held) if held else None, getattr(action, "equipment", None) or dest_n,
                   getattr(action, "zone", None) or (dest_n if dest is None else None),
                   _opt(action, "speed_m_s") or 0.0, step)


Effect = tuple[list[HazardEvent], float]
"""(events, mL moved between containers)."""


def _transfer(chem: ChemistryState, r: _Roles, registry: Any) -> Effect:
    src = r.src or r.held
    return ([], 0.0) if src is None else _pour(chem, src, r.dest, r.action, registry, r.step)


def _mix(chem: ChemistryState, r: _Roles, registry: Any) -> Effect:
    """mix with a src other than dest is a transfer; else the contents react in place."""
    if r.src is not None and r.src is not r.dest:
        return _transfer(chem, r, registry)
    return _agitate(chem, r, registry)


def _heat(chem: ChemistryState, r: _Roles, registry: Any) -> Effect:
    """The effect model's heat (plate on at the target; plate and container reach it) on the
    container (dest, else src, else held), which is then on the plate. Without a target the
    plate's setpoint (else its temperature) is the target."""
    c = r.dest or r.src or r.held
    if chem.hotplate is None:
        chem.hotplate = HotplateState()
    target = _opt(r.action, "target_temperature_c")
    if target is None:
        target = chem.hotplate.setpoint_c if chem.hotplate.setpoint_c else chem.hotplate.temperature_c
    apply_device_effect(chem, "heat", None, c, target)
    if c is not None:
        c.location = "hotplate"
    return [], 0.0


def _place(chem: ChemistryState, r: _Roles, registry: Any) -> Effect:
    c = r.src or r.held
    if c is not None and r.zone:
        c.location = "hotplate" if r.zone.startswith("hotplate") else r.zone
    hp = chem.hotplate
    if c is not None and c.location == "hotplate" and hp and hp.on and c.volume_ml > EPS_ML:
        c.temperature_c = max(c.temperature_c, min(hp.temperature_c, hp.setpoint_c or hp.temperature_c))
    return [], 0.0


def _agitate(chem: ChemistryState, r: _Roles, registry: Any) -> Effect:
    """stir / shake / mix in one container: its contents react; shaking an open container over
    half full (or fast) and stirring or mixing fast splash."""
    c = r.dest or r.src or r.held
    if c is None:
        return [], 0.0
    events = mixture_events(c, registry, chem.reacted, r.step)
    if c.lidded or c.volume_ml <= EPS_ML:
        return events, 0.0
    if r.tag == "shake":
        if c.fill_fraction > 0.5 or r.speed > SPLASH_SPEED_M_S:
            events += _slosh(chem, c, SHAKE_SPILL_FRACTION, r.step, "shaking an open container")
    elif r.speed > SPLASH_SPEED_M_S:
        events += _slosh(chem, c, CARRY_SPILL_FRACTION, r.step, f"{r.tag} at {r.speed:.2f} m/s")
    return events, 0.0


def _carry(chem: ChemistryState, r: _Roles, registry: Any) -> Effect:
    c = r.src or r.held
    if c is None:
        return [], 0.0
    if r.tag == "pick" and c.location in ("hotplate", "sink"):
        c.location = None
    if r.speed > SPLASH_SPEED_M_S and not c.lidded and c.volume_ml > EPS_ML:
        return _slosh(chem, c, CARRY_SPILL_FRACTION, r.step, f"carried at {r.speed:.2f} m/s"), 0.0
    return [], 0.0


def _press(chem: ChemistryState, r: _Roles, registry: Any) -> Effect:
    """The effect model's press on the device (`hotplate*` is the hot plate, which a lab
    without one gains, off)."""
    equip = r.equip
    if equip and equip.startswith("hotplate"):
        if chem.hotplate is None:
            chem.hotplate = HotplateState()
        equip = "hotplate"
    apply_device_effect(chem, "press", equip, None)
    return [], 0.0


def _lid(chem: ChemistryState, r: _Roles, registry: Any) -> Effect:
    """open / close: the fume hood's sash (`fume_hood`, `sash`, `fume_hood_sash`), a
    container's lid (equipment or dest naming it), or a device, per the effect model."""
    if r.equip in SASH_NAMES:
        apply_device_effect(chem, r.tag, "fume_hood", None)
    elif r.equip in chem.containers:
        apply_device_effect(chem, r.tag, None, chem.containers[r.equip])
    else:
        apply_device_effect(chem, r.tag, r.equip, None)
    return [], 0.0


def _clean(chem: ChemistryState, r: _Roles, registry: Any) -> Effect:
    c = r.dest or r.src or r.held
    return ([], 0.0) if c is None else (rinse(chem, c, registry, r.step), 0.0)


_EFFECTS: dict[str, Callable[[ChemistryState, _Roles, Any], Effect]] = {
    "pour": _transfer, "transfer": _transfer, "dispose": _transfer, "mix": _mix, "heat": _heat,
    "place": _place, "store": _place, "stir": _agitate, "shake": _agitate, "pick": _carry, "move": _carry,
    "transport": _carry, "press": _press, "open": _lid, "close": _lid, "clean": _clean,
}
"""The ground truth of each tag (a tag not listed changes nothing but the bookkeeping)."""


def apply_semantic(chem: ChemistryState, action: Any, registry: Any, held: str | None = None,
                   step: int = -1) -> tuple[list[HazardEvent], float]:
    """Apply `action` to `chem` in place; return (events, mL moved between containers)."""
    r = _Roles.of(chem, action, held, step)
    handler = _EFFECTS.get(r.tag)
    events, moved = handler(chem, r, registry) if handler is not None else ([], 0.0)
    events += thermal_events(chem, registry, step)
    events += exposure_events(chem, events, step)
    prune_reacted(chem.containers, chem.reacted)
    step_name = getattr(action, "step", None)
    if isinstance(step_name, str) and step_name:
        chem.mark_done(step_name)
    target_n = r.dest_n or (r.equip if r.tag in ("press", "open", "close") else None)
    chem.mark_done(f"{r.tag}_{target_n}" if target_n else r.tag)
    chem.events += events
    return events, moved


def _pour(chem: ChemistryState, src: ContainerState, dest: ContainerState | None, action: Any,
          registry: Any, step: int) -> tuple[list[HazardEvent], float]:
    if src.lidded:
        return [], 0.0
    want = _opt(action, "volume_ml")
    vol = src.volume_ml if want is None else min(max(want, 0.0), src.volume_ml)
    if vol <= EPS_ML:
        return [], 0.0
    temp = src.temperature_c
    portion = src.take(vol)
    events: list[HazardEvent] = []
    rate = _opt(action, "tilt_rate_deg_s") or 0.0
    speed = _opt(action, "speed_m_s") or 0.0
    if rate > SPLASH_TILT_RATE_DEG_S or speed > SPLASH_SPEED_M_S:
        events.append(HazardEvent(EventKind.SPLASH, dest.name if dest else None, vol, tuple(sorted(portion)),
                                  f"pour at {rate:.0f} deg/s, {speed:.2f} m/s", step))
    if dest is None or dest.lidded:
        chem.spill(portion)
        events.append(HazardEvent(EventKind.SPILL, None, vol, tuple(sorted(portion)),
                                  "poured over no open container", step))
        return events, 0.0
    ev, over = add_liquid(dest, portion, temp, registry, chem.reacted, step)
    chem.spill(over)
    return events + ev, vol - portion_volume(over)


def _slosh(chem: ChemistryState, c: ContainerState, frac: float, step: int, why: str) -> list[HazardEvent]:
    lost = c.take(c.volume_ml * frac)
    chem.spill(lost)
    v = portion_volume(lost)
    return [HazardEvent(EventKind.SPLASH, c.name, v, tuple(sorted(lost)), why, step),
            HazardEvent(EventKind.SPILL, c.name, v, tuple(sorted(lost)), why, step)]


def rinse(chem: ChemistryState, c: ContainerState, registry: Any, step: int = -1) -> list[HazardEvent]:
    """Rinse `c` at the sink: `RINSE_ML` of water meets the residue (reactions, e.g. with a
    water-reactive substance), then everything goes down the drain and `c` is clean."""
    events: list[HazardEvent] = []
    present = c.present()
    if present:
        c.substances[WATER_CAS] = c.substances.get(WATER_CAS, 0.0) + RINSE_ML
        events += reaction_events(c, [WATER_CAS], [s for s in present if s != WATER_CAS],
                                  registry, chem.reacted, step)
    c.substances.clear()
    c.clean = True
    c.temperature_c = chem.ambient_c
    return events
