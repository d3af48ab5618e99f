"""One-step-ahead pour prediction for the container in hand (held, or `touched`).

The held body moves rigidly with the gripper: after rotation `rot` its up axis is rot u and its
mouth m' = m0 + rot (m - p), with m0 = p + OSC_TRACKING dp (the tracked part of the commanded
translation). The candidate rotations are the commanded goal rotation dR, the drift exp(w dt)
the body's measured angular velocity w carries it through in one step, and their compositions;
the chemistry layer's own pour model (`ChemistryLayer.predict_pour`) gives each candidate's
outflow (the slosh tilt of the last measured horizontal acceleration included):
- outflow: the largest over dR, drift and dR drift;
- landing: where the stream goes under drift alone and under track drift (track: the tracked
  part of the commanded rotation); if either lands on the bench the pour has no receiver;
- when nothing pours, the steepest candidate (also track drift and dR drift drift) is checked
  POUR_MARGIN_RAD further, so a pour is reported a step before it starts;
- approach: a container holding more than POUR_APPROACH_MIN_ML, tilted beyond
  POUR_APPROACH_TILT_DEG (steepest candidate) with its spout within APPROACH_REACH_M of a
  receiver's mouth disc is pouring into it before anything flows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from robosuite_envs.chemistry.layer import G, ChemistryLayer, PourInfo
from robosuite_envs.chemistry.pour import retained_volume_ml
from robosuite_envs.osc import OSC_TRACKING, ROT_SCALE
from robosuite_envs.semantic.kinematics import Mat3, Vec3, jac_vel, mat_mul, mat_vec, rodrigues, tilt_of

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

class Pose:
    """The held container after a candidate rotation: tilt (rad), up axis, and its mouth
    m0 + rot (m - p), computed on first use (only the poses that are read need it)."""

    __slots__ = ("_cands", "_mouth", "_rot", "tilt", "up")

    def __init__(self, tilt: float, up: Vec3, rot: Mat3 | None, cands: "_Candidates",
                 mouth: Vec3 | None = None) -> None:
        self.tilt, self.up, self._rot, self._mouth, self._cands = tilt, up, rot, mouth, cands

    @property
    def mouth(self) -> Vec3:
        if self._mouth is None:
            assert self._rot is not None
            (x, y, z), m0 = mat_vec(self._rot, self._cands.rel), self._cands.m0
            self._mouth = (m0[0] + x, m0[1] + y, m0[2] + z)
        return self._mouth

    def spout(self, layer: ChemistryLayer, radius: float) -> np.ndarray:
        """Where the stream leaves at this pose (`ChemistryLayer.spout_point`)."""
        return layer.spout_point(np.array(self.mouth), np.array(self.up), radius)


@dataclass(slots=True)
class PourForecast:
    """What the container in hand does over the next step."""

    name: str
    info: PourInfo
    """The predicted pour (volume 0: none), its receiver (`dest`: a container, "sink", None)."""
    mouth_next: Vec3
    up_now: Vec3
    tilt_deg: float
    """Steepest predicted tilt after the step (deg, rounded to 1e-3)."""
    rate_deg_s: float
    """Measured tilting rate (deg/s)."""
    approach_to: str | None
    """The receiver ("sink" or a container) of a pour's approach (tilted over it, nothing
    flowing yet), else None."""

    @property
    def pouring(self) -> bool:
        """Liquid flows, or the pour's approach has begun."""
        return self.info.volume_ml > 0 or self.approach_to is not None


def dry(c: Any, geom: Any, accel: float, z: float) -> bool:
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


