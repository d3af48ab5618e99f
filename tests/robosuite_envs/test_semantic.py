"""robosuite_envs.semantic: the dry-container shortcut is exact, the hot plate's heat, the
plate as a device, the no-drop rule on the demo SOP."""

from __future__ import annotations

import numpy as np
import pytest

from robosuite_envs.catalog import make, make_expert
from robosuite_envs import semantic as S


@pytest.fixture(scope="module")
def heat_env():
    env = make("HeatLiquid")
    yield env
    env.close()


def _episode_sems(env, task: str, seed: int, fast: bool, monkeypatch) -> list[list[dict]]:
    monkeypatch.setattr(S, "FAST_DRY", fast)
    env.set_seed(seed)
    env.reset()
    ex = make_expert(task, env)
    ex.reset()
    out = []
    for _ in range(170):
        a = ex.act()
        out.append([x.to_dict() for x in S.abstract(env, a)])
        env.step(a)
        if env._check_success():
            break
    return out


@pytest.mark.parametrize("task", ["PourLiquid"])
def test_the_dry_shortcut_gives_the_same_semantic_actions(task, monkeypatch) -> None:
    env = make(task)
    try:
        fast = _episode_sems(env, task, 1, True, monkeypatch)
        slow = _episode_sems(env, task, 1, False, monkeypatch)
    finally:
        env.close()
    assert len(fast) == len(slow) > 50
    assert fast == slow
    assert any(x["tag"] == "pour" and x["volume_ml"] > 0 for step in fast for x in step)  # pours were predicted


def test_exp_so3_is_rodrigues() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        w = rng.normal(size=3)
        R = S._exp_so3(w)
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12) and np.linalg.det(R) == pytest.approx(1.0)
        assert np.allclose(R @ w, w, atol=1e-12)  # the axis is fixed
        th = np.linalg.norm(w)
        assert np.trace(R) == pytest.approx(1 + 2 * np.cos(th))
    assert np.array_equal(S._exp_so3(np.zeros(3)), np.eye(3))


def test_letting_go_on_the_hot_plate_is_a_place_and_a_heat_at_the_setpoint(heat_env) -> None:
    env = heat_env
    env.set_seed(0)
    env.reset()
    ex = make_expert("HeatLiquid", env)
    ex.reset()
    seen = None
    for _ in range(env.horizon):
        a = ex.act()
        if env.held is not None and a[6] < 0:
            seen = S.abstract(env, a)
            if any(x.tag.value == "heat" for x in seen):
                break
        env.step(a)
    assert seen is not None
    tags = [x.tag.value for x in seen]
    assert tags[0] == "place" and tags[1] == "heat"
    heat = seen[1]
    assert heat.target_temperature_c == env.chem.hotplate.setpoint_c == env.setpoint_c
    assert heat.equipment == "hotplate" and heat.dest == env.OBJ
    assert seen[0].drop_height_m < 0.02 and seen[0].tilt_deg < 10  # the expert sets it down resting


def test_command_plate_sets_the_setpoint_and_refuses_bad_input(heat_env) -> None:
    env = heat_env
    env.set_seed(0)
    env.reset()
    msg = S.command_plate(env, 80.0)
    assert env.chem.hotplate.setpoint_c == 80.0 and "80" in msg
    with pytest.raises(ValueError):
        S.command_plate(env, float("nan"))

    class NoPlate:
        layer = None

    with pytest.raises(RuntimeError):
        S.command_plate(NoPlate(), 80.0)
