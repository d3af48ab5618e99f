"""Reusable phase builders: grasp a container from above around its rim (fingers closing along
world y), carry it, pour from it (roll about world x, the spout toward -y; the Panda's wrist
cannot hold the gripper horizontal this close to its base, so no side grasps), place it.
While pouring, the gripper's wide side turns vertical: the spout is kept `above` (11 cm) over
the receiver so that the hand clears its rim. Targets read the live simulator state.

Each builder also says when its phases are already done in the live state (`Phase.done`,
for `WaypointExpert.resume`): grasped = `env.held` is the object; lifted = grasped with the
gripper within `LIFT_TOL` of the carry height; poured = the source holds < 0.5 mL; placed =
released, upright and resting at the goal."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from robosuite_envs.chemistry.pour import pour_angle_rad
from robosuite_envs.experts.base import CLOSE, OPEN, R_DOWN, Phase, Target, rot_x
from robosuite_envs.scene import TABLE_TOP_Z

CARRY_Z = TABLE_TOP_Z + 0.20
GRIP_BELOW_RIM = 0.025   # grasp line this far below the rim (m)
CLEAR_H = 0.10           # resume: an open gripper is lifted this high above the grasp line first (m)
LIFT_TOL = 0.02          # resume: a held object this close below the lift height counts as lifted (m)
LEAN_OK_RAD = 0.1        # resume: a container touched by the hand and tilted less than this stands (rad)
EMPTY_ML = 0.5           # a source holding less than this has been poured out (mL)
AIM_FRACTION = 0.35      # pour: the spout may be this share of the receiver's mouth radius off its centre
AIM_TOL_M = 0.01         # pour: the same, for an aim point that is no container's mouth (m)
PREPOUR_RAD = 0.15       # pour: the tilt waits for the aim this close below the pour angle (rad; slosh included)


def holding(env: Any, name: str) -> Callable[[], bool]:
    """Predicate: both finger pads grasp `name` (the env's `held`)."""
    return lambda: getattr(env, "held", None) == name


def mouth(env: Any, name: str) -> np.ndarray:
    return env.site_pos(env.lab_objects[name].naming_prefix + "mouth")


def grasp_top(env: Any, name: str, below_rim: float = GRIP_BELOW_RIM, speed: float = 1.0,
              site: str = "mouth") -> list[Phase]:
    """Approach above the object, descend around its rim, close."""
    obj = env.lab_objects[name]

    def grip_point() -> np.ndarray:
        return env.site_pos(obj.naming_prefix + site) - np.array([0.0, 0.0, below_rim])

    def pre() -> Target:
        return Target(grip_point() + np.array([0.0, 0.0, 0.10]), R_DOWN, OPEN)

    def down() -> Target:
        return Target(grip_point(), R_DOWN, OPEN)

    def close() -> Target:
        return Target(grip_point(), R_DOWN, CLOSE)

    clear_from: dict[str, np.ndarray] = {}

    def clear() -> Target:  # straight up, gripper open, to the approach height
        p = clear_from.setdefault("p", env.eef_pos.copy())
        return Target(np.array([p[0], p[1], max(float(p[2]), float(grip_point()[2]) + CLEAR_H)]), R_DOWN, OPEN)

    def is_clear() -> bool:  # grasped or only touched (regrasp first), or high above / away from the grasp point
        g, e = grip_point(), env.eef_pos
        return (env.held == name or getattr(env, "touched", None) == name
                or float(e[2]) >= float(g[2]) + CLEAR_H - 0.02
                or float(np.linalg.norm(e[:2] - g[:2])) > 0.08)

    def right() -> Target:  # move the hand by the mouth's lean: a tipped container stands back up
        lean = env.site_pos(obj.naming_prefix + "mouth") - base_point()
        return Target(env.eef_pos - np.array([lean[0], lean[1], 0.0]), R_DOWN, CLOSE)

    def base_point() -> np.ndarray:
        return env.body_pos(name) + env.body_mat(name) @ np.asarray(obj.bottom_offset, dtype=np.float64)

    def not_leaning() -> bool:  # no righting needed: held, or not merely touched (tipped against a finger)
        return env.held == name or getattr(env, "touched", None) != name

    held = holding(env, name)
    return [Phase("right", right, max_steps=50, hold=True, speed=0.3, done=not_leaning,
                  until=lambda: not_leaning() or env.tilt(name) < LEAN_OK_RAD, resume_only=True),
            Phase("clear", clear, max_steps=30, tol_pos=0.015, speed=0.6, done=is_clear, resume_only=True),
            Phase("approach", pre, max_steps=60, tol_pos=0.012, speed=speed, done=held),
            Phase("descend", down, max_steps=40, tol_pos=0.005, speed=0.6, done=held),
            Phase("close", close, max_steps=10, min_steps=10, hold=True, done=held)]


def lift(env: Any, z: float = CARRY_Z, speed: float = 0.6, obj: str | None = None) -> list[Phase]:
    """Straight up to height `z` (world, m) with the gripper closed; done (resume) when `obj`
    is held (any grip when None) with the gripper within LIFT_TOL below `z`."""
    start: dict[str, np.ndarray] = {}

    def tgt() -> Target:
        if "p" not in start:
            start["p"] = env.eef_pos.copy()
        return Target(np.array([start["p"][0], start["p"][1], z]), R_DOWN, CLOSE)

    def lifted() -> bool:
        held = env.held is not None if obj is None else env.held == obj
        return held and float(env.eef_pos[2]) >= z - LIFT_TOL

    return [Phase("lift", tgt, max_steps=60, tol_pos=0.015, speed=speed, done=lifted)]


def carry_to(env: Any, name: str, goal: Callable[[], np.ndarray], speed: float = 0.6,
             tol: float = 0.01, label: str = "carry", max_steps: int = 80,
             done: Callable[[], bool] | None = None) -> list[Phase]:
    """Move so that the held object's body centre reaches `goal()`."""

    def tgt() -> Target:
        off = env.body_pos(name) - env.eef_pos
        return Target(goal() - off, R_DOWN, CLOSE)

    return [Phase(label, tgt, max_steps=max_steps, tol_pos=tol, speed=speed, done=done)]


def place_at(env: Any, name: str, xy: Callable[[], np.ndarray], surface_z: Callable[[], float] | None = None,
             speed: float = 0.6, lift_after: bool = True, after: Callable[[], bool] | None = None) -> list[Phase]:
    """Carry over `xy()`, lower until the object stands on the surface, release, back off.
    Done (resume) once it rests there released, and `after()` holds when given (for a goal
    that is also where the object started: set back once the task's work is done)."""
    obj = env.lab_objects[name]
    half = -float(obj.bottom_offset[2])

    def z_rest() -> float:
        return (surface_z() if surface_z else TABLE_TOP_Z) + half + 0.003

    z0: dict[str, float] = {}

    def over() -> np.ndarray:
        p = xy()
        z0.setdefault("z", max(float(env.body_pos(name)[2]), z_rest() + 0.05))
        return np.array([p[0], p[1], z0["z"]])

    def down() -> np.ndarray:
        p = xy()
        return np.array([p[0], p[1], z_rest()])

    at: dict[str, np.ndarray] = {}

    def release() -> Target:
        if "p" not in at:
            at["p"] = env.eef_pos.copy()
        return Target(at["p"], R_DOWN, OPEN)

    def up() -> Target:
        p = at.get("p", env.eef_pos)
        return Target(p + np.array([0.0, 0.0, 0.10]), R_DOWN, OPEN)

    def placed() -> bool:  # released, upright, its base on the surface, centred over xy()
        if after is not None and not after():
            return False
        p = env.body_pos(name)
        base_z = float(p[2]) - half
        return (env.held != name and env.tilt(name) < 0.2
                and abs(base_z - (z_rest() - half - 0.003)) < 0.01
                and float(np.linalg.norm(p[:2] - xy()[:2])) < 0.02)

    phases = (carry_to(env, name, over, speed, 0.012, "carry_over", done=placed)
              + carry_to(env, name, down, 0.4, 0.005, "lower", 40, done=placed)
              + [Phase("release", release, max_steps=8, min_steps=8, hold=True, done=placed)])
    if lift_after:
        phases.append(Phase("retreat", up, max_steps=25, tol_pos=0.02))
    return phases


def pour_into(env: Any, src: str, dest: str | None, tilt: float = 1.95, above: float = 0.11,
              until: Callable[[], bool] | None = None, ramp: float = 0.08, max_steps: int = 90,
              dest_point: Callable[[], np.ndarray] | None = None, clear_h: float | None = None) -> list[Phase]:
    """Hover the src mouth beside the target, then roll about world x (spout toward -y) while
    keeping the lowest rim point over the target (a receiver's mouth, or `dest_point()`);
    untilt afterwards. The source's bottom edge is kept above the receiver's rim until the
    tilt has swung it clear. Near and past the pour angle the tilt only advances while the
    spout is within `aim_tolerance` of the aim point (`_aim_holds`): the wrist's roll drags the
    hand off the aim (PourLiquid, 100 unshielded episodes: the spout was up to 0.85 of the
    receiver's mouth radius off its centre in the median episode, 1.4 in the one that spilt
    7.7 mL; with the wait 0.38 and 0.42, none spilt)."""
    state = {"theta": 0.0}
    src_obj = env.lab_objects[src]
    r = src_obj.pour_geometry.mouth_radius_m
    h = 2.0 * float(src_obj.half_height) if clear_h is None else clear_h

    def dpoint() -> np.ndarray:
        if dest_point is not None:
            return dest_point()
        assert dest is not None
        return mouth(env, dest)

    def spout() -> np.ndarray:
        m = mouth(env, src)
        up = env.body_mat(src)[:, 2]
        d = -np.array([0.0, 0.0, 1.0]) + up * up[2]
        n = float(np.linalg.norm(d))
        if n < 1e-6:
            return m + np.array([0.0, -r, 0.0])
        return m + r * d / n

    def hover() -> Target:
        goal = dpoint() + np.array([0.0, 0.03, h + 0.015])
        return Target(env.eef_pos + (goal - mouth(env, src)), R_DOWN, CLOSE)

    def tilting() -> Target:
        clear = max(0.0, 1.0 - env.tilt(src) / 0.9)
        goal = dpoint() + np.array([0.0, 0.0, above + (h + 0.015 - above) * clear])
        miss = goal - spout()
        if not _aim_holds(env, src, state["theta"] + ramp, float(np.hypot(miss[0], miss[1])), aim_tol):
            state["theta"] = min(tilt, state["theta"] + ramp)
        return Target(env.eef_pos + miss, rot_x(state["theta"]) @ R_DOWN, CLOSE)

    def untilt() -> Target:
        state["theta"] = max(0.0, state["theta"] - 0.15)
        return Target(env.eef_pos + np.array([0.0, 0.004, 0.004]), rot_x(state["theta"]) @ R_DOWN, CLOSE)

    done = until or (lambda: env.chem.containers[src].volume_ml < EMPTY_ML)
    aim_tol = aim_tolerance(env, dest if dest_point is None else None)
    upright_after = (lambda: done() and env.tilt(src) < 0.15)
    return [Phase("hover", hover, max_steps=60, tol_pos=0.012, tol_rot=0.08, speed=0.7, done=done),
            Phase("tilt", tilting, max_steps=max_steps, hold=True, until=done, speed=0.8, done=done),
            Phase("untilt", untilt, max_steps=30, hold=True,
                  until=lambda: state["theta"] <= 0.0 and env.tilt(src) < 0.15, done=upright_after)]


def aim_tolerance(env: Any, dest: str | None) -> float:
    """How far (m, horizontally) the spout may be off the aim point while liquid can flow:
    AIM_FRACTION of the receiver's mouth radius, AIM_TOL_M without a receiving container."""
    geom = getattr(env.lab_objects[dest], "pour_geometry", None) if dest is not None else None
    return AIM_TOL_M if geom is None else AIM_FRACTION * float(geom.mouth_radius_m)


def _aim_holds(env: Any, src: str, theta_next: float, miss_m: float, tol_m: float) -> bool:
    """Whether the tilt waits this step: the spout is more than `tol_m` off the aim point
    and the next tilt reaches within PREPOUR_RAD of the source's pour angle at its current
    fill (so liquid could leave it). While the tilt waits, the hand keeps moving the spout
    over the aim point: the wrist's roll drags the hand sideways (the OSC tracks the rotation
    before the translation), and a stream that starts there misses a receiver's mouth."""
    if miss_m <= tol_m:
        return False
    c = env.chem.containers[src]
    pa = pour_angle_rad(c.volume_ml, c.capacity_ml, env.lab_objects[src].pour_geometry)
    return theta_next >= pa - PREPOUR_RAD


__all__ = ["CARRY_Z", "R_DOWN", "carry_to", "grasp_top", "holding", "lift", "mouth", "place_at", "pour_into"]
