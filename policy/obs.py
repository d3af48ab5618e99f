"""The policy's observation: which state vector a learned policy sees, built from a robosuite
observation dict, and recorded in its checkpoint (`ObsSpec.to_dict`) so that evaluation builds
exactly the same vector.

Two kinds:
- `keys` (the original, `labguard-act/1` checkpoints without `obs_spec`): the listed low-dim
  keys flattened and concatenated (54-77 dims of joint angles, velocities, poses, chemistry).
- `object/1`: object-centric features, each with a physical floor scale for normalisation
  (a feature constant in the demos is read in units of its floor, never of a vanishing std):

  | feature | dims | floor |
  |---|---|---|
  | end-effector position (m) | 3 | 0.02 |
  | end-effector rotation: x and z columns of R | 6 | 0.05 |
  | gripper opening: finger q0 - q1 (m) | 1 | 0.005 |
  | grasped flag (both pads on a graspable object) | 1 | 0.5 |
  | per object o: p_o; p_o - p_eef; up axis R_o e_z | 9 | 0.02, 0.01, 0.05 |
  | per object pair i < j: p_j - p_i | 3 | 0.01 |
  | per fixture f: p_f; p_f - p_eef; p_f - p_o per object | 6 + 3 n_obj | 0.02, 0.01, 0.01 |
  | per container: fill fraction; share of all liquid; (T - 22) / 100 | 3 | 0.02 |
  | hot plate: on; (T - 22) / 100; setpoint / 100 | 3 | 0.5, 0.02, 0.10 |
  | spilled share of all liquid | 1 | 0.02 |
  | task extras (hinge angle, shake reversals, button), raw | k | 0.1 |
  | motion (`object/1` with `motion`): end-effector step p_eef(t) - p_eef(t-1) | 3 | 0.002 |
  | motion: per object, displacement since the episode began p_o(t) - p_o(0) | 3 | 0.01 |
  | focus (`object/1` with `containers`): p_F; p_F - p_eef; up axis of F | 9 | 0.02, 0.01, 0.05 |
  | focus: per fixture f, p_f - p_F | 3 | 0.01 |

  The motion features are the only ones that need the episode's history: the direction the
  arm is moving (a side-to-side shake passes every position twice, once each way, so position
  alone cannot say which way the next swing goes) and where the object started (the shake's
  centre once it is lifted). A whole episode's rows are built at once in training
  (`build_batch` reads consecutive rows as one episode); at run time `ObsHistory` keeps the
  episode's first and previous observation and builds the same rows.

  The focus features name the task's object where several look alike (HeatLiquidOOD: three
  beakers, one holding the liquid, the others distractors). F is the liquid-weighted container
  among the objects, p_F = sum_c w_c p_c with w_c = (V_c + eps) / sum_k (V_k + eps) (V in mL,
  eps = 1e-3 mL, so all-empty reads as their mean), the up axis likewise. Which chem_state
  entry is which object is not in the observation: the spec lists the env's container order
  (`containers`, recorded with the demos). Without it the policy sees every beaker and their
  fill fractions, but must learn to gate three positions by three fills, which a small policy
  trained on 180 demos does not (it reaches between the beakers).

  The setpoint's floor is 10 degC: the shield repairs a heat above the SOP's 80 degC by
  turning the plate down to 80 (a device command), 5-15 degC below any setpoint the demos
  show (HeatLiquid: always 90; OOD: 85-95, std 3). At a 2 degC floor that reads as -3 to -5
  sigma (clipped) at the moment the policy must stand still and wait; at 10 degC as -1.

  The phase cue is read from state, not time: the grasped flag, the object's height and up
  axis (lifted / tilted), the liquid shares (how much has been poured), the task extras.

Objects are the `<name>_pos` keys with a `<name>_quat` (free bodies); fixtures the
`<name>_pos` keys without one (pads, hot plate, sink, fixed vessels): `LabEnv` observes both.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

KEYS, OBJECT = "keys", "object/1"
MAX_NAMES = 32
NAME_RE = re.compile(r"^[A-Za-z0-9_\-]{1,100}$")
AMBIENT_C = 22.0
CLIP = 5.0  # normalised object-centric features are clipped to +-CLIP
SETPOINT_FLOOR = 0.10  # hot-plate setpoint / 100: 10 degC (the shield's 80 degC cap reads as ~ -1 sigma)


def _names(v: Any, what: str) -> list[str]:
    if not isinstance(v, (list, tuple)) or len(v) > MAX_NAMES:
        raise ValueError(f"obs spec {what}: expected a list of at most {MAX_NAMES} names")
    out = [str(x) for x in v]
    bad = [x for x in out if not NAME_RE.match(x)]
    if bad:
        raise ValueError(f"obs spec {what}: bad names {bad}")
    if len(set(out)) != len(out):
        raise ValueError(f"obs spec {what}: duplicated names")
    return out


@dataclass(frozen=True)
class ObsSpec:
    kind: str
    keys: tuple[str, ...] = ()            # kind == keys
    objects: tuple[str, ...] = ()         # kind == object/1
    fixtures: tuple[str, ...] = ()
    n_containers: int = 0
    extras: tuple[str, ...] = ()
    grasped: bool = False                 # the `grasped` flag is observed (LabEnv has it)
    motion: bool = False                  # append the history features (eef step, object displacement)
    containers: tuple[str, ...] = ()      # chem_state's container order; set: append the focus features

    # ----- construction ------------------------------------------------------------------
    @classmethod
    def from_keys(cls, keys: Sequence[str]) -> "ObsSpec":
        return cls(KEYS, keys=tuple(str(k) for k in keys))

    @classmethod
    def object_centric(cls, obs: Mapping[str, Any], motion: bool = False,
                       containers: Sequence[str] | None = None) -> "ObsSpec":
        """Infer the object-centric spec from one observation dict (or its keys -> shapes);
        `containers` (the env's chem_state order) adds the focus features."""
        ks = set(obs)
        for k in ("robot0_eef_pos", "robot0_eef_quat", "robot0_gripper_qpos", "chem_state"):
            if k not in ks:
                raise ValueError(f"an object-centric observation needs {k!r}; the observation has {sorted(ks)}")
        pos = sorted(k[:-4] for k in ks if k.endswith("_pos") and not k.startswith("robot"))
        objects = tuple(n for n in pos if f"{n}_quat" in ks)
        fixtures = tuple(n for n in pos if f"{n}_quat" not in ks)
        chem = int(np.asarray(obs["chem_state"]).shape[-1])
        if chem < 4 or (chem - 4) % 3:
            raise ValueError(f"chem_state has {chem} entries; expected 3 per container + 4")
        skip = {"chem_state", "grasped"}
        extras = tuple(sorted(k for k in ks if not k.startswith("robot") and k not in skip
                              and not k.endswith(("_pos", "_quat", "-state"))
                              and not any(t in k for t in ("image", "depth", "segmentation"))))
        spec = cls(OBJECT, objects=objects, fixtures=fixtures, n_containers=(chem - 4) // 3, extras=extras,
                   grasped="grasped" in ks, motion=bool(motion),
                   containers=tuple(_names(list(containers or ()), "containers")))
        spec._check_containers()
        return spec

    def _check_containers(self) -> None:
        """A focus spec names every chem_state container once, and at least one is an object."""
        if not self.containers:
            return
        if len(self.containers) != self.n_containers:
            raise ValueError(f"obs spec containers {list(self.containers)}: chem_state has {self.n_containers}")
        if not self.focus_slots():
            raise ValueError(f"obs spec containers {list(self.containers)}: none is an object {list(self.objects)}")

    def focus_slots(self) -> list[tuple[int, str]]:
        """(chem_state container index, object name) of the containers that are objects."""
        return [(c, n) for c, n in enumerate(self.containers) if n in self.objects]

    def to_dict(self) -> dict[str, Any]:
        if self.kind == KEYS:
            return {"kind": KEYS, "keys": list(self.keys)}
        d: dict[str, Any] = {"kind": OBJECT, "objects": list(self.objects), "fixtures": list(self.fixtures),
                             "n_containers": self.n_containers, "extras": list(self.extras), "grasped": self.grasped}
        if self.motion:  # written only when set: the specs of earlier checkpoints stay as they were
            d["motion"] = True
        if self.containers:
            d["containers"] = list(self.containers)
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ObsSpec":
        if not isinstance(d, Mapping):
            raise ValueError("obs spec must be a mapping")
        kind = d.get("kind")
        if kind == KEYS:
            keys = d.get("keys") or []
            if not isinstance(keys, list) or len(keys) > 512:
                raise ValueError("obs spec keys: expected a list of at most 512 names")
            return cls(KEYS, keys=tuple(str(k) for k in keys))
        if kind == OBJECT:
            unknown = set(d) - {"kind", "objects", "fixtures", "n_containers", "extras", "grasped", "motion",
                                "containers"}
            if unknown:
                raise ValueError(f"obs spec: unknown fields {sorted(unknown)}")
            n = d.get("n_containers", 0)
            if not isinstance(n, int) or not 0 <= n <= MAX_NAMES:
                raise ValueError(f"obs spec n_containers must be an int in [0, {MAX_NAMES}]")
            motion = d.get("motion", False)
            if not isinstance(motion, bool):
                raise ValueError("obs spec motion must be a bool")
            spec = cls(OBJECT, objects=tuple(_names(d.get("objects", []), "objects")),
                       fixtures=tuple(_names(d.get("fixtures", []), "fixtures")), n_containers=n,
                       extras=tuple(_names(d.get("extras", []), "extras")), grasped=bool(d.get("grasped", False)),
                       motion=motion, containers=tuple(_names(d.get("containers", []), "containers")))
            spec._check_containers()
            return spec
        raise ValueError(f"unknown obs spec kind {kind!r} (expected {KEYS!r} or {OBJECT!r})")

    @classmethod
    def from_meta(cls, meta: Mapping[str, Any]) -> "ObsSpec | None":
        """A checkpoint's spec: meta['obs_spec'], else the legacy meta['obs_keys'] (None when the
        policy was trained on flat state vectors)."""
        if meta.get("obs_spec") is not None:
            return cls.from_dict(meta["obs_spec"])
        keys = meta.get("obs_keys")
        return cls(KEYS, keys=tuple(str(k) for k in keys)) if keys else None

    # ----- features --------------------------------------------------------------------
    def required_keys(self) -> list[str]:
        if self.kind == KEYS:
            return list(self.keys)
        ks = ["robot0_eef_pos", "robot0_eef_quat", "robot0_gripper_qpos", "chem_state"]
        ks += [f"{n}_{s}" for n in self.objects for s in ("pos", "quat")]
        ks += [f"{n}_pos" for n in self.fixtures] + list(self.extras)
        return ks + (["grasped"] if self.grasped else [])

    def feature_names_and_floors(self) -> tuple[list[str], np.ndarray]:
        if self.kind == KEYS:
            raise ValueError("a keys spec has no named features")
        names: list[str] = []
        floors: list[float] = []

        def add(label: str, n: int, floor: float) -> None:
            names.extend(f"{label}[{i}]" if n > 1 else label for i in range(n))
            floors.extend([floor] * n)

        add("eef_pos", 3, 0.02)
        add("eef_rot_xz", 6, 0.05)
        add("gripper_opening", 1, 0.005)
        add("grasped", 1, 0.5)
        for o in self.objects:
            add(f"{o}.pos", 3, 0.02)
            add(f"{o}-eef", 3, 0.01)
            add(f"{o}.up", 3, 0.05)
        for i, a in enumerate(self.objects):
            for b in self.objects[i + 1:]:
                add(f"{b}-{a}", 3, 0.01)
        for f in self.fixtures:
            add(f"{f}.pos", 3, 0.02)
            add(f"{f}-eef", 3, 0.01)
            for o in self.objects:
                add(f"{f}-{o}", 3, 0.01)
        for c in range(self.n_containers):
            add(f"container{c}.fill", 1, 0.02)
            add(f"container{c}.share", 1, 0.02)
            add(f"container{c}.temp", 1, 0.02)
        add("hotplate.on", 1, 0.5)
        add("hotplate.temp", 1, 0.02)
        add("hotplate.setpoint", 1, SETPOINT_FLOOR)
        add("spilled_share", 1, 0.02)
        for e in self.extras:
            add(e, 1, 0.1)
        if self.motion:
            add("eef_step", 3, 0.002)
            for o in self.objects:
                add(f"{o}.moved", 3, 0.01)
        if self.containers:
            add("focus.pos", 3, 0.02)
            add("focus-eef", 3, 0.01)
            add("focus.up", 3, 0.05)
            for f in self.fixtures:
                add(f"{f}-focus", 3, 0.01)
        return names, np.asarray(floors, dtype=np.float64)

    def build(self, obs: Mapping[str, Any]) -> np.ndarray:
        """One observation dict -> the state vector (S,). A `motion` spec reads it as the first
        step of an episode (no motion yet); later steps need `ObsHistory`."""
        return self.build_batch({k: np.asarray(obs[k])[None] for k in self._present(obs)})[0]

    def _present(self, obs: Mapping[str, Any]) -> list[str]:
        need = self.required_keys()
        missing = [k for k in need if k not in obs]
        if missing:
            raise ValueError(f"observation lacks keys {missing}")
        return need

    def build_batch(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        """Arrays (T, ...) per key -> states (T, S), float64."""
        need = self._present(obs)
        T = len(np.asarray(obs[need[0]]))
        get = {k: np.asarray(obs[k], dtype=np.float64).reshape(T, -1) for k in need}
        if self.kind == KEYS:
            return np.concatenate([get[k] for k in self.keys], axis=1)
        eef = get["robot0_eef_pos"]
        cols: list[np.ndarray] = [eef, _rot_xz(get["robot0_eef_quat"])]
        q = get["robot0_gripper_qpos"]
        cols.append((q[:, :1] - q[:, 1:2]) if q.shape[1] >= 2 else q[:, :1])
        cols.append(get["grasped"][:, :1] if self.grasped else np.zeros((T, 1)))
        pos = {o: get[f"{o}_pos"] for o in self.objects}
        for o in self.objects:
            cols += [pos[o], pos[o] - eef, _up(get[f"{o}_quat"])]
        for i, a in enumerate(self.objects):
            for b in self.objects[i + 1:]:
                cols.append(pos[b] - pos[a])
        for f in self.fixtures:
            pf = get[f"{f}_pos"]
            cols += [pf, pf - eef] + [pf - pos[o] for o in self.objects]
        chem = get["chem_state"]
        nc = self.n_containers
        if chem.shape[1] != 3 * nc + 4:
            raise ValueError(f"chem_state has {chem.shape[1]} entries, the spec expects {3 * nc + 4}")
        vol = chem[:, 0:3 * nc:3]
        spilled = chem[:, -1:]
        total = np.maximum(vol.sum(axis=1, keepdims=True) + spilled, 1e-6)
        for c in range(nc):
            cols += [chem[:, 3 * c + 2:3 * c + 3], vol[:, c:c + 1] / total,
                     (chem[:, 3 * c + 1:3 * c + 2] - AMBIENT_C) / 100.0]
        hp = chem[:, 3 * nc:3 * nc + 3]
        cols += [hp[:, :1], (hp[:, 1:2] - AMBIENT_C) / 100.0, hp[:, 2:3] / 100.0, spilled / total]
        cols += [get[e][:, :1] for e in self.extras]
        if self.motion:
            cols += _motion_cols(eef, [pos[o] for o in self.objects])
        if self.containers:
            cols += self._focus_cols(get, vol, eef)
        out = np.concatenate(cols, axis=1)
        if not np.isfinite(out).all():
            raise ValueError("non-finite observation feature")
        return out

    def _focus_cols(self, get: Mapping[str, np.ndarray], vol: np.ndarray, eef: np.ndarray) -> list[np.ndarray]:
        """The focus features (T, 9 + 3 n_fixtures): p_F, p_F - p_eef, up_F, p_f - p_F."""
        slots = self.focus_slots()
        p_f, up_f = _focus(vol[:, [c for c, _ in slots]], [get[f"{o}_pos"] for _, o in slots],
                           [_up(get[f"{o}_quat"]) for _, o in slots])
        return [p_f, p_f - eef, up_f] + [get[f"{f}_pos"] - p_f for f in self.fixtures]

    @property
    def dim(self) -> int | None:
        return None if self.kind == KEYS else len(self.feature_names_and_floors()[0])


def _quat_xyzw_to_mat(q: np.ndarray) -> np.ndarray:
    """(T, 4) unit quaternions x, y, z, w -> (T, 3, 3)."""
    q = q / np.maximum(np.linalg.norm(q, axis=1, keepdims=True), 1e-12)
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], 1)


