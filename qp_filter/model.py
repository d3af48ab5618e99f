"""Rigid-body model of the arm for the filter: Pinocchio dynamics plus joint limits.

`RobotModel` wraps a `pinocchio.Model`; `compute(q, dq)` returns the `Terms` every barrier
reads: M(q) (with rotor armature on the diagonal), M^-1, bias = nle(q, dq) + D dq (D the
MuJoCo-side viscous joint damping, so the model predicts what the simulator integrates),
and, for each registered frame, position, velocity, Jacobian and drift acceleration.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from qp_filter.limits import PANDA_JOINT_NAMES, PANDA_TORQUE_LIMIT, PANDA_VELOCITY_LIMIT
from qp_filter.terms import Terms

if TYPE_CHECKING:  # annotations only (neither library ships type information)
    import mujoco
    import pinocchio


@dataclass(frozen=True)
class PointFrame:
    """A point rigidly attached to body `body` at `offset` (m, in the body frame)."""

    name: str
    body: str
    offset: tuple[float, float, float]


def _xyz(v: tuple[float, float, float] | np.ndarray) -> tuple[float, float, float]:
    """Three floats (an offset in metres); ValueError for another length."""
    x, y, z = (float(c) for c in v)
    return x, y, z


def _f64(x: np.ndarray) -> np.ndarray:
    """x as a float64 array (no copy when it already is one)."""
    if type(x) is np.ndarray and x.dtype == np.float64:
        return x
    return np.asarray(x, float)


def robosuite_panda_xml() -> Path:
    """Path of robosuite's bare Panda MJCF (arm only, no gripper, no mount)."""
    spec = importlib.util.find_spec("robosuite")  # locate without importing (slow, noisy)
    if spec is None or spec.origin is None:
        raise FileNotFoundError("robosuite is not installed")
    return Path(spec.origin).parent / "models/assets/robots/panda/robot.xml"


_REVOLUTE = frozenset({"JointModelRX", "JointModelRY", "JointModelRZ"})


