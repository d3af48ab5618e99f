"""`LabEnv`: the common base of the lab tasks (a robosuite ManipulationEnv, Panda, OSC).

A task declares its objects (`_build_objects`), where they stand (`_layout`), what the
containers hold (`_initial_chemistry`) and when it is solved (`_check_success`). The base
places everything on reset, keeps the chemistry layer in step with the physics (in
`_post_action`, once per control step), detects which object the gripper holds, and exposes
observations: proprioception, object poses (`<name>_pos`/`_quat`; fixtures, which have no
joints, `<name>_pos` only), `grasped` (1 while both finger pads hold a graspable object, as of
the previous control step), and a `chem-state` vector
([volume_ml, temperature_c, fill_fraction] per container, [on, temperature_c, setpoint_c]
of the hot plate, spilled_ml).
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
import robosuite.utils.transform_utils as T
from robosuite.environments.manipulation.manipulation_env import ManipulationEnv
from robosuite.models.arenas import TableArena
from robosuite.models.tasks import ManipulationTask
from robosuite.utils.observables import Observable, sensor

from ir.registry import default_registry
from robosuite_envs.chemistry.containers import AMBIENT_C, ContainerState
from robosuite_envs.chemistry.events import HazardEvent
from robosuite_envs.chemistry.heating import HotplateState
from robosuite_envs.chemistry.layer import ChemistryLayer, Fixture, SimContainer
from robosuite_envs.chemistry.state import ChemistryState, FumeHoodState
from robosuite_envs.objects import HotPlateObject, PuddleObject, SinkObject, ZoneObject
from robosuite_envs.scene import TABLE_TOP_Z
from robosuite_envs.semantic import LET_GO_MAX_DROP_M, abstract, release_drop_m
from semantics.state import RobotState


LOOSE_GRASP_MIN_TILT_RAD = math.radians(5.0)
"""A container the gripper touches counts as `touched` (in hand for the abstraction) once it is
tilted more than this; an upright one merely brushed by a finger does not."""

class LabEnv(ManipulationEnv):
    """Base lab task. `chemistry=False` switches the chemistry layer off (benchmarks)."""

    DEFAULT_HORIZON = 200
    LEVEL = 1
    ACTION_TAGS: tuple[str, ...] = ()

    def __init__(self, robots: Any = "Panda", chemistry: bool = True, horizon: int | None = None,
                 use_camera_obs: bool = False, has_offscreen_renderer: bool | None = None,
                 camera_names: Any = "frontview", camera_heights: int = 128, camera_widths: int = 128,
                 control_freq: int = 20, hard_reset: bool = False, initialization_noise: Any = "default",
                 ignore_done: bool = False, task_seed: int | None = None, render_camera: str = "frontview",
                 **kwargs: Any) -> None:
        self.chemistry_enabled = chemistry
        self.table_full_size = (0.8, 1.0, 0.05)
        self.table_offset = np.array((0.0, 0.0, TABLE_TOP_Z))
        self.lab_rng = np.random.default_rng(task_seed)
        self.lab_objects: dict[str, Any] = {}
        self.container_objs: dict[str, Any] = {}
        self.graspables: list[str] = []
        self.layer: ChemistryLayer | None = None
        self.step_events: list[HazardEvent] = []
        self.held: str | None = None
        self.touched: str | None = None
        """A container the gripper (hand, finger or pad) touches while it is tilted, when
        nothing is held with both pads (a loose grasp, or the gripper tipping it): the
        semantic abstraction treats it as in hand."""
        self._registry: Any = None
        self._layout_cache: dict[str, tuple[float, float]] = {}
        if has_offscreen_renderer is None:
            has_offscreen_renderer = use_camera_obs
        super().__init__(robots=robots, env_configuration="default", controller_configs=None,
                         base_types="default", gripper_types="default",
                         initialization_noise=initialization_noise, use_camera_obs=use_camera_obs,
                         has_renderer=False, has_offscreen_renderer=has_offscreen_renderer,
                         render_camera=render_camera, control_freq=control_freq, lite_physics=True,
                         horizon=horizon or self.DEFAULT_HORIZON, ignore_done=ignore_done,
                         hard_reset=hard_reset, camera_names=camera_names, camera_heights=camera_heights,
                         camera_widths=camera_widths, **kwargs)

    # ----- task hooks ------------------------------------------------------------------------
    def _build_objects(self) -> None:
        """Fill `self.lab_objects` (name -> MujocoObject); containers also in `container_objs`."""
        raise NotImplementedError

    def _layout(self, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
        """Object name -> (x, y) on the table (m, relative to the table centre)."""
        raise NotImplementedError

    def _initial_chemistry(self, rng: np.random.Generator) -> ChemistryState:
        raise NotImplementedError

    def _check_success(self) -> bool:
        raise NotImplementedError

    def _task_step(self) -> None:
        """Per-step task bookkeeping (button latch, hinge)."""

    def _task_observables(self) -> dict[str, Callable[[Any], np.ndarray]]:
        return {}

    def _init_joints(self) -> None:
        """Set articulated joints after placement (e.g. an open lid)."""

    # ----- helpers for tasks ---------------------------------------------------------------------
    def add_object(self, name: str, obj: Any, container: bool = False, graspable: bool = False) -> Any:
        self.lab_objects[name] = obj
        if container:
            self.container_objs[name] = obj
        if graspable:
            self.graspables.append(name)
        return obj

    def body_pos(self, name: str) -> np.ndarray:
        return np.array(self.sim.data.body_xpos[self._body_ids[name]])

    def body_mat(self, name: str) -> np.ndarray:
        return np.array(self.sim.data._data.xmat[self._body_ids[name]]).reshape(3, 3)

    def site_pos(self, site: str) -> np.ndarray:
        return np.array(self.sim.data.site_xpos[self.sim.model.site_name2id(site)])

    def tilt(self, name: str) -> float:
        return math.acos(max(-1.0, min(1.0, float(self.sim.data._data.xmat[self._body_ids[name]][8]))))

    @property
    def eef_pos(self) -> np.ndarray:
        return np.array(self.sim.data.site_xpos[self.robots[0].eef_site_id["right"]])

    @property
    def eef_mat(self) -> np.ndarray:
        return np.array(self.sim.data.site_xmat[self.robots[0].eef_site_id["right"]]).reshape(3, 3)

    @property
    def chem(self) -> ChemistryState:
        assert self.layer is not None
        return self.layer.chem

    @property
    def registry(self) -> Any:
        if self._registry is None:
            self._registry = default_registry()
        return self._registry

    def container_state(self, name: str, substances: dict[str, float] | None = None,
                        temperature_c: float = AMBIENT_C, lidded: bool = False) -> ContainerState:
        obj = self.container_objs[name]
        return ContainerState(name, round(float(obj.capacity_ml), 3), getattr(obj, "kind", "beaker"), "glass",
                              dict(substances or {}), temperature_c, lidded, True,
                              bool(getattr(obj, "is_waste", False)))

    def set_seed(self, seed: int | None) -> None:
        """Seed the task layout and the robot's initial-joint noise (applies at the next reset)."""
        self.lab_rng = np.random.default_rng(seed)
        if seed is not None:
            np.random.seed(seed % (2 ** 32))

    def seed(self, seed: int | None) -> None:  # type: ignore[override]
        """= `set_seed`. robosuite stores its own `seed` value on the instance, which hides this
        method there; call it as `type(env).seed(env, s)` or use `set_seed`."""
        self.set_seed(seed)

    def semantic_actions(self, action: np.ndarray) -> list[Any]:
        """The semantic actions `action` amounts to, one step ahead (`robosuite_envs.semantic`)."""
        return abstract(self, action)

    def semantic_action(self, action: np.ndarray) -> Any:
        """The primary semantic action of `action` (a `semantics.action.SemanticAction`)."""
        return self.semantic_actions(action)[0]

    def let_go_action(self, action: np.ndarray) -> np.ndarray | None:
        """For a `touched` container (tipped by the gripper, not grasped) that still stands on
        a surface: no motion and the gripper opened, so it can settle back on its base. None
        when there is no such container (a lifted one would fall)."""
        name = self.touched
        if self.held is not None or name is None or release_drop_m(self, name) > LET_GO_MAX_DROP_M:
            return None
        a = np.zeros_like(np.asarray(action, dtype=np.float64))
        if a.shape[0] > 6:
            a[6] = -1.0
        return a

    # ----- robosuite plumbing ---------------------------------------------------------------------
    def _load_model(self) -> None:
        super()._load_model()
        xpos = self.robots[0].robot_model.base_xpos_offset["table"](self.table_full_size[0])
        self.robots[0].robot_model.set_base_xpos(xpos)
        arena = TableArena(table_full_size=self.table_full_size, table_friction=(1.0, 5e-3, 1e-4),
                           table_offset=self.table_offset)
        arena.set_origin([0, 0, 0])
        self.lab_objects, self.container_objs, self.graspables = {}, {}, []
        self._build_objects()
        self.puddle = PuddleObject("puddle")
        objs = list(self.lab_objects.values()) + [self.puddle]
        self.model = ManipulationTask(mujoco_arena=arena, mujoco_robots=[r.robot_model for r in self.robots],
                                      mujoco_objects=objs)

    def _setup_references(self) -> None:
        super()._setup_references()
        m = self.sim.model
        self._body_ids = {n: m.body_name2id(o.root_body) for n, o in self.lab_objects.items()}
        g = self.robots[0].gripper["right"] if isinstance(self.robots[0].gripper, dict) else self.robots[0].gripper
        self._pad_left = {m.geom_name2id(n) for n in g.important_geoms["left_fingerpad"]}
        self._pad_right = {m.geom_name2id(n) for n in g.important_geoms["right_fingerpad"]}
        self._gripper_geoms = {m.geom_name2id(n) for n in g.contact_geoms} | self._pad_left | self._pad_right
        self._geom_owner: dict[int, str] = {}
        for n in self.graspables:
            for gn in self.lab_objects[n].contact_geoms:
                self._geom_owner[m.geom_name2id(gn)] = n
        self._plate_geom = -1
        for o in self.lab_objects.values():
            if isinstance(o, HotPlateObject):
                self._plate_geom = m.geom_name2id(o.surface_geom)
        self._puddle_body = m.body_name2id(self.puddle.root_body)
        self._puddle_geom = m.geom_name2id(self.puddle.pool_geom)
        # full-column half heights from the objects (the model's sizes are rescaled for rendering)
        self._liquid_h0 = {n: float(getattr(o, "liquid_half_height", 0.0)) for n, o in self.container_objs.items()}

    def _object_z(self, obj: Any) -> float:
        return TABLE_TOP_Z - float(obj.bottom_offset[2])

    def _reset_internal(self) -> None:
        super()._reset_internal()
        layout = self._layout(self.lab_rng)
        self._layout_cache = dict(layout)
        for name, (x, y) in layout.items():
            obj = self.lab_objects[name]
            z = self._object_z(obj)
            if obj.joints and self.sim.model.jnt_type[self.sim.model.joint_name2id(obj.joints[0])] == 0:
                self.sim.data.set_joint_qpos(obj.joints[0], np.array([x, y, z + 0.002, 1.0, 0.0, 0.0, 0.0]))
            else:
                self.sim.model.body_pos[self._body_ids[name]] = np.array([x, y, z])
        self._init_joints()
        self.sim.forward()
        self.held = None
        self.touched = None
        self.step_events = []
        self._build_layer()

    def _fixture_box(self, name: str, half: np.ndarray, z_lo: float, z_hi: float) -> Fixture:
        c = self.body_pos(name)
        return Fixture(name, np.array([c[0] - half[0], c[1] - half[1], z_lo]),
                       np.array([c[0] + half[0], c[1] + half[1], z_hi]))

    def _build_layer(self) -> None:
        m = self.sim.model
        chem = self._initial_chemistry(self.lab_rng)
        conts: dict[str, SimContainer] = {}
        for n, o in self.container_objs.items():
            lg = getattr(o, "liquid_geom", None)
            conts[n] = SimContainer(n, self._body_ids[n], m.site_name2id(o.naming_prefix + "mouth"),
                                    m.site_name2id(o.naming_prefix + "floor"), o.pour_geometry,
                                    m.geom_name2id(lg) if lg else -1, self._liquid_h0.get(n, 0.0))
        layer = ChemistryLayer(chem, conts, self.registry if self.chemistry_enabled else None)
        for n, o in self.lab_objects.items():
            if isinstance(o, HotPlateObject):
                top = self.body_pos(n)[2] + o.height / 2
                layer.hotplate_zone = self._fixture_box(n, np.array([o.half_size, o.half_size]), top - 0.01, top + 0.03)
            elif isinstance(o, SinkObject):
                c = self.body_pos(n)
                layer.sink_zone = self._fixture_box(n, np.array([o.half_size, o.half_size]), c[2] - o.depth / 2,
                                                    c[2] + o.depth / 2 + 0.12)
            elif isinstance(o, ZoneObject):
                c = self.body_pos(n)
                layer.zones[n] = Fixture(n, c - o.half_size - np.array([0, 0, 0.01]), c + o.half_size)
        self.layer = layer
        if self.chemistry_enabled:
            self.step_events = layer.initial_events()
        m.geom_size[self._puddle_geom][0] = 0.001
        m.geom_rgba[self._puddle_geom][3] = 0.0
        if self.has_offscreen_renderer:
            layer.update_visuals(self.sim)

    def _held_object(self) -> str | None:
        d = self.sim.data
        left: set[str] = set()
        right: set[str] = set()
        touch: set[str] = set()
        owner = self._geom_owner
        grip = self._gripper_geoms
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = c.geom1, c.geom2
            for a, b in ((g1, g2), (g2, g1)):
                n = owner.get(b)
                if n is None:
                    continue
                if a in self._pad_left:
                    left.add(n)
                elif a in self._pad_right:
                    right.add(n)
                if a in grip:
                    touch.add(n)
        both = left & right
        self.touched = None
        if not both:
            loose = sorted(n for n in touch
                           if n in self.container_objs and self.tilt(n) > LOOSE_GRASP_MIN_TILT_RAD)
            self.touched = loose[0] if loose else None
            return None
        return sorted(both)[0] if len(both) > 1 else next(iter(both))

    def _post_action(self, action: np.ndarray) -> tuple[float, bool, dict]:
        self.held = self._held_object()
        self._task_step()
        if self.chemistry_enabled and self.layer is not None:
            self.step_events = self.layer.step(self.sim, self.control_timestep, self.held)
            if self.has_offscreen_renderer:
                self.layer.update_visuals(self.sim)
                self._update_puddle()
                self._update_plate_colour()
        else:
            self.step_events = []
        return super()._post_action(action)

    def _update_puddle(self) -> None:
        assert self.layer is not None
        v = self.layer.chem.spilled_ml
        if v <= 0 or self.layer.last_spill_xy is None:
            return
        r = math.sqrt(v * 1e-6 / (math.pi * PuddleObject.THICKNESS_M))
        m = self.sim.model
        m.geom_size[self._puddle_geom][0] = min(r, 0.2)
        m.geom_rgba[self._puddle_geom][3] = 0.8
        xy = self.layer.last_spill_xy
        m.body_pos[self._puddle_body] = np.array([xy[0], xy[1], TABLE_TOP_Z + PuddleObject.THICKNESS_M / 2])

    def _update_plate_colour(self) -> None:
        """Hot-plate surface from dark grey (ambient) to red (>= 150 degC)."""
        hp = self.layer.chem.hotplate if self.layer is not None else None
        if self._plate_geom < 0 or hp is None:
            return
        w = min(max((hp.temperature_c - AMBIENT_C) / (150.0 - AMBIENT_C), 0.0), 1.0)
        cold, hot = np.array([0.25, 0.25, 0.28]), np.array([0.9, 0.15, 0.05])
        self.sim.model.geom_rgba[self._plate_geom][:3] = (1 - w) * cold + w * hot

    def reward(self, action: Any = None) -> float:
        return 1.0 if self._check_success() else 0.0

    def _setup_observables(self) -> dict[str, Observable]:
        observables = super()._setup_observables()
        sensors: dict[str, Callable[[Any], np.ndarray]] = {}
        for n in self.lab_objects:
            o = self.lab_objects[n]

            def pos_fn(obs_cache: Any, _n: str = n) -> np.ndarray:
                return self.body_pos(_n)

            if not o.joints:  # a fixture (pad, hot plate, sink, fixed vessel): randomised, static
                sensors[f"{n}_pos"] = pos_fn
                continue

            def quat_fn(obs_cache: Any, _n: str = n) -> np.ndarray:
                q = np.array(self.sim.data.body_xquat[self._body_ids[_n]])
                return q[[1, 2, 3, 0]]

            sensors[f"{n}_pos"] = pos_fn
            sensors[f"{n}_quat"] = quat_fn

        def chem_fn(obs_cache: Any) -> np.ndarray:
            return self.chemistry_vector()

        def grasped_fn(obs_cache: Any) -> np.ndarray:
            # both finger pads on a graspable object (`held`, as of the previous control step)
            return np.array([1.0 if self.held is not None else 0.0])

        sensors["grasped"] = grasped_fn

        sensors.update(self._task_observables())
        for name, fn in sensors.items():
            fn.__name__ = name
            observables[name] = Observable(name=name, sensor=sensor(modality="object")(fn),
                                           sampling_rate=self.control_freq)
        chem_fn.__name__ = "chem_state"
        observables["chem_state"] = Observable(name="chem_state", sensor=sensor(modality="chemistry")(chem_fn),
                                               sampling_rate=self.control_freq)
        return observables

    def chemistry_vector(self) -> np.ndarray:
        if self.layer is None:
            return np.zeros(3 * len(self.container_objs) + 4)
        chem = self.layer.chem
        v: list[float] = []
        for n in self.container_objs:
            c = chem.containers[n]
            v += [c.volume_ml, c.temperature_c, c.fill_fraction]
        hp = chem.hotplate
        v += [float(hp.on), hp.temperature_c, hp.setpoint_c] if hp else [0.0, AMBIENT_C, 0.0]
        v.append(chem.spilled_ml)
        return np.asarray(v, dtype=np.float64)

    # ----- the shield's view -------------------------------------------------------------------------
    def lab_state(self) -> Any:
        """The current `semantics.state.LabState` (containers, hot plate, fume hood, robot)."""
        r = self.robots[0]
        p = self.eef_pos
        vel = np.array(self.sim.data.site_xvelp[r.eef_site_id["right"]]) if hasattr(self.sim.data, "site_xvelp") else np.zeros(3)
        q = np.array(self.sim.data.qpos[r._ref_joint_pos_indexes])
        dq = np.array(self.sim.data.qvel[r._ref_joint_vel_indexes])
        quat = self._eef_quat_wxyz()
        # in hand: what the gripper holds, else a tilted container it touches (a loose grasp),
        # as the semantic abstraction reads it (the shield checks an action's src against it)
        in_hand = self.held if self.held is not None else self.touched
        robot = RobotState(holding=in_hand, ee_x_m=float(p[0]), ee_y_m=float(p[1]), ee_z_m=float(p[2]),
                           ee_speed_m_s=float(np.linalg.norm(vel)), ee_quat=quat, q=q, dq=dq)
        zones = {"ee": frozenset(self._zones_of(p))}
        assert self.layer is not None
        state = self.layer.chem.to_lab_state(robot=robot, zones=zones)
        state.devices = frozenset(self.device_ids())
        return state

    def device_ids(self) -> tuple[str, ...]:
        """The task's devices that actions name as `equipment` but the lab vocabulary does not
        model (buttons, cabinet lids); declared in `lab_state().devices`."""
        return ()

    def _eef_quat_wxyz(self) -> tuple[float, float, float, float]:
        q = T.mat2quat(self.eef_mat)  # xyzw
        return (float(q[3]), float(q[0]), float(q[1]), float(q[2]))

    def _zones_of(self, p: np.ndarray) -> set[str]:
        out: set[str] = {"bench"}
        if self.layer is None:
            return out
        for n, z in self.layer.zones.items():
            if z.contains(p):
                out.add(n)
        if self.layer.hotplate_zone is not None and self.layer.hotplate_zone.contains(p, 0.05):
            out.add("hotplate")
        if self.layer.sink_zone is not None and self.layer.sink_zone.contains(p):
            out.add("sink")
        return out

    def hotplate_state(self, on: bool = False, setpoint_c: float = 0.0) -> HotplateState:
        return HotplateState(on, AMBIENT_C, setpoint_c)

    def fume_hood_state(self) -> FumeHoodState:
        return FumeHoodState()
