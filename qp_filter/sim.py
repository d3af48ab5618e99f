"""Raw MuJoCo simulation of robosuite's bare Panda for fast invariance runs.

1 kHz torque control (motor actuators of robot.xml), contacts off (obstacles are virtual
barrier sets, so no contact forces hide a violation). `probe` measures the barrier inputs
(q, dq and point positions / velocities) from MuJoCo itself, independently of Pinocchio.
"""

from __future__ import annotations

import numpy as np

from qp_filter.model import PointFrame, robosuite_panda_xml
from qp_filter.terms import FrameTerms, ProbeTerms


class PandaSim:
    def __init__(self, dt: float = 1e-3, xml: str | None = None, prefix: str = "") -> None:
        import mujoco  # lazy: heavy dependency (~0.9 s to import)

        self._mj = mujoco
        self.model = mujoco.MjModel.from_xml_path(str(xml or robosuite_panda_xml()))
        self.model.opt.timestep = dt
        self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        self.data = mujoco.MjData(self.model)
        self.dt = dt
        self.prefix = prefix
        self._jacp = np.zeros((3, self.model.nv))
        self._jacr = np.zeros((3, self.model.nv))
        self._body: dict[str, int] = {}

    def add_payload(self, body: str, mass: float, offset: tuple[float, float, float]) -> None:
        """Add a point-like mass (kg) at `offset` in `body` (moves the body's COM and inertia)."""
        mj = self._mj
        b = mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_BODY, self.prefix + body)
        m0, c0 = float(self.model.body_mass[b]), np.array(self.model.body_ipos[b])
        if not np.allclose(self.model.body_iquat[b], [1, 0, 0, 0]):
            raise ValueError("add_payload supports bodies with axis-aligned inertia only")
        c1 = (m0 * c0 + mass * np.asarray(offset)) / (m0 + mass)
        I = np.diag(self.model.body_inertia[b])
        for m, c in ((m0, c0), (mass, np.asarray(offset))):
            r = c - c1
            I = I + m * (r @ r * np.eye(3) - np.outer(r, r))
        I = I + np.diag(np.full(3, 1e-6))  # the payload's own small inertia
        self.model.body_mass[b] = m0 + mass
        self.model.body_ipos[b] = c1
        self.model.body_inertia[b] = np.diag(I)  # stays diagonal: offset along a principal axis
        self.data = mj.MjData(self.model)

    def reset(self, q: np.ndarray, dq: np.ndarray | None = None) -> None:
        self._mj.mj_resetData(self.model, self.data)
        self.data.qpos[:7] = q
        self.data.qvel[:7] = 0.0 if dq is None else dq
        self._mj.mj_forward(self.model, self.data)

    @property
    def q(self) -> np.ndarray:
        return self.data.qpos[:7].copy()

    @property
    def dq(self) -> np.ndarray:
        return self.data.qvel[:7].copy()

    def bias(self) -> np.ndarray:
        """MuJoCo's Coriolis + gravity (qfrc_bias) minus passive (damping) forces."""
        return self.data.qfrc_bias[:7] - self.data.qfrc_passive[:7]

    def step(self, tau: np.ndarray) -> None:
        self.data.ctrl[:7] = tau
        self._mj.mj_step(self.model, self.data)

    def point(self, p: PointFrame, jacobian: bool = True) -> FrameTerms:
        """Point position (and, with `jacobian`, velocities and J) from MuJoCo's state."""
        mj = self._mj
        bid = self._body.get(p.body)
        if bid is None:
            bid = mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_BODY, self.prefix + p.body)
            self._body[p.body] = bid
        R = self.data.xmat[bid].reshape(3, 3)
        pos = self.data.xpos[bid] + R @ np.asarray(p.offset)
        if not jacobian:
            return FrameTerms(p=pos, R=R, v=np.zeros(3), w=np.zeros(3))
        mj.mj_jac(self.model, self.data, self._jacp, self._jacr, pos, bid)
        J = np.vstack([self._jacp[:, :7], self._jacr[:, :7]])
        qd = self.data.qvel[:7]
        return FrameTerms(p=pos, R=R.copy(), v=J[:3] @ qd, w=J[3:] @ qd, J=J)

    def probe(self, points: dict[str, PointFrame], moving: tuple[str, ...] | None = None) -> ProbeTerms:
        """Barrier inputs; velocities only for the points in `moving` (default: all)."""
        return ProbeTerms(q=self.q, dq=self.dq, frames={
            k: self.point(p, moving is None or k in moving) for k, p in points.items()})