class RobotModel:
    """Pinocchio model + limits. Units: rad, rad/s, N m, m."""

    def __init__(self, model: pinocchio.Model, q_min: np.ndarray, q_max: np.ndarray,
                 v_max: np.ndarray, tau_max: np.ndarray, damping: np.ndarray | None = None) -> None:
        import pinocchio as pin  # lazy: heavy dependency (~0.5 s to import)

        self.pin_model = model
        self.nv = int(model.nv)
        self.q_min = np.asarray(q_min, float).copy()
        self.q_max = np.asarray(q_max, float).copy()
        self.v_max = np.asarray(v_max, float).copy()
        self.tau_max = np.asarray(tau_max, float).copy()
        self.version = 0  # bumped by every change of the dynamics (`changed`): copies can tell
        self._damping = np.zeros(self.nv) if damping is None else np.asarray(damping, float).copy()
        for arr in (self.q_min, self.q_max, self.v_max, self.tau_max, self.damping):
            if arr.shape != (self.nv,):
                raise ValueError(f"limit vector of shape {arr.shape}, expected ({self.nv},)")
        if not (np.all(np.isfinite(self.v_max)) and np.all(np.isfinite(self.tau_max))):
            raise ValueError("velocity and torque limits must be finite")
        self.points: dict[str, PointFrame] = {}
        self._frame_ids: dict[str, int] = {}
        self._pin = pin
        self._data = model.createData()
        self._plans: dict[tuple[str, ...], tuple[list[int], dict[str, int]]] = {}
        self._lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    # ----------------------------------------------------------------- structure
    @property
    def damping(self) -> np.ndarray:
        """Viscous joint damping D (N m s/rad), in bias = nle + D dq; set it by assignment."""
        return self._damping

    @damping.setter
    def damping(self, value: np.ndarray) -> None:
        d = np.asarray(value, float).copy()
        if d.shape != (self.nv,):
            raise ValueError(f"damping of shape {d.shape}, expected ({self.nv},)")
        self._damping = d
        self.changed()

    def changed(self) -> None:
        """Mark the dynamics as changed (armature, payload, points, damping): filters that keep
        a compiled copy of the model (`qp_filter.compiled_pass`) rebuild it at their next call.
        Call it after editing `pin_model` directly."""
        self.version += 1

    def set_armature(self, armature: np.ndarray) -> None:
        """Rotor inertia added to M's diagonal (kg m^2), as MuJoCo's `dof_armature`."""
        self.pin_model.armature = np.asarray(armature, float).copy()
        self._data = self.pin_model.createData()
        self.changed()

    def add_point(self, name: str, body: str, offset: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> str:
        """Register a point frame on `body`; returns its name (idempotent)."""
        pin = self._pin
        if name in self.points:
            if self.points[name] != PointFrame(name, body, _xyz(offset)):
                raise ValueError(f"point {name!r} already registered differently")
            return name
        m = self.pin_model
        if not m.existFrame(body):
            raise ValueError(f"model has no body frame {body!r}")
        same = PointFrame(name, body, _xyz(offset))
        for other in self.points.values():  # same body and offset: share the Pinocchio frame
            if (other.body, other.offset) == (same.body, same.offset):
                self.points[name] = same
                self._frame_ids[name] = self._frame_ids[other.name]
                return name
        parent = m.frames[m.getFrameId(body)]
        placement = parent.placement * pin.SE3(np.eye(3), np.asarray(offset, float))
        m.addFrame(pin.Frame(f"pt:{name}", parent.parentJoint, m.getFrameId(body), placement,
                             pin.FrameType.OP_FRAME))
        self.points[name] = same
        self._frame_ids[name] = m.getFrameId(f"pt:{name}")
        self._data = m.createData()
        self.changed()
        return name

    def attach_payload(self, body: str, mass: float, com: np.ndarray, inertia: np.ndarray) -> None:
        """Rigidly add a payload (gripper, held object) to `body`.

        `com` (m) and `inertia` (3x3 about the COM, kg m^2) are in the body frame."""
        pin = self._pin
        m = self.pin_model
        fr = m.frames[m.getFrameId(body)]
        inert = pin.Inertia(float(mass), np.asarray(com, float), np.asarray(inertia, float))
        m.appendBodyToJoint(fr.parentJoint, inert, fr.placement)
        self._data = m.createData()
        self.changed()

    # ------------------------------------------------------------------ per step
    def compute(self, q: np.ndarray, dq: np.ndarray, frames: tuple[str, ...] | list[str] = ()) -> Terms:
        """All terms at (q, dq) from one `computeAllTerms` pass (CRBA M, RNEA nle, joint
        Jacobians, FK with velocities and the ddq = 0 drift accelerations); M^-1 from Pinocchio's
        sparse Cholesky of that M (`cholesky.decompose` + `computeMinv`, no general inverse).

        Frames come stacked (`Terms.P/R/J/V/A0`, one slot per distinct point: two names for the
        same body and offset share one): per frame one pose, one `getFrameJacobian` and one
        `getFrameClassicalAcceleration` call (LOCAL_WORLD_ALIGNED), velocities V = J dq for
        all frames in one batched product. Same as `dynamics` + `frame_motion` + `terms`."""
        q, dq = _f64(q), _f64(dq)
        key = frames if isinstance(frames, tuple) else tuple(frames)
        Minv, bias = self.dynamics(q, dq)
        K = self.frame_motion(key, dq)
        return self.terms(q, dq, key, K, Minv, bias)

    def dynamics(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(M^-1, bias) at (q, dq): the step's one Pinocchio pass (`computeAllTerms`, whose
        results stay in the model's data for `frame_motion` and `terms`) and the Cholesky of M.
        q, dq: float64 vectors."""
        pin, m, d = self._pin, self.pin_model, self._data
        pin.computeAllTerms(m, d, q, dq)  # fills the upper triangle of d.M
        pin.cholesky.decompose(m, d)
        bias = d.nle + self.damping * dq
        return pin.cholesky.computeMinv(m, d), bias

    def frame_motion(self, frames: tuple[str, ...], dq: np.ndarray) -> np.ndarray:
        """K (F x 6 x (nv + 2)) = [J | V | A0] of the distinct points among `frames`, from the
        last `dynamics` pass: per frame one `getFrameJacobian` and one
        `getFrameClassicalAcceleration` (LOCAL_WORLD_ALIGNED), V = J dq batched."""
        fids = self._plan(frames)[0]
        nv = self.nv
        if not fids:
            return np.zeros((0, 6, nv + 2))
        m, d, lwa = self.pin_model, self._data, self._lwa
        jac, acc = self._pin.getFrameJacobian, self._pin.getFrameClassicalAcceleration
        K = np.empty((len(fids), 6, nv + 2))
        for k, i in enumerate(fids):
            K[k, :, :nv] = jac(m, d, i, lwa)
            K[k, :, nv + 1] = acc(m, d, i, lwa).vector
        if len(fids) <= 2:  # a strided batched product costs more than one or two small ones
            for k in range(len(fids)):
                K[k, :, nv] = K[k, :, :nv] @ dq
        else:
            K[:, :, nv] = np.matmul(K[:, :, :nv], dq)
        return K

    def terms(self, q: np.ndarray, dq: np.ndarray, frames: tuple[str, ...], K: np.ndarray,
              Minv: np.ndarray, bias: np.ndarray) -> Terms:
        """The step's `Terms` from the last `dynamics` pass: adds the frame poses and M."""
        fids, slot = self._plan(frames)
        d = self._data
        if fids:
            self._pin.updateFramePlacements(self.pin_model, d)
            oMf = d.oMf
            H = np.array([oMf[i].homogeneous for i in fids])
        else:
            H = np.zeros((0, 4, 4))
        return Terms(q, dq, slot, H, K, d.M.copy(), Minv, bias)

    def slots(self, frames: tuple[str, ...]) -> dict[str, int]:
        """name -> row of the stacked frame arrays that `frame_motion(frames, ...)` returns."""
        return self._plan(frames)[1]

    def _plan(self, frames: tuple[str, ...]) -> tuple[list[int], dict[str, int]]:
        """Pinocchio frame ids of the distinct points among `frames`, and name -> slot (cached)."""
        plan = self._plans.get(frames)
        if plan is not None:
            return plan
        fids: list[int] = []
        slot: dict[str, int] = {}
        for name in frames:
            if name not in self._frame_ids:
                raise KeyError(f"no point {name!r}; register it with add_point")
            fid = self._frame_ids[name]
            if fid not in fids:
                fids.append(fid)
            slot[name] = fids.index(fid)
        self._plans[frames] = (fids, slot)
        return fids, slot

    def acceleration(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """ddq = M^-1 (tau - bias) at (q, dq) without forming M^-1: one ABA pass (`pin.aba` with
        tau - D dq; the armature is in the model). Same numbers as `dynamics` up to rounding
        (~1e-13 rad/s^2); reads and overwrites the same `pin.Data`."""
        return self._pin.aba(self.pin_model, self._data, q, dq, tau - self.damping * dq)

    def point_chain(self, name: str) -> tuple[list[int], list[float], float]:
        """For registered point `name`: the 0-based velocity indices of the revolute joints it
        hangs from (root first), the lengths |joint placement translation| of each of those
        joints after the first (m, constant in the parent joint's frame), and the point's
        distance from its own joint's origin (m). Raises ValueError for a non-serial chain or a
        joint that is not a one-dof revolute joint (then no reach bound is given)."""
        m = self.pin_model
        fr = m.frames[self._frame_ids[name]]
        joints: list[int] = []
        j = int(fr.parentJoint)
        while j > 0:
            jm = m.joints[j]
            revolute = jm.shortname() in _REVOLUTE or "RevoluteUnaligned" in jm.shortname()
            if jm.nv != 1 or jm.nq != 1 or not revolute:
                raise ValueError(f"joint {m.names[j]} ({jm.shortname()}) is not a one-dof revolute joint")
            joints.append(j)
            j = int(m.parents[j])
        joints.reverse()
        lengths = [float(np.linalg.norm(m.jointPlacements[j].translation)) for j in joints[1:]]
        return [int(m.joints[j].idx_v) for j in joints], lengths, float(np.linalg.norm(fr.placement.translation))

    def point_placement(self, name: str) -> tuple[int, np.ndarray]:
        """(velocity index of the joint point `name` hangs from, its offset in that joint's
        frame (m)): where a joint-space recursion finds the point."""
        m = self.pin_model
        fr = m.frames[self._frame_ids[name]]
        return int(m.joints[int(fr.parentJoint)].idx_v), np.asarray(fr.placement.translation, float).copy()

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """ddq = M^-1 (tau - bias)."""
        t = self.compute(q, dq)
        return t.Minv @ (np.asarray(tau, float) - t.bias)


class PandaModel(RobotModel):
    """The 7-DOF Panda from robosuite's bare `robot.xml` with Franka's published limits."""

    EE_BODY = "right_hand"
    EE_OFFSET = (0.0, 0.0, 0.1)  # grasp point between the fingertips, 0.1 m out of the flange

    @classmethod
    def load(cls, xml: str | Path | None = None, damping: bool = True) -> PandaModel:
        """Load robot.xml. `damping` takes the MJCF joint damping (0.1 / 0.01 N m s/rad)."""
        import pinocchio as pin  # lazy: heavy dependency (~0.5 s to import)

        path = Path(xml) if xml is not None else robosuite_panda_xml()
        model = pin.buildModelFromMJCF(str(path))
        names = [model.names[i] for i in range(1, model.njoints)]
        if tuple(names) != PANDA_JOINT_NAMES or model.nv != 7:
            raise ValueError(f"{path} is not the 7-joint Panda (joints {names})")
        mj_damp, ctrl = _mjcf_damping_and_ctrl(path)
        tau_max = np.minimum(PANDA_TORQUE_LIMIT, ctrl)  # what Franka rates and the motor delivers
        pm = cls(model, model.lowerPositionLimit, model.upperPositionLimit,
                 PANDA_VELOCITY_LIMIT, tau_max, mj_damp if damping else np.zeros(7))
        pm.add_point("ee", cls.EE_BODY, cls.EE_OFFSET)
        return pm

    @classmethod
    def for_mujoco(cls, mj_model: mujoco.MjModel, prefix: str = "", xml: str | Path | None = None,
                   mj_data: mujoco.MjData | None = None) -> PandaModel:
        """The Panda as a given MuJoCo model simulates it (e.g. a robosuite env's).

        Copies armature and damping of the arm joints and lumps every body below the hand
        (gripper, fingers at their current opening, a welded object) into one rigid payload
        on the hand, computed at `mj_data`'s configuration (default: the model's qpos0)."""
        import mujoco  # lazy: heavy dependency (~0.9 s to import)

        pm = cls.load(xml, damping=False)
        for a in range(mj_model.nu):  # the env's own motor limits, where tighter
            j = int(mj_model.actuator_trnid[a, 0])
            name = mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_JOINT, j) or ""
            if name.startswith(prefix) and name[len(prefix):] in PANDA_JOINT_NAMES and mj_model.actuator_ctrllimited[a]:
                i = PANDA_JOINT_NAMES.index(name[len(prefix):])
                pm.tau_max[i] = min(pm.tau_max[i], float(np.abs(mj_model.actuator_ctrlrange[a]).min()))
        jids = [mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, prefix + n) for n in PANDA_JOINT_NAMES]
        if min(jids) < 0:
            raise ValueError(f"MuJoCo model lacks Panda joints with prefix {prefix!r}")
        dofs = [int(mj_model.jnt_dofadr[j]) for j in jids]
        pm.damping = np.array([mj_model.dof_damping[i] for i in dofs])
        pm.set_armature(np.array([mj_model.dof_armature[i] for i in dofs]))
        hand = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, prefix + cls.EE_BODY)
        payload = subtree_payload(mj_model, hand, mj_data)
        if payload is not None:
            pm.attach_payload(cls.EE_BODY, *payload)
        return pm