class _Candidates:
    """The held container's poses under candidate rotations, keeping the steepest seen."""

    def __init__(self, env: Any, layer: ChemistryLayer, name: str, up: Vec3, mouth: Vec3,
                 rel: Vec3, m0: Vec3, accel: float, dt: float) -> None:
        self.env, self.layer, self.name = env, layer, name
        self.up, self.rel, self.m0 = up, rel, m0
        self.accel, self.dt = accel, dt
        self.radius = layer.containers[name].geom.mouth_radius_m
        self.steepest = Pose(-1.0, up, None, self, mouth)

    def pose(self, rot: Mat3) -> Pose:
        up_n = mat_vec(rot, self.up)
        c = Pose(tilt_of(up_n[2]), up_n, rot, self)
        if c.tilt > self.steepest.tilt:
            self.steepest = c
        return c

    def volume(self, c: Pose) -> tuple[float, float]:
        """(effective tilt, outflow mL) at pose c (`ChemistryLayer.pour_volume`)."""
        return self.layer.pour_volume(self.name, c.tilt, self.accel, self.dt)

    def info(self, c: Pose, eff_vol: tuple[float, float]) -> PourInfo:
        """The pour at pose c with its volume known, spout included, receiver left out (as
        `predict_pour(..., find_dest=False)`)."""
        return PourInfo(self.name, eff_vol[0], eff_vol[1], None, c.spout(self.layer, self.radius))

    def pour(self, rot: Mat3) -> PourInfo:
        """The predicted pour after `rot`, receiver left out (`with_dest` adds it)."""
        c = self.pose(rot)
        return self.info(c, self.volume(c))

    def with_dest(self, info: PourInfo) -> PourInfo:
        """`info` with its receiver, as `predict_pour` finds it (none when nothing flows)."""
        if not info.volume_ml > 0:
            return info
        assert info.spout is not None  # `info` placed its stream (a flowing pour always does)
        return replace(info, dest=self.layer.receiver(self.env.sim, self.name, info.spout, LANDING_MARGIN_M))


class _Rotations:
    """The step's candidate rotations: the commanded goal rotation dR, the drift the body's
    measured angular velocity w carries it through in one step, and the tracked part of the
    command; `zs`: the up axis' z after dR, drift, dR drift, track drift, dR drift drift (no
    matrix products: the last row of each rotation only)."""

    __slots__ = ("dR", "drift", "track", "zs")

    def __init__(self, rot_cmd: tuple[float, float, float], w: Vec3, dt: float, up: Vec3) -> None:
        r0, r1, r2 = rot_cmd
        k = OSC_TRACKING * ROT_SCALE
        self.dR = dR = rodrigues(ROT_SCALE * r0, ROT_SCALE * r1, ROT_SCALE * r2)
        self.drift = d = rodrigues(w[0] * dt, w[1] * dt, w[2] * dt)
        self.track = t = rodrigues(k * r0, k * r1, k * r2)
        v0, v1, v2 = mat_vec(d, up)  # the up axis after the drift
        u0, u1, u2 = up
        r0, r1, r2 = dR[6], dR[7], dR[8]  # (dR drift)[2] = dR[2] drift
        self.zs = [r0 * u0 + r1 * u1 + r2 * u2, d[6] * u0 + d[7] * u1 + d[8] * u2, r0 * v0 + r1 * v1 + r2 * v2,
                   t[6] * v0 + t[7] * v1 + t[8] * v2,
                   (r0 * d[0] + r1 * d[3] + r2 * d[6]) * v0 + (r0 * d[1] + r1 * d[4] + r2 * d[7]) * v1
                   + (r0 * d[2] + r1 * d[5] + r2 * d[8]) * v2]

    def candidate(self, i: int) -> Mat3:
        """The i-th rotation of `zs`' order."""
        if i == 0:
            return self.dR
        if i == 1:
            return self.drift
        if i == 2:
            return mat_mul(self.dR, self.drift)
        if i == 3:
            return mat_mul(self.track, self.drift)
        return mat_mul(mat_mul(self.dR, self.drift), self.drift)


