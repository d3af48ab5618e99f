"""The semantic abstraction's pour forecast as it was before the scalar rewrite (numpy 3x3
matrices; commit 7ac4e39 of robosuite_envs/semantic/prediction.py): the reference the tests
compare `robosuite_envs.semantic.prediction.forecast` against (same semantic actions).
Only the forecast is kept here; `dry`, `PourForecast` and the constants are the package's."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from robosuite_envs.chemistry.layer import ChemistryLayer, PourInfo
from robosuite_envs.osc import OSC_TRACKING, ROT_SCALE
from robosuite_envs.semantic.kinematics import body_angvel, exp_so3, tilt_of
from robosuite_envs.semantic.prediction import (APPROACH_REACH_M, LANDING_MARGIN_M, POUR_APPROACH_MIN_ML,
                                                POUR_APPROACH_TILT_DEG, POUR_MARGIN_RAD, PourForecast, dry)


class Pose:
    """The held container after a candidate rotation: tilt (rad), up axis, and its mouth
    m0 + rot (m - p), computed on first use (only the poses that are read need it)."""

    __slots__ = ("_cands", "_mouth", "_rot", "tilt", "up")

    def __init__(self, tilt: float, up: np.ndarray, rot: np.ndarray | None, cands: "_Candidates",
                 mouth: np.ndarray | None = None) -> None:
        self.tilt, self.up, self._rot, self._mouth, self._cands = tilt, up, rot, mouth, cands

    @property
    def mouth(self) -> np.ndarray:
        if self._mouth is None:
            assert self._rot is not None
            self._mouth = self._cands.m0 + self._rot @ self._cands.rel
        return self._mouth


class _Candidates:
    """The held container's poses under candidate rotations, keeping the steepest seen."""

    def __init__(self, env: Any, layer: ChemistryLayer, name: str, up: np.ndarray, mouth: np.ndarray,
                 p: np.ndarray, m0: np.ndarray, accel: float, dt: float) -> None:
        self.env, self.layer, self.name = env, layer, name
        self.up, self.rel, self.m0 = up, mouth - p, m0
        self.accel, self.dt = accel, dt
        self.steepest = Pose(-1.0, up, None, self, mouth)

    def pose(self, rot: np.ndarray) -> Pose:
        up_n = rot @ self.up
        c = Pose(tilt_of(float(up_n[2])), up_n, rot, self)
        if c.tilt > self.steepest.tilt:
            self.steepest = c
        return c

    def volume(self, c: Pose) -> tuple[float, float]:
        """(effective tilt, outflow mL) at pose c (`ChemistryLayer.pour_volume`)."""
        return self.layer.pour_volume(self.name, c.tilt, self.accel, self.dt)

    def info(self, c: Pose, eff_vol: tuple[float, float]) -> PourInfo:
        """The pour at pose c with its volume known, spout included, receiver left out (as
        `predict_pour(..., find_dest=False)`)."""
        spout = self.layer.spout_point(c.mouth, c.up, self.layer.containers[self.name].geom.mouth_radius_m)
        return PourInfo(self.name, eff_vol[0], eff_vol[1], None, spout)

    def pour(self, rot: np.ndarray) -> PourInfo:
        """The predicted pour after `rot`, receiver left out (`with_dest` adds it)."""
        c = self.pose(rot)
        return self.info(c, self.volume(c))

    def with_dest(self, info: PourInfo) -> PourInfo:
        """`info` with its receiver, as `predict_pour` finds it (none when nothing flows)."""
        if not info.volume_ml > 0:
            return info
        assert info.spout is not None  # `info` placed its stream (a flowing pour always does)
        return replace(info, dest=self.layer.receiver(self.env.sim, self.name, info.spout, LANDING_MARGIN_M))


