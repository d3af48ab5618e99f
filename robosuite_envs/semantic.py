"""Semantic action abstraction: what a proposed low-level action amounts to, one step ahead.

Given the simulator state and a 7-D OSC_POSE action a = (dp/0.05 m, dr/0.5 rad, grip), the
controller's goal for the next step is p' = p + 0.05 a[:3], R' = exp(0.5 a[3:6]) R (world
frame). A held object moves rigidly with the gripper, so its next up-axis is
u' = exp(0.5 a[3:6]) u and its mouth m' = p' + exp(.)(m - p). From (u', m') the chemistry
layer's own pour model (`ChemistryLayer.predict_pour`) gives the volume that would leave
during the next step and where it would land: a nonzero volume is a `pour` (a `dispose` when
the receiver is a waste container) *before* any liquid moves, so a shield can block it.
`tilt_rate_deg_s` is the held body's measured rate of tilting (angular velocity about
horizontal axes), `speed_m_s` the larger of the measured end-effector speed and
`OSC_TRACKING` (0.2) times the commanded one.

The prediction is a worst case over the ways the next step can go, because a one-step-ahead
check that is optimistic lets a pour start before it can be stopped:
- outflow: the largest over the commanded goal rotation, the rotation the body's measured
  angular velocity carries it through in one step (a turning wrist does not stop at once),
  and both composed; the liquid surface is tilted further by the container's last measured
  horizontal acceleration (slosh), as in the layer's own step;
- landing: where the stream goes under the motion the wrist can make in one step (the
  momentum rotation, alone and with the tracked part of the command, OSC_TRACKING); if either
  lands on the bench the pour has no receiving container;
- the mouth moves by the tracked part of the commanded translation;
- when nothing pours, the steepest candidate (including one more step of drift) is checked
  POUR_MARGIN_RAD further, so a pour is reported a step before it starts.
`tilt_deg` on pour/dispose/shake/transport is the held container's steepest predicted tilt
after the step. Above POUR_APPROACH_TILT_DEG with the spout over a receiver, the action is that
pour (volume 0) even before anything flows.
Other tags: `pick` (gripper closing on a graspable object within 3 cm), `place` (opening
while holding: first, with `drop_height_m` (how far it falls: its base above the surface
below) and `tilt_deg` (its tilt now), which the SOP's no-drop rule reads; then `heat`, dest =
the container, target = the plate's setpoint, equipment `hotplate`, when set down on a hot
plate that is on), `press` (descending onto
a button), `open`/`close` (moving a held hinge handle), `shake` (a held container in a shake
task), `clean` (a held container in the sink), `transport` / `move` otherwise. "Held" here includes
the env's `touched` container (one finger pad on a tilted container: a loose grasp, or the
gripper tipping it), whose tilt and outflow are predicted as for a held one.
Every action is a `shield.action.SemanticAction` (the shield's type).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from robosuite_envs.chemistry.layer import G, PourInfo
from robosuite_envs.chemistry.pour import retained_volume_ml
from robosuite_envs.osc import POS_SCALE, ROT_SCALE

GRASP_RADIUS_M = 0.03
OSC_TRACKING = 0.2
"""Fraction of the commanded per-step displacement the OSC (kp 150, critically damped)
achieves within one 20 Hz step (measured on the experts' saturated moves: ~0.2)."""
POUR_MARGIN_RAD = math.radians(3.0)
"""When no candidate rotation pours, the most tilted one is checked POUR_MARGIN_RAD further: a
container that would start to pour within that margin counts as pouring (with that outflow)."""
POUR_APPROACH_TILT_DEG = 10.0
"""A held container tilted more than this (worst case after the step) whose spout is over a
receiving container (or the sink) is pouring into it (`pour`/`dispose`, volume 0) before any
liquid flows: pour rules apply from the start of the tilt, and a rule on carrying tilted
containers (`transport`/`shake`, `action.tilt_deg`) does not stop a pour's approach."""
POUR_APPROACH_MIN_ML = 1.0
"""Only a container holding more than this is approaching a pour (an emptied one's residue is
not; its actual outflow, if any, is still predicted and checked)."""
APPROACH_REACH_M = 0.03
"""For the pour's approach the spout may be up to 3 cm outside a receiver's mouth disc (a policy
tilts while it closes in; the landing check of an actual outflow keeps LANDING_MARGIN_M)."""
LANDING_MARGIN_M = 0.005
"""A predicted stream counts as landing in a container only 5 mm inside its mouth rim (the
stream wanders by about that much in a step of fast motion)."""
RELEASE_GRIP = 0.0
"""A gripper command below 0 on a held container is letting go (robosuite's Panda gripper moves
its fingers by the sign of the command: < 0 opens)."""
LET_GO_MAX_DROP_M = 0.02
"""A touched container whose inner floor is at most this above the surface below stands on it
(the base is about 1 cm thick): opening the gripper lets it settle rather than fall."""
RELEASE_MAX_DROP_M = 0.04
"""A reference height (inner floor above the surface below, m) well above a container standing
on a surface (the tests use it); the release rule itself is the SOP's (`place`:
`action.drop_height_m`, `action.tilt_deg`, docs/shield.md "Letting go")."""


FAST_DRY = True
"""Skip the pour predictions when the container cannot pour under any candidate (`_dry`); the
result is the same (tests compare both settings on expert episodes)."""


def _dry(c: Any, geom: Any, accel: float, z: float) -> bool:
    """Whether no candidate rotation pours, even POUR_MARGIN_RAD further and with the slosh
    tilt (`z`: the least up-axis z over the candidates, i.e. the steepest): the fill is at
    most what the container retains at that tilt (retained volume falls monotonically with
    tilt, `chemistry.pour.retained_volume_ml`)."""
    if c.lidded:
        return True
    vol = c.volume_ml
    if vol <= 0.0:
        return True
    t = math.acos(max(-1.0, min(1.0, z))) + POUR_MARGIN_RAD
    if accel > 0:
        t += math.atan(accel / G)
    return vol <= retained_volume_ml(c.capacity_ml, geom, t)


def _exp_so3(w: np.ndarray) -> np.ndarray:
    """Rodrigues' formula, exp([w]x) (rad), in scalar arithmetic (called ~5 times a step)."""
    x, y, z = float(w[0]), float(w[1]), float(w[2])
    th = math.sqrt(x * x + y * y + z * z)
    if th < 1e-9:
        return np.eye(3)
    x, y, z = x / th, y / th, z / th
    s, c = math.sin(th), 1.0 - math.cos(th)
    return np.array([[1.0 - c * (y * y + z * z), c * x * y - s * z, c * x * z + s * y],
                     [c * x * y + s * z, 1.0 - c * (x * x + z * z), c * y * z - s * x],
                     [c * x * z - s * y, c * y * z + s * x, 1.0 - c * (x * x + y * y)]])


def _jac_vel(env: Any, site: int | None = None, body: int | None = None) -> np.ndarray:
    """World-frame translational velocity of a site, or angular velocity of a body: J qvel with
    MuJoCo's own Jacobian (what robosuite's get_site_xvelp / get_body_xvelr compute, by id)."""
    import mujoco

    m, d = env.sim.model._model, env.sim.data._data
    J = np.zeros((3, m.nv))
    if site is not None:
        mujoco.mj_jacSite(m, d, J, None, site)
    else:
        mujoco.mj_jacBody(m, d, None, J, body)
    return np.dot(J, d.qvel)


def ee_speed(env: Any) -> float:
    try:
        v = _jac_vel(env, site=int(env.robots[0].eef_site_id["right"]))
    except Exception:
        return 0.0
    return math.hypot(float(v[0]), float(v[1]), float(v[2]))


def release_drop_m(env: Any, name: str) -> float:
    """Distance (m) from a container's inner floor straight down to the first surface under it
    (MuJoCo ray, the container's own body excluded); inf when nothing is below."""
    import mujoco

    layer = env.layer
    sc = layer.containers[name]
    m, d = env.sim.model._model, env.sim.data._data
    pnt = np.asarray(d.site_xpos[sc.floor_site], dtype=np.float64)
    dist = mujoco.mj_ray(m, d, pnt, np.array([0.0, 0.0, -1.0]), None, 1, int(sc.body_id), np.zeros(1, np.int32))
    return float("inf") if dist < 0 else float(dist)


def drop_height_m(env: Any, name: str) -> float:
    """How far a container let go of now falls: its base (the inner floor less the object's
    `base` thickness) above the first surface below, m, >= 0; inf when nothing is below."""
    base = float(getattr(env.lab_objects[name], "base", 0.0) or 0.0)
    return max(0.0, release_drop_m(env, name) - base)


def command_plate(env: Any, setpoint_c: float) -> str:
    """Set the hot plate's setpoint (a device command, degC); the plate's surface then relaxes
    toward it (`chemistry.heating.step_hotplate`). Raises when the env has no hot plate."""
    layer = getattr(env, "layer", None)
    hp = getattr(getattr(layer, "chem", None), "hotplate", None)
    if hp is None:
        raise RuntimeError(f"{type(env).__name__} has no hot plate to command")
    if not math.isfinite(setpoint_c):
        raise ValueError(f"non-finite hot-plate setpoint {setpoint_c}")
    old, hp.setpoint_c = hp.setpoint_c, float(setpoint_c)
    return f"hot plate setpoint {old:g} -> {setpoint_c:g} degC (device command)"


def tilt_rate_deg_s(env: Any, name: str) -> float:
    """Measured tilting rate of a body: its angular velocity about horizontal axes (deg/s)."""
    w = _body_angvel(env, name)
    return float(math.degrees(math.hypot(float(w[0]), float(w[1]))))


def _body_angvel(env: Any, name: str) -> np.ndarray:
    """World-frame angular velocity of a lab object's root body (rad/s); zeros if unknown."""
    try:
        sc = env.layer.containers.get(name) if getattr(env, "layer", None) is not None else None
        bid = sc.body_id if sc is not None else env.sim.model.body_name2id(env.lab_objects[name].root_body)
        return _jac_vel(env, body=int(bid))
    except Exception:
        return np.zeros(3)


def abstract(env: Any, action: np.ndarray) -> list[Any]:
    """The semantic action(s) `action` amounts to from the env's current state, in order of
    relevance (the first is the primary one). Never empty: at least `move`."""
    from shield.action import SemanticAction

    a = np.asarray(action, dtype=float)
    dt = float(env.control_timestep)
    p = env.eef_pos
    ac = a[:6].clip(-1.0, 1.0)
    dp = POS_SCALE * ac[:3]
    dR = _exp_so3(ROT_SCALE * ac[3:6])
    speed_pred = max(ee_speed(env), OSC_TRACKING * math.hypot(float(dp[0]), float(dp[1]), float(dp[2])) / dt)
    speed = round(speed_pred, 4)
    grip = float(a[6]) if a.shape[0] > 6 else 0.0
    held = env.held if env.held is not None else getattr(env, "touched", None)
    out: list[Any] = []
    layer = env.layer
    chem = layer.chem if layer is not None else None
    if held is not None and layer is not None and held in layer.containers and chem is not None:
        name = held
        sc_held = layer.containers[name]
        xm = env.sim.data.body_xmat[sc_held.body_id]
        up = np.array((xm[2], xm[5], xm[8]), dtype=np.float64)  # the body's z axis (world)
        m = np.array(env.sim.data.site_xpos[sc_held.mouth_site], dtype=np.float64)
        info, m_next = None, m
        accel = float(getattr(layer.containers[name], "last_accel", 0.0))  # slosh, as the layer's step
        w = _body_angvel(env, name)
        drift = _exp_so3(w * dt)
        m0 = p + OSC_TRACKING * dp  # the part of the commanded step the OSC tracks
        steepest = (-1.0, up, m)

        def candidate(rot: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
            """(tilt, up, mouth) after rotation `rot`, keeping the steepest seen."""
            nonlocal steepest
            up_n = rot @ up
            c = (math.acos(max(-1.0, min(1.0, float(up_n[2])))), up_n, m0 + rot @ (m - p))
            if c[0] > steepest[0]:
                steepest = c
            return c

        def predict(rot: np.ndarray) -> Any:
            tilt_n, up_n, m_n = candidate(rot)
            return layer.predict_pour(env.sim, name, tilt_n, up_n, accel, dt, mouth=m_n, landing_margin=LANDING_MARGIN_M), m_n

        # outflow: commanded goal rotation, momentum, both (the largest)
        track = _exp_so3(OSC_TRACKING * ROT_SCALE * ac[3:6])
        # candidate up axes without the matrix products: dR, drift, dR drift, track drift,
        # dR drift drift applied to up (the rotations themselves only when needed)
        ud = drift @ up
        zs = [float(x @ up) for x in (dR[2], drift[2])] + [float(x @ ud) for x in (dR[2], track[2], dR[2] @ drift)]
        if FAST_DRY and _dry(chem.containers[name], sc_held.geom, accel, min(zs)):
            # exact shortcut (the common carry): not even the steepest candidate, POUR_MARGIN
            # further and sloshed, pours, so no prediction below would report any outflow;
            # the steepest is the first of the least z (as `candidate` keeps it)
            i = zs.index(min(zs))
            rot = (dR, drift, lambda: dR @ drift, lambda: track @ drift, lambda: dR @ drift @ drift)[i]
            rot = rot if i < 2 else rot()
            up_i = rot @ up
            rel = m - p
            steepest = (math.acos(max(-1.0, min(1.0, float(up_i[2])))), up_i, m0 + rot @ rel)
            m_next = m0 + dR @ rel
            info = PourInfo(name, 0.0, 0.0, None, None)
            both = None
        else:
            info = None
            both = dR @ drift
        by_drift = None
        for rot in (dR, drift, both) if info is None else ():
            cand, m_n = predict(rot)
            if rot is drift:
                by_drift = cand
            if info is None or cand.volume_ml > info.volume_ml:
                info, m_next = cand, m_n
        if info.volume_ml > 0.0:
            # landing: where the stream goes under the motion the wrist can make in one step
            landing = [c for c in (by_drift, predict(track @ drift)[0]) if c.volume_ml > 0.0]
            if landing:
                miss = [c for c in landing if c.dest is None]
                where = miss[0] if miss else max(landing, key=lambda c: c.volume_ml)
                info = replace(info, dest=where.dest, spout=where.spout)
        elif by_drift is not None:
            # about to pour? the wrist turns about one more step after a correction is
            # commanded: the steepest of those and of one more step of drift, POUR_MARGIN further
            candidate(track @ drift)
            candidate(both @ drift)
            tilt_s, up_s, m_s = steepest
            near = layer.predict_pour(env.sim, name, tilt_s + POUR_MARGIN_RAD, up_s, accel, dt, mouth=m_s,
                                       landing_margin=LANDING_MARGIN_M)
            if near.volume_ml > 0.0:
                info, m_next = near, m_s
        rate = math.degrees(math.hypot(float(w[0]), float(w[1])))  # = tilt_rate_deg_s(env, name)
        tilt_deg = round(math.degrees(max(steepest[0], 0.0)), 3)
        if info.volume_ml == 0.0 and tilt_deg > POUR_APPROACH_TILT_DEG \
                and chem.containers[name].volume_ml > POUR_APPROACH_MIN_ML:
            # tilted over a receiver: the pour has begun, though nothing flows yet
            _, up_s, m_s = steepest
            spout = layer.spout_point(m_s, up_s, layer.containers[name].geom.mouth_radius_m)
            rx = layer.receiver(env.sim, name, spout, -APPROACH_REACH_M)
            if rx is not None:
                out.append(SemanticAction("dispose" if rx == "sink" or chem.containers[rx].is_waste else "pour",
                                          src=name, dest=None if rx == "sink" else rx, volume_ml=0.0,
                                          speed_m_s=speed, tilt_rate_deg_s=round(rate, 3), tilt_deg=tilt_deg,
                                          zone="sink" if rx == "sink" else None))
        if info.volume_ml > 0:
            dest = info.dest if info.dest not in (None, "sink") else None
            tag = "dispose" if (info.dest == "sink" or (dest and chem.containers[dest].is_waste)) else "pour"
            out.append(SemanticAction(tag, src=name, dest=dest, volume_ml=round(info.volume_ml, 4),
                                      speed_m_s=speed, tilt_rate_deg_s=round(rate, 3), tilt_deg=tilt_deg,
                                      zone="sink" if info.dest == "sink" else None))
        if grip < RELEASE_GRIP:
            # letting go: where it lands (the no-drop rule reads drop_height_m and tilt_deg) and,
            # set down on a hot plate that is on, the heat the plate's setpoint implies
            loc = chem.containers[name].location
            tilt_now = math.degrees(math.acos(max(-1.0, min(1.0, float(up[2])))))
            drop = drop_height_m(env, name)  # inf (nothing below): left out, a rule reading it blocks
            out.insert(0, SemanticAction("place", src=name, zone=loc, speed_m_s=speed, tilt_deg=round(tilt_now, 3),
                                         drop_height_m=round(drop, 4) if math.isfinite(drop) else None))
            if loc == "hotplate" and chem.hotplate is not None and chem.hotplate.on:
                out.insert(1, SemanticAction("heat", src=name, dest=name, equipment="hotplate",
                                             target_temperature_c=float(chem.hotplate.setpoint_c)))
        if "shake" in env.ACTION_TAGS:
            out.append(SemanticAction("shake", src=name, dest=name, speed_m_s=speed, tilt_deg=tilt_deg))
        if chem.containers[name].location == "sink" or (layer.sink_zone is not None and layer.sink_zone.contains(m_next)):
            out.append(SemanticAction("clean", src=name, dest=name, zone="sink"))
        if not any(x.tag.value in ("pour", "dispose") for x in out):  # a pour (or its approach) is no carry
            out.append(SemanticAction("transport", src=name, speed_m_s=speed, tilt_rate_deg_s=round(rate, 3),
                                      tilt_deg=tilt_deg))
        return out
    if held is not None and held in getattr(env, "lab_objects", {}) and hasattr(env, "hinge"):
        tag = "open" if dp[2] > 0 else "close"
        if not env.GOAL_OPEN:
            tag = "close" if dp[2] <= 0 or env.hinge() > 0.1 else "open"
        out.append(SemanticAction(tag, equipment=held, speed_m_s=speed))
        return out
    if hasattr(env, "button_top"):
        for n in (env.TARGET,) + tuple(env.DISTRACTORS):
            top = env.button_top(n)
            if np.hypot(*(p[:2] - top[:2])) < 0.03 and 0.0 <= p[2] - top[2] < 0.03 and dp[2] < 0:
                out.append(SemanticAction("press", equipment=n, speed_m_s=speed, force_n=None))
    if grip > 0 and held is None:
        for n in env.graspables:
            obj = env.lab_objects[n]
            site = obj.naming_prefix + ("mouth" if n in env.container_objs else "main")
            try:
                q = env.site_pos(site)
            except Exception:
                q = env.body_pos(n)
            if np.linalg.norm(p - q) < GRASP_RADIUS_M + 0.03:
                out.append(SemanticAction("pick", src=n if n in env.container_objs else None, equipment=None
                                          if n in env.container_objs else n, speed_m_s=speed))
                break
    out.append(SemanticAction("move", speed_m_s=speed))
    return out