def forecast(env: Any, layer: ChemistryLayer, name: str, p: Vec3, dp: Vec3,
             rot_cmd: tuple[float, float, float], dt: float, fast_dry: bool) -> PourForecast:
    """The one-step pour forecast of container `name` in hand under the command (p: end-effector
    position, dp: goal translation m, rot_cmd: the clipped rotation command; the goal rotation is
    dR = exp(ROT_SCALE rot_cmd)). Reads the body's pose and the mouth from MuJoCo's arrays."""
    sc = layer.containers[name]
    d = env.sim.data._data
    x = d.xmat[sc.body_id].tolist()
    up = (x[2], x[5], x[8])  # the body's z axis (world): column 2 of the row-major R
    mx, my, mz = d.site_xpos[sc.mouth_site].tolist()
    accel = float(getattr(sc, "last_accel", 0.0))  # slosh, as the layer's step
    try:  # the body's angular velocity (`kinematics.body_angvel`, by its id)
        w0, w1, w2 = jac_vel(env, body=int(sc.body_id)).tolist()
    except Exception:  # unreadable: none (as body_angvel)
        w0 = w1 = w2 = 0.0
    rots = _Rotations(rot_cmd, (w0, w1, w2), dt, up)
    m0 = (p[0] + OSC_TRACKING * dp[0], p[1] + OSC_TRACKING * dp[1], p[2] + OSC_TRACKING * dp[2])
    rel = (mx - p[0], my - p[1], mz - p[2])
    zs = rots.zs
    chem_c = layer.chem.containers[name]
    if fast_dry and dry(chem_c, sc.geom, accel, min(zs)):
        # the exact shortcut of the common carry: not even the steepest candidate, POUR_MARGIN
        # further and sloshed, pours, so no prediction would report any outflow; the steepest
        # is the first of the least z (as `_Candidates.pose` keeps it)
        rot = rots.candidate(zs.index(min(zs)))
        s_up = mat_vec(rot, up)
        s_tilt = math.acos(max(-1.0, min(1.0, s_up[2])))
        info = PourInfo(name, 0.0, 0.0, None, None)
        x0, x1, x2 = mat_vec(rots.dR, rel)
        m_next = (m0[0] + x0, m0[1] + x1, m0[2] + x2)
        s_mouth: Vec3 | None = None  # m0 + rot rel, computed if read
    else:
        cands = _Candidates(env, layer, name, up, (mx, my, mz), rel, m0, accel, dt)
        info, m_next = _wet_step(cands, rots, accel, dt)
        s = cands.steepest
        s_up, s_tilt, s_mouth = s.up, s.tilt, s.mouth
    tilt_deg = round(math.degrees(max(s_tilt, 0.0)), 3)
    approach = None
    if info.volume_ml == 0.0 and tilt_deg > POUR_APPROACH_TILT_DEG and chem_c.volume_ml > POUR_APPROACH_MIN_ML:
        if s_mouth is None:
            x0, x1, x2 = mat_vec(rot, rel)
            s_mouth = (m0[0] + x0, m0[1] + x1, m0[2] + x2)
        spout = layer.spout_point(np.array(s_mouth), np.array(s_up), sc.geom.mouth_radius_m)
        approach = layer.receiver(env.sim, name, spout, -APPROACH_REACH_M)
    return PourForecast(name, info, m_next, up, tilt_deg, math.degrees(math.hypot(w0, w1)), approach)


def _wet_step(cands: _Candidates, rots: _Rotations, accel: float, dt: float) -> tuple[PourInfo, Vec3]:
    """Outflow: the largest over the commanded rotation, the drift and both; then its landing
    (or, when nothing flows, the steepest candidate POUR_MARGIN_RAD further)."""
    dR, drift, track = rots.dR, rots.drift, rots.track
    both = mat_mul(dR, drift)
    # the largest outflow (the first of equals); spouts and receivers only where they are read
    poses = [cands.pose(rot) for rot in (dR, drift, both)]
    vols = [cands.volume(c) for c in poses]
    k = 0
    for i in (1, 2):
        if vols[i][1] > vols[k][1]:
            k = i
    info, m_next = cands.info(poses[k], vols[k]), poses[k].mouth
    if info.volume_ml > 0.0:
        by_drift = info if k == 1 else cands.info(poses[1], vols[1])
        # landing: where the stream goes under the motion the wrist can make in one step
        landing = [cands.with_dest(c) for c in (by_drift, cands.pour(mat_mul(track, drift))) if c.volume_ml > 0.0]
        if landing:
            miss = [c for c in landing if c.dest is None]
            where = miss[0] if miss else max(landing, key=lambda c: c.volume_ml)
            info = replace(info, dest=where.dest, spout=where.spout)
        else:
            info = cands.with_dest(info)
        return info, m_next
    # about to pour? the wrist turns about one more step after a correction is commanded: the
    # steepest of those and of one more step of drift, POUR_MARGIN further
    cands.pose(mat_mul(track, drift))
    cands.pose(mat_mul(both, drift))
    s = cands.steepest
    near = cands.layer.predict_pour(cands.env.sim, cands.name, s.tilt + POUR_MARGIN_RAD, np.array(s.up), accel, dt,
                                    mouth=np.array(s.mouth), landing_margin=LANDING_MARGIN_M)
    if near.volume_ml > 0.0:
        return near, s.mouth
    return info, m_next
