"""The per-step cuts of the semantic abstraction give the same semantic actions: the scalar
pour forecast against the numpy one it replaced (`semantic_reference`), the per-situation
detector groups against every detector in order, the scalar rotations against numpy, and the
shared scratch Jacobian against a fresh one."""

from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator

import mujoco
import numpy as np
import pytest

import semantic_reference as REF
from robosuite_envs import semantic as S
from robosuite_envs.catalog import make, make_expert
from robosuite_envs.semantic import detectors as D
from robosuite_envs.semantic import kinematics as K
from robosuite_envs.semantic import view as V


@contextmanager
def _reference_forecast() -> Iterator[None]:
    """`abstract` with the numpy forecast of before the rewrite."""
    new = V.forecast

    def old(env: Any, layer: Any, name: str, p: Any, dp: Any, rot_cmd: Any, dt: float, fast_dry: bool) -> Any:
        return REF.forecast(env, layer, name, np.array(p), np.array(dp), rot_cmd, dt, fast_dry)

    V.forecast = old  # type: ignore[assignment]
    try:
        yield
    finally:
        V.forecast = new


def _every_detector(env: Any, v: S.StepView) -> list[dict[str, Any]]:
    """The semantic actions of running every detector of the situation in order (what
    `abstract` did before the detectors were grouped by situation)."""
    ds = S.detectors_for(type(env))
    if v.settles:  # let go of and coming to rest upright: no longer carried (robosuite_envs.semantic.settle)
        group: tuple[Any, ...] = (D.Release(), D.HeatViaPlate(), D.Pour())
    elif v.carried is not None:
        shake = [D.Shake()] if "shake" in getattr(type(env), "ACTION_TAGS", ()) else []
        group = (D.Release(), D.HeatViaPlate(), D.Pour(), *shake, D.Clean(), D.Transport())
    elif ds.handle and v.in_hand is not None and v.in_hand in env.lab_objects:
        group = ds.handle
    else:
        group = ds.free[(True, False)]  # the grasping situation keeps every free-hand detector
        assert any(isinstance(d, D.Grasp) for d in group) and isinstance(group[-1], D.Move)
    return [a.to_dict() for d in group if (a := d.detect(v)) is not None]


def _variants(a: np.ndarray, rng: np.random.Generator) -> list[np.ndarray]:
    """The expert's action, with the gripper opened, with a random wrist turn, and a random one."""
    opened, turned = a.copy(), a.copy()
    opened[6] = -1.0
    turned[3:6] = rng.uniform(-1.0, 1.0, 3)
    return [a, opened, turned, np.concatenate([rng.uniform(-1.0, 1.0, 6), [1.0]])]


@pytest.mark.parametrize("task", ["PourLiquid", "CleanBeaker"])
def test_the_fast_abstraction_matches_the_reference_on_an_expert_episode(task: str) -> None:
    env = make(task)
    rng = np.random.default_rng(3)
    seen: set[str] = set()
    try:
        env.set_seed(1)
        env.reset()
        ex = make_expert(task, env)
        ex.reset()
        steps = 0
        for steps in range(1, 200):
            a = ex.act()
            for b in _variants(np.asarray(a, dtype=np.float64), rng):
                new = [x.to_dict() for x in S.abstract(env, b)]
                with _reference_forecast():
                    old = [x.to_dict() for x in S.abstract(env, b)]
                assert new == old, (steps, b)
                assert new == _every_detector(env, S.StepView.build(env, b)), (steps, b)
                seen.update(x["tag"] for x in new)
            env.step(a)
            if env._check_success():
                break
    finally:
        env.close()
    assert steps > 50
    assert {"pour", "transport", "place"} <= seen or {"clean", "transport", "place"} <= seen, seen


def test_scalar_rotations_agree_with_numpy() -> None:
    rng = np.random.default_rng(0)
    for _ in range(50):
        w = rng.normal(size=3)
        R = np.array(K.rodrigues(*w.tolist())).reshape(3, 3)
        assert np.allclose(R, K.exp_so3(w), atol=0.0)
        A, B = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
        u = rng.normal(size=3)
        ta, tb = tuple(A.ravel().tolist()), tuple(B.ravel().tolist())
        assert np.allclose(np.array(K.mat_mul(ta, tb)).reshape(3, 3), A @ B, rtol=1e-13, atol=1e-13)
        assert np.allclose(K.mat_vec(ta, tuple(u.tolist())), A @ u, rtol=1e-13, atol=1e-13)
    assert K.rodrigues(0.0, 0.0, 0.0) == K.I3


def test_the_scratch_jacobian_is_overwritten_whole() -> None:
    env = make("PourLiquid")
    try:
        env.reset()
        for _ in range(5):
            env.step(np.array([0.3, -0.2, 0.1, 0.2, 0.0, -0.1, 1.0]))
        m, d = env.sim.model._model, env.sim.data._data
        site = int(env.robots[0].eef_site_id["right"])
        body = int(env.layer.containers["beaker_src"].body_id)
        for kw in ({"site": site}, {"body": body}):
            K._JAC.setdefault(m.nv, np.zeros((3, m.nv)))[:] = 1e6  # garbage from an earlier call
            J = np.zeros((3, m.nv))
            if "site" in kw:
                mujoco.mj_jacSite(m, d, J, None, site)
            else:
                mujoco.mj_jacBody(m, d, None, J, body)
            assert np.array_equal(K.jac_vel(env, **kw), np.dot(J, d.qvel))
    finally:
        env.close()
