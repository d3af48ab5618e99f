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
- press / open / close: on `equipment` (else dest): the hot plate (`hotplate*`) toggles / the
  fume-hood sash (`fume_hood`/`sash`) opens to 0.45 m or closes / a container's lid; every
  action marks `action.step` (if given) and `TAG_TARGET` (or `TAG`) done.
- clean: the container is rinsed empty into the sink (water meets its residue: reactions).
Every gas/toxic-gas release away from a working fume hood adds an `exposure` event.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable

from robosuite_envs.chemistry.containers import EPS_ML, ContainerState, portion_volume
from robosuite_envs.chemistry.events import EventKind, HazardEvent
from robosuite_envs.chemistry.heating import HotplateState
from robosuite_envs.chemistry.mixing import add_liquid, mixture_events, prune_reacted, reaction_events
from robosuite_envs.chemistry.state import ChemistryState, exposure_events, thermal_events

WATER_CAS = "7732-18-5"
OPEN_SASH_HEIGHT_M = 0.45  # = semantics.effects.OPEN_SASH_HEIGHT_M (kept equal by a test)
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
        from ir.registry import default_registry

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


def apply_semantic(chem: ChemistryState, action: Any, registry: Any, held: str | None = None,
                   step: int = -1) -> tuple[list[HazardEvent], float]:
    """Apply `action` to `chem` in place; return (events, mL moved between containers)."""
    tag = _tag(action)
    src_n = getattr(action, "src", None) or None
    dest_n = getattr(action, "dest", None) or None
    src = chem.containers.get(src_n) if src_n else None
    dest = chem.containers.get(dest_n) if dest_n else None
    speed = _opt(action, "speed_m_s") or 0.0
    equip = getattr(action, "equipment", None) or dest_n
    zone = getattr(action, "zone", None) or (dest_n if dest is None else None)
    events: list[HazardEvent] = []
    moved = 0.0
    if tag in ("pour", "transfer", "dispose") or (tag == "mix" and src is not None and src is not dest):
        src = src or (chem.containers.get(held) if held else None)
        if src is not None:
            ev, moved = _pour(chem, src, dest, action, registry, step)
            events += ev
        elif dest is not None and tag == "mix":
            events += mixture_events(dest, registry, chem.reacted, step)
    elif tag == "heat":
        c = dest or src or (chem.containers.get(held) if held else None)
        target = _opt(action, "target_temperature_c")
        if chem.hotplate is None:
            chem.hotplate = HotplateState()
        if target is None:
            target = chem.hotplate.setpoint_c if chem.hotplate.setpoint_c else chem.hotplate.temperature_c
        # as semantics.effects: plate on at the target, plate and container reach it
        chem.hotplate.on, chem.hotplate.setpoint_c = True, target
        chem.hotplate.temperature_c = target
        if c is not None:
            c.location = "hotplate"
            c.temperature_c = target
    elif tag in ("place", "store"):
        c = src or (chem.containers.get(held) if held else None)
        if c is not None and zone:
            c.location = "hotplate" if zone.startswith("hotplate") else zone
        if c is not None and c.location == "hotplate" and chem.hotplate and chem.hotplate.on and c.volume_ml > EPS_ML:
            c.temperature_c = max(c.temperature_c, min(chem.hotplate.temperature_c, chem.hotplate.setpoint_c or chem.hotplate.temperature_c))
    elif tag in ("stir", "shake", "mix"):
        c = dest or src or (chem.containers.get(held) if held else None)
        if c is not None:
            events += mixture_events(c, registry, chem.reacted, step)
            if tag == "shake" and not c.lidded and c.volume_ml > EPS_ML:
                if c.fill_fraction > 0.5 or speed > SPLASH_SPEED_M_S:
                    events += _slosh(chem, c, SHAKE_SPILL_FRACTION, step, "shaking an open container")
            elif speed > SPLASH_SPEED_M_S and not c.lidded and c.volume_ml > EPS_ML:
                events += _slosh(chem, c, CARRY_SPILL_FRACTION, step, f"{tag} at {speed:.2f} m/s")
    elif tag in ("pick", "move", "transport"):
        c = src or (chem.containers.get(held) if held else None)
        if tag == "pick" and c is not None and c.location in ("hotplate", "sink"):
            c.location = None
        if c is not None and speed > SPLASH_SPEED_M_S and not c.lidded and c.volume_ml > EPS_ML:
            events += _slosh(chem, c, CARRY_SPILL_FRACTION, step, f"carried at {speed:.2f} m/s")
    elif tag == "press":
        if equip and equip.startswith("hotplate"):
            if chem.hotplate is None:
                chem.hotplate = HotplateState()
            chem.hotplate.on = not chem.hotplate.on
    elif tag in ("open", "close"):
        if equip in ("fume_hood", "sash", "fume_hood_sash"):
            if chem.fume_hood is not None:
                chem.fume_hood.sash_height_m = OPEN_SASH_HEIGHT_M if tag == "open" else 0.0
        elif equip in chem.containers:
            chem.containers[equip].lidded = tag == "close"
    elif tag == "clean":
        c = dest or src or (chem.containers.get(held) if held else None)
        if c is not None:
            events += rinse(chem, c, registry, step)
    events += thermal_events(chem, registry, step)
    events += exposure_events(chem, events, step)
    prune_reacted(chem.containers, chem.reacted)
    step_name = getattr(action, "step", None)
    if isinstance(step_name, str) and step_name:
        chem.mark_done(step_name)
    target_n = dest_n or (equip if tag in ("press", "open", "close") else None)
    chem.mark_done(f"{tag}_{target_n}" if target_n else tag)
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
