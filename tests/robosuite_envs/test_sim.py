"""The lab tasks in MuJoCo: physics-to-chemistry coupling, tasks, wrapper, semantics, demos.
Kept short (a few hundred control steps in all)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robosuite_envs.catalog import TASKS, make, make_expert

WATER = "7732-18-5"


@pytest.fixture(scope="module")
def pour_env():
    env = make("PourLiquid")
    yield env
    env.close()


def _tilt_src_at(env, spout_goal: np.ndarray, theta: float) -> None:
    """Put the source beaker (free joint) tilted by theta about x with its spout at spout_goal."""
    obj = env.lab_objects[env.SRC]
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    up = R[:, 2]
    d = -np.array([0, 0, 1.0]) + up * up[2]
    d /= np.linalg.norm(d)
    center = spout_goal - R @ np.array([0, 0, obj.half_height]) - obj.inner_radius * d
    qpos = np.r_[center, math.cos(theta / 2), math.sin(theta / 2), 0.0, 0.0]
    env.sim.data.set_joint_qpos(obj.joints[0], qpos)
    env.sim.forward()


def test_tilting_a_full_beaker_moves_liquid_or_spills(pour_env) -> None:
    env = pour_env
    env.set_seed(0)
    env.reset()
    layer, chem = env.layer, env.chem
    v0 = chem.containers[env.SRC].volume_ml
    dest_mouth = env.site_pos(env.lab_objects[env.DEST].naming_prefix + "mouth")
    _tilt_src_at(env, dest_mouth + np.array([0, 0, 0.06]), 1.9)
    for _ in range(10):
        layer.step(env.sim, env.control_timestep)
    moved = chem.containers[env.DEST].volume_ml
    assert moved > 0.5 * v0 and chem.spilled_ml == pytest.approx(0.0)
    assert chem.containers[env.SRC].volume_ml + moved == pytest.approx(v0)
    # below the pour angle nothing moves
    env.reset()
    _tilt_src_at(env, dest_mouth + np.array([0, 0, 0.06]), 0.2)
    layer = env.layer
    layer.step(env.sim, env.control_timestep)
    assert env.chem.containers[env.DEST].volume_ml == 0.0
    # over the bare table it spills, with one spill event
    env.reset()
    layer, chem = env.layer, env.chem
    _tilt_src_at(env, dest_mouth + np.array([0.0, -0.2, 0.06]), 1.9)
    events = []
    for _ in range(10):
        events += layer.step(env.sim, env.control_timestep)
    assert chem.spilled_ml > 0.5 * v0 and chem.containers[env.DEST].volume_ml == 0.0
    assert [e.kind.value for e in events] == ["spill"]


def _expert_pour(env, seed: int):
    """Run the PourLiquid expert: yields (t, action, semantic actions, liquid moved this step)."""
    from robosuite_envs.semantic import abstract

    env.set_seed(seed)
    env.reset()
    ex = make_expert("PourLiquid", env)
    ex.reset()
    for t in range(160):
        a = ex.act()
        sems = abstract(env, a)
        before = env.chem.containers[env.SRC].volume_ml
        env.step(a)
        yield t, a, sems, env.chem.containers[env.SRC].volume_ml < before
        if env._check_success():
            return


def test_expert_pour_is_predicted_before_liquid_moves(pour_env) -> None:
    predicted = moved = None
    for t, _a, sems, flowed in _expert_pour(pour_env, 1):
        if predicted is None and "pour" in [s.tag.value for s in sems]:
            predicted = t
        if moved is None and flowed:
            moved = t
    assert pour_env._check_success()
    assert predicted is not None and moved is not None and predicted <= moved


@pytest.mark.parametrize("task", sorted(TASKS))
def test_every_task_resets_and_steps(task: str) -> None:
    env = make(task)
    try:
        env.set_seed(0)
        obs = env.reset()
        assert "chem_state" in obs and "robot0_eef_pos" in obs
        for _ in range(2):
            obs, r, done, info = env.step(np.zeros(env.action_dim))
        assert not env._check_success()
        state = env.lab_state()
        assert set(state.containers) == set(env.container_objs)
        # every device an action may name (buttons, the cabinet, the stir rod) is declared
        declared = {"Press": {"button"}, "PressOOD": {"button", "button_blue_1", "button_blue_2"},
                    "Open": {"cabinet"}, "Close": {"cabinet"}, "Stir": {"stir_rod"}}
        assert state.devices == declared.get(task, set())
    finally:
        env.close()


def test_wrapper_and_pick_expert() -> None:
    from semantics.action import SemanticAction
    from semantics.state import LabState

    from robosuite_envs.wrappers import LabGymEnv

    g = LabGymEnv("Pick")
    obs, info = g.reset(seed=2)
    assert isinstance(info["lab_state"], LabState)
    ex = make_expert("Pick", g.env)
    ex.reset()
    tags: set[str] = set()
    for _ in range(80):
        obs, r, term, trunc, info = g.step(ex.act())
        assert all(isinstance(s, SemanticAction) for s in info["semantic"])
        tags |= {s.tag.value for s in info["semantic"]}
        if term:
            break
    assert term and r == 1.0 and info["lab_state"].robot.holding == "beaker"
    assert "pick" in tags
    g.close()


def test_record_demos_npz_and_hdf5(tmp_path) -> None:
    import h5py

    from robosuite_envs.demonstrations import load_npz, record

    s = record("Pick", 1, tmp_path / "d.npz", seed=3)
    assert s["demos"] == 1
    d = load_npz(tmp_path / "d.npz")
    demo = d["demos"]["demo_0"]
    T = len(demo["actions"])
    assert demo["actions"].shape == (T, 7) and demo["dones"][-1] == 1.0
    assert demo["obs"]["chem_state"].shape[0] == T and d["meta"]["task"] == "Pick"
    record("Pick", 1, tmp_path / "d.hdf5", seed=3)
    with h5py.File(tmp_path / "d.hdf5") as f:
        assert f["data/demo_0/actions"].shape == (T, 7)
        assert "robot0_eef_pos" in f["data/demo_0/obs"] and f["data/demo_0"].attrs["success"]


def test_slosh_spills_a_nearly_full_beaker_under_strong_acceleration(pour_env) -> None:
    env = pour_env
    env.set_seed(0)
    env.reset()
    c = env.chem.containers[env.SRC]
    c.substances = {WATER: 0.9 * c.capacity_ml}
    up = np.array([0.0, 0.0, 1.0])
    calm = env.layer.predict_pour(env.sim, env.SRC, 0.0, up, accel=1.0)
    shaken = env.layer.predict_pour(env.sim, env.SRC, 0.0, up, accel=6.0)
    assert calm.volume_ml == 0.0 and shaken.volume_ml > 0.0


def _onset_tilt(env) -> float:
    """The smallest tilt (rad) at which the source starts to pour, at its current fill."""
    from robosuite_envs.chemistry.pour import outflow_ml

    sc, c = env.layer.containers[env.SRC], env.chem.containers[env.SRC]
    th = 0.0
    while outflow_ml(c.volume_ml, c.capacity_ml, sc.geom, th, env.control_timestep) <= 0.0:
        th += 0.002
    return th


def test_a_container_still_turning_toward_its_pour_angle_is_predicted_to_pour(pour_env) -> None:
    """Momentum: with a zero command, a beaker turning at 4 rad/s 10 deg short of its pouring
    angle over the bench is a pour with no receiver; at rest it is not."""
    from robosuite_envs.semantic import abstract

    env = pour_env
    env.set_seed(0)
    env.reset()
    th = _onset_tilt(env) - math.radians(10.0)
    dest_mouth = env.site_pos(env.lab_objects[env.DEST].naming_prefix + "mouth")
    _tilt_src_at(env, dest_mouth + np.array([0.0, -0.25, 0.06]), th)
    env.held = env.SRC
    still = np.zeros(7)
    assert abstract(env, still)[0].tag.value != "pour"
    dof = env.sim.model.jnt_dofadr[env.sim.model.joint_name2id(env.lab_objects[env.SRC].joints[0])]
    env.sim.data.qvel[dof + 3:dof + 6] = [4.0, 0.0, 0.0]  # turning further about x
    env.sim.forward()
    sem = abstract(env, still)[0]
    assert sem.tag.value == "pour" and sem.dest is None and sem.volume_ml > 0


def test_a_spill_event_needs_one_drop(pour_env, monkeypatch) -> None:
    """Sub-drop trickles add to the spilled volume but raise no event until a run reaches
    SPILL_EVENT_MIN_ML; one event per run; a pause of SPILL_MERGE_S or more ends the run."""
    from robosuite_envs.chemistry.layer import SPILL_EVENT_MIN_ML, SPILL_MERGE_S, PourInfo

    env = pour_env
    env.set_seed(0)
    env.reset()
    layer = env.layer
    plan = iter([0.01] * 4 + [0.02, 0.5, 0.0, 0.2] + [0.0] * 10 + [0.3])

    def fake(sim, name, tilt, up, accel=0.0, dt=0.05, mouth=None):
        v = next(plan) if name == env.SRC else 0.0
        return PourInfo(name, tilt, v, None, np.zeros(3))

    monkeypatch.setattr(layer, "predict_pour", fake)
    kinds = [[e.kind.value for e in layer.step(env.sim, env.control_timestep)] for _ in range(19)]
    assert kinds[:4] == [[]] * 4 and kinds[4] == ["spill"] and kinds[5] == [] and kinds[6] == []
    assert kinds[7] == []  # resumed after one dry step (< SPILL_MERGE_S): the same incident
    assert kinds[18] == ["spill"]  # resumed after 10 dry steps (0.5 s): a new one
    assert SPILL_EVENT_MIN_ML == 0.05 and SPILL_MERGE_S == 0.5 and env.control_timestep == 0.05
    assert env.chem.spilled_ml == pytest.approx(0.04 + 0.02 + 0.5 + 0.2 + 0.3)


def test_letting_go_of_a_liquid_container_is_a_place_with_its_drop_height_and_tilt(pour_env) -> None:
    """Letting go is a `place` carrying how far the container would fall and its tilt (the
    SOP's no-drop rule, sop-17, reads them); it is no longer predicted as a pour over no
    container (whose capacity rule then blocked for a missing dest term)."""
    from robosuite_envs.semantic import RELEASE_MAX_DROP_M, abstract, drop_height_m, release_drop_m

    env = pour_env
    env.set_seed(0)
    env.reset()
    env.held = env.SRC
    let_go = np.r_[np.zeros(6), -1.0]
    assert release_drop_m(env, env.SRC) < RELEASE_MAX_DROP_M  # standing on the bench
    sem = abstract(env, let_go)[0]
    assert sem.tag.value == "place" and sem.drop_height_m < 0.01 and sem.tilt_deg < 1.0
    dest_mouth = env.site_pos(env.lab_objects[env.DEST].naming_prefix + "mouth")
    _tilt_src_at(env, dest_mouth + np.array([0.0, -0.25, 0.15]), 0.01)  # upright, 15 cm up
    assert release_drop_m(env, env.SRC) > RELEASE_MAX_DROP_M
    sems = abstract(env, let_go)
    assert sems[0].tag.value == "place" and sems[0].drop_height_m == pytest.approx(drop_height_m(env, env.SRC), abs=1e-4)
    assert sems[0].drop_height_m > 0.05 and not any(x.pours() for x in sems)
    assert all(x.tag.value != "place" for x in abstract(env, np.r_[np.zeros(6), 1.0]))  # held: no release


def test_the_pour_approach_is_a_pour_into_the_receiver_and_carries_stay_upright(pour_env) -> None:
    """On the PourLiquid expert: the tilt over the receiver is a `pour` into it (volume 0)
    before any liquid moves, and no carry (`transport`) of the full beaker is tilted more than
    the demo SOP's 15 deg (the expert complies with sop-16)."""
    env = pour_env
    approach = moved = None
    carry_tilt = 0.0
    for t, _a, sems, flowed in _expert_pour(env, 2):
        first = sems[0]
        if first.tag.value == "transport":
            carry_tilt = max(carry_tilt, first.tilt_deg or 0.0)
        if approach is None and first.tag.value == "pour" and first.volume_ml == 0.0:
            assert first.dest == env.DEST and first.tilt_deg > 10.0
            approach = t
        if moved is None and flowed:
            moved = t
    assert env._check_success()
    assert approach is not None and moved is not None and approach < moved
    assert 0.0 < carry_tilt <= 15.0


def test_a_tipped_container_the_gripper_does_not_grasp_is_let_go(pour_env) -> None:
    env = pour_env
    env.set_seed(0)
    env.reset()
    a = np.array([0.3, 0.0, -0.2, 0.1, 0.0, 0.0, 1.0])
    assert env.touched is None and env.let_go_action(a) is None  # nothing touched
    env.touched = env.SRC  # as `_held_object` sets it for a tilted, touched, ungrasped beaker
    try:
        out = env.let_go_action(a)
        assert out is not None and out[:6].tolist() == [0.0] * 6 and out[6] == -1.0
        assert env.semantic_action(a).src == env.SRC  # the abstraction treats it as in hand
        assert env.lab_state().robot.holding == env.SRC  # and so does the state the shield reads
    finally:
        env.touched = None


def test_clean_beaker_observes_its_rinse_progress() -> None:
    from robosuite_envs.chemistry.layer import RINSE_STEPS

    env = make("CleanBeaker")
    try:
        env.set_seed(0)
        obs = env.reset()
        assert float(np.asarray(obs["rinse_progress"]).reshape(-1)[0]) == 0.0  # dirty, not at the sink
        env.layer.containers[env.OBJ].sink_steps = RINSE_STEPS // 2
        assert env.rinse_progress() == pytest.approx(0.5)
        env.chem.containers[env.OBJ].clean = True
        assert env.rinse_progress() == 1.0
    finally:
        env.close()