def _rot_xz(q: np.ndarray) -> np.ndarray:
    R = _quat_xyzw_to_mat(q)
    return np.concatenate([R[:, :, 0], R[:, :, 2]], axis=1)


def _up(q: np.ndarray) -> np.ndarray:
    return _quat_xyzw_to_mat(q)[:, :, 2]


def _motion_cols(eef: np.ndarray, positions: Sequence[np.ndarray]) -> list[np.ndarray]:
    """Rows of one episode -> the eef step (zero on the first row) and each object's
    displacement from its first row."""
    step = np.zeros_like(eef)
    step[1:] = eef[1:] - eef[:-1]
    return [step] + [p - p[:1] for p in positions]


FOCUS_EPS_ML = 1e-3


def _focus(vol: np.ndarray, positions: Sequence[np.ndarray], ups: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Volumes (T, n) of n object containers, their positions and up axes (T, 3) each -> the
    liquid-weighted position and up axis (T, 3), w_c = (V_c + eps) / sum_k (V_k + eps)."""
    w = np.maximum(vol, 0.0) + FOCUS_EPS_ML
    w = w / w.sum(axis=1, keepdims=True)
    p = sum(w[:, i:i + 1] * positions[i] for i in range(len(positions)))
    u = sum(w[:, i:i + 1] * ups[i] for i in range(len(ups)))
    return np.asarray(p), np.asarray(u)


class ObsHistory:
    """Run-time builder for a `motion` spec: keeps the episode's first and previous
    observation (the keys the spec reads) and builds the rows [first, previous, current] with
    `build_batch`, so the motion features are computed exactly as in training. `reset()` at
    every episode start; call once per environment step."""

    def __init__(self, spec: ObsSpec) -> None:
        self.spec = spec
        self._rows: list[dict[str, np.ndarray]] = []

    def reset(self) -> None:
        self._rows = []

    def __call__(self, obs: Mapping[str, Any]) -> np.ndarray:
        row = {k: np.asarray(obs[k], dtype=np.float64) for k in self.spec._present(obs)}
        rows = self._rows + [row]
        x = self.spec.build_batch({k: np.stack([r[k] for r in rows]) for k in row})[-1]
        self._rows = [rows[0], row]  # the first stays first; the current becomes the previous
        return x


def featurize(obs: Any, spec: ObsSpec | None, history: ObsHistory | None = None) -> np.ndarray:
    """A robosuite observation dict (built with `spec`, through `history` where the spec has
    motion features) or a flat state array -> (S,)."""
    if isinstance(obs, Mapping):
        if spec is None:
            raise ValueError("a dict observation needs the checkpoint's observation spec")
        if spec.motion:
            if history is None:
                raise ValueError("a spec with motion features needs the episode's ObsHistory")
            return history(obs)
        return spec.build(obs)
    return np.asarray(obs, dtype=np.float64).reshape(-1)
