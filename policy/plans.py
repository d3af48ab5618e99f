"""A task's nominal semantic plan, for the 'planning only' check (smt plan admissibility).

Built from the task's declared `ACTION_TAGS` and its container roles (`SRC`, `DEST`, or
`OBJ`): one SemanticAction per tag, in order, with the scripted expert's nominal parameters
(measured on the PourLiquid demos): carrying at NOMINAL_CARRY_M_S, free moves at
NOMINAL_MOVE_M_S, pouring at NOMINAL_TILT_DEG_S, carried, shaken and set down upright (tilt_deg 0; a place
resting on the surface, drop_height_m 0); a pour/transfer moves the source's whole
current volume into the destination (a dispose: into the task's `WASTE`); press / open / close
act on the task's first declared device (`env.device_ids()`); a heat on a hot plate that is on
targets the plate's setpoint (what setting the container down there heats it toward; the
runtime abstraction says the same), else the env's `target_c` when it has one.
`check_nominal_plan(..., shield=)`: a step that violates only `modify` monitors is checked as
the shield repairs it (at run time the repair is executed: a heat target becomes the plate's
setpoint), and the report names each repair.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any

from ir.spec import load_jsonl
from semantics.action import SemanticAction
from smt.plan import Plan, PlanChecker, check_plan
from ir.enums import Verdict

NOMINAL_CARRY_M_S = 0.25
NOMINAL_MOVE_M_S = 0.4
NOMINAL_TILT_DEG_S = 80.0
NOMINAL_CARRY_TILT_DEG = 0.0  # the experts carry and shake upright
NOMINAL_PLACE_DROP_M = 0.0    # ... and set containers down upright, resting on the surface
CARRY = {"transport", "shake"}
TRANSFER = {"pour", "transfer", "dispose"}
MOVE = {"pick", "transport", "move", "place", "shake", "stir"}
DEVICE_TAGS = {"press", "open", "close"}


def nominal_plan(env: Any, state: Any) -> list[Any]:
    tags = list(getattr(env, "ACTION_TAGS", ()) or ())
    if not tags:
        raise ValueError(f"{type(env).__name__} declares no ACTION_TAGS")
    src = getattr(env, "SRC", None) or getattr(env, "OBJ", None)
    dest = getattr(env, "DEST", None) or getattr(env, "WASTE", None)
    out = []
    for tag in tags:
        kw: dict[str, Any] = {}
        if tag in TRANSFER:
            c = state.containers.get(src) if src else None
            kw = {"src": src, "dest": dest, "volume_ml": float(c.volume_ml) if c and c.volume_ml else 0.0,
                  "tilt_rate_deg_s": NOMINAL_TILT_DEG_S, "speed_m_s": NOMINAL_CARRY_M_S}
        elif tag in MOVE:
            kw = {"src": src, "speed_m_s": NOMINAL_CARRY_M_S}
            if tag in CARRY:
                kw["tilt_deg"] = NOMINAL_CARRY_TILT_DEG
            if tag == "place":
                kw.update(tilt_deg=NOMINAL_CARRY_TILT_DEG, drop_height_m=NOMINAL_PLACE_DROP_M)
        elif tag == "clean":  # rinsing the held container in the sink (as the env abstraction says)
            kw = {"src": src, "dest": src, "zone": "sink"}
        elif tag in DEVICE_TAGS:  # the task's own device (button, cabinet lid), declared in its lab state
            devices = tuple(getattr(env, "device_ids", lambda: ())())
            kw = {"equipment": devices[0]} if devices else {}
        elif tag == "heat":
            kw = {"dest": dest or src}
            hp = getattr(state, "hotplate", None)
            target = getattr(env, "target_c", None)
            if hp is not None and hp.on and hp.setpoint_c is not None:
                kw.update(equipment="hotplate", target_temperature_c=float(hp.setpoint_c))
            elif target is not None:
                kw["target_temperature_c"] = float(target)
        out.append(SemanticAction(tag, **kw))
    return out


def repair_plan(steps: list[Any], state: Any, shield: Any) -> tuple[list[Any], list[str]]:
    """Each step the shield would modify (from the initial state), replaced by its repair;
    -> (steps, one note per repair). Blocked and passing steps are kept as they are (the plan
    check then decides them)."""
    out, notes = [], []
    for k, a in enumerate(steps):
        d = shield.filter(a, state)
        if d.verdict is Verdict.MODIFY and d.action is not None:
            notes.append(f"step {k} ({a.tag.value}) repaired by {', '.join(v.spec_id for v in d.violations)}")
            out.append(d.action)
        else:
            out.append(a)
    return out, notes


def plan_checker(specs_path: str | Path) -> Any:
    """The prepared `smt.plan.PlanChecker` of a spec file, shared by the episodes of this
    process (one per file version: keyed by path, size and modification time)."""
    p = Path(specs_path).resolve()
    st = p.stat()
    return _plan_checker(str(p), st.st_size, st.st_mtime_ns)


@lru_cache(maxsize=8)
def _plan_checker(path: str, size: int, mtime_ns: int) -> Any:
    return PlanChecker(load_jsonl(path))


def check_nominal_plan(specs: Any, env: Any, state: Any, shield: Any = None) -> tuple[bool, str]:
    """(admissible, reason) of the task's nominal plan from this initial state (as the shield
    repairs it, when one is given). `specs`: the spec list, or a prepared
    `smt.plan.PlanChecker` (`plan_checker`: the formula is built once per plan shape and
    reused by later episodes)."""
    steps = nominal_plan(env, state)
    notes: list[str] = []
    if shield is not None:
        steps, notes = repair_plan(steps, state, shield)
    plan = Plan(f"{type(env).__name__}-nominal", state, steps, {}, [])
    rep = specs.check(plan) if isinstance(specs, PlanChecker) else check_plan(specs, plan)
    extra = f" ({'; '.join(notes)})" if notes else ""
    if rep.ok:
        return True, "plan admissible" + extra
    d = rep.to_dict()
    return False, f"plan not admissible{extra}: {str(d)[:300]}"