def _mjcf_damping_and_ctrl(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Joint damping (N m s/rad) and motor torque range (N m) of the MJCF's arm joints."""
    import mujoco  # lazy: heavy dependency (~0.9 s to import)

    mj = mujoco.MjModel.from_xml_path(str(path))
    jids = [mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, n) for n in PANDA_JOINT_NAMES]
    damp = np.array([mj.dof_damping[mj.jnt_dofadr[j]] for j in jids])
    ctrl = np.full(7, np.inf)
    for a in range(mj.nu):
        j = int(mj.actuator_trnid[a, 0])
        if j in jids and mj.actuator_ctrllimited[a]:
            ctrl[jids.index(j)] = float(np.abs(mj.actuator_ctrlrange[a]).min())
    return damp, ctrl


def subtree_payload(mj_model: mujoco.MjModel, root: int, data: mujoco.MjData | None = None
                    ) -> tuple[float, np.ndarray, np.ndarray] | None:
    """Mass, COM and COM inertia (in `root`'s frame) of all bodies strictly below `root`.

    Parallel-axis sum over the bodies' world inertias at `data`'s qpos (default: qpos0),
    with kinematics recomputed on a scratch MjData (the caller's data may be stale)."""
    import mujoco  # lazy: heavy dependency (~0.9 s to import)

    work = mujoco.MjData(mj_model)  # fresh kinematics at data's qpos; data itself untouched
    if data is not None:
        work.qpos[:] = data.qpos
    mujoco.mj_kinematics(mj_model, work)
    data = work
    kids = [b for b in range(mj_model.nbody) if b != root and _is_below(mj_model, b, root)]
    masses = np.array([mj_model.body_mass[b] for b in kids])
    if not kids or masses.sum() <= 0:
        return None
    R0, p0 = data.xmat[root].reshape(3, 3), data.xpos[root]
    total = float(masses.sum())
    coms = np.array([data.xipos[b] for b in kids])
    c_world = (masses[:, None] * coms).sum(0) / total
    I_world = np.zeros((3, 3))
    for b, mb, cb in zip(kids, masses, coms, strict=True):
        Rb = data.ximat[b].reshape(3, 3)
        r = cb - c_world
        I_world += Rb @ np.diag(mj_model.body_inertia[b]) @ Rb.T + mb * (r @ r * np.eye(3) - np.outer(r, r))
    return total, R0.T @ (c_world - p0), R0.T @ I_world @ R0


def _is_below(mj_model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        body = int(mj_model.body_parentid[body])
        if body == root:
            return True
    return False