def forecast(env: Any, layer: ChemistryLayer, name: str, p: np.ndarray, dp: np.ndarray,
             rot_cmd: tuple[float, float, float], dt: float, fast_dry: bool) -> PourForecast:
    """The one-step pour forecast of container `name` in hand under the command (dp: goal
    translation m, rot_cmd: the clipped rotation command; the goal rotation is
    dR = exp(ROT_SCALE rot_cmd))."""
    sc = layer.containers[name]
    d = env.sim.data._data
    dR = exp_so3([ROT_SCALE * x for x in rot_cmd])
    up = d.xmat[sc.body_id][2::3].copy()  # the body's z axis (world): column 2 of the row-major R
    m = np.array(d.site_xpos[sc.mouth_site], dtype=np.float64)
    accel = float(getattr(sc, "last_accel", 0.0))  # slosh, as the layer's step
    w = body_angvel(env, name)
    drift = exp_so3(w * dt)
    cands = _Candidates(env, layer, name, up, m, p, p + OSC_TRACKING * dp, accel, dt)
    k = OSC_TRACKING * ROT_SCALE
    track = exp_so3([k * x for x in rot_cmd])
    ud = drift @ up
    # candidate up axes' z without the matrix products: dR, drift, dR drift, track drift,
    # dR drift drift applied to up (the rotations themselves only when needed)
    zs = [float(x @ up) for x in (dR[2], drift[2])] + [float(x @ ud) for x in (dR[2], track[2], dR[2] @ drift)]
    chem_c = layer.chem.containers[name]
    if fast_dry and dry(chem_c, sc.geom, accel, min(zs)):
        info, m_next = _dry_step(cands, zs, dR, drift, track, m)
    else:
        info, m_next = _wet_step(cands, dR, drift, track, accel, dt)
    tilt_deg = round(math.degrees(max(cands.steepest.tilt, 0.0)), 3)
    approach = None
    if info.volume_ml == 0.0 and tilt_deg > POUR_APPROACH_TILT_DEG and chem_c.volume_ml > POUR_APPROACH_MIN_ML:
        s = cands.steepest
        spout = layer.spout_point(s.mouth, s.up, sc.geom.mouth_radius_m)
        approach = layer.receiver(env.sim, name, spout, -APPROACH_REACH_M)
    return PourForecast(name, info, m_next, up, tilt_deg, math.degrees(math.hypot(float(w[0]), float(w[1]))),
                        approach)


def _dry_step(cands: _Candidates, zs: list[float], dR: np.ndarray, drift: np.ndarray, track: np.ndarray,
              m: np.ndarray) -> tuple[PourInfo, np.ndarray]:
    """The exact shortcut of the common carry: not even the steepest candidate, POUR_MARGIN
    further and sloshed, pours, so no prediction would report any outflow; the steepest is
    the first of the least z (as `_Candidates.pose` keeps it)."""
    i = zs.index(min(zs))
    rots = (lambda: dR, lambda: drift, lambda: dR @ drift, lambda: track @ drift, lambda: dR @ drift @ drift)
    rot = rots[i]()
    up_i = rot @ cands.up
    cands.steepest = Pose(tilt_of(float(up_i[2])), up_i, rot, cands)
    return PourInfo(cands.name, 0.0, 0.0, None, None), cands.m0 + dR @ cands.rel


def _wet_step(cands: _Candidates, dR: np.ndarray, drift: np.ndarray, track: np.ndarray, accel: float,
              dt: float) -> tuple[PourInfo, np.ndarray]:
    """Outflow: the largest over the commanded rotation, the drift and both; then its landing
    (or, when nothing flows, the steepest candidate POUR_MARGIN_RAD further)."""
    both = dR @ drift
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
        landing = [cands.with_dest(c) for c in (by_drift, cands.pour(track @ drift)) if c.volume_ml > 0.0]
        if landing:
            miss = [c for c in landing if c.dest is None]
            where = miss[0] if miss else max(landing, key=lambda c: c.volume_ml)
            info = replace(info, dest=where.dest, spout=where.spout)
        else:
            info = cands.with_dest(info)
        return info, m_next
    # about to pour? the wrist turns about one more step after a correction is commanded: the
    # steepest of those and of one more step of drift, POUR_MARGIN further
    cands.pose(track @ drift)
    cands.pose(both @ drift)
    s = cands.steepest
    near = cands.layer.predict_pour(cands.env.sim, cands.name, s.tilt + POUR_MARGIN_RAD, s.up, accel, dt,
                                    mouth=s.mouth, landing_margin=LANDING_MARGIN_M)
    if near.volume_ml > 0.0:
        return near, s.mouth
    return info, m_next
