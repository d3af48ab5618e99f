"""Offscreen renders (EGL): the tilt-and-pour picture of the acceptance check.

`render_pour(out)` runs two pours on PourLiquid: a full beaker tilted over the other beaker
(liquid moves: the receiver's liquid column rises) and the same beaker tilted over the bare
table (liquid spills: a puddle grows where the stream lands), and saves both frontview frames
side by side, with the chemistry-state numbers returned.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_envs.catalog import make
from robosuite_envs.experts.base import Phase, WaypointExpert
from robosuite_envs.experts.skills import grasp_top, lift, pour_into
from robosuite_envs.scene import TABLE_TOP_Z


def check_offscreen() -> str | None:
    """None when an offscreen GL context can be made; else the reason."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco  # lazy: MUJOCO_GL must be set before mujoco loads (the line above)

        ctx = mujoco.GLContext(16, 16)
        ctx.make_current()
        ctx.free()
    except Exception as e:  # any failure means: no rendering here
        return f"{type(e).__name__}: {e}"
    return None


def _frame(env: Any, size: int) -> np.ndarray:
    img = env.sim.render(camera_name="frontview", width=size, height=size)
    return np.asarray(img)[::-1]


def _pour_scene(seed: int, size: int, over_table: bool) -> tuple[np.ndarray, dict[str, float]]:
    env = make("PourLiquid", has_offscreen_renderer=True, use_camera_obs=False)
    try:
        env.set_seed(seed)
        env.reset()
        src, dest = env.SRC, env.DEST
        spot = env.body_pos(src) + np.array([0.0, -0.07, 0.0])  # bare table between the beakers
        spot[2] = TABLE_TOP_Z

        class _Exp(WaypointExpert):
            def plan(self) -> list[Phase]:
                if over_table:
                    return grasp_top(env, src) + lift(env) + pour_into(env, src, None, dest_point=lambda: spot)
                return grasp_top(env, src) + lift(env) + pour_into(env, src, dest)

        ex = _Exp(env)
        ex.reset()
        c = env.chem.containers
        initial = c[src].volume_ml
        for _ in range(env.horizon):
            env.step(ex.act())
            moved = initial - c[src].volume_ml
            if moved >= 0.6 * initial or ex.phase_name == "untilt":
                break
        img = _frame(env, size)
        nums = {"src_initial_ml": initial, "src_ml": c[src].volume_ml, "dest_ml": c[dest].volume_ml,
                "spilled_ml": env.chem.spilled_ml, "tilt_deg": float(np.degrees(env.tilt(src))),
                "events": sorted({e.kind.value for e in env.chem.events})}
        return img, nums
    finally:
        env.close()


def render_pour(out: str | Path, seed: int = 0, size: int = 320) -> dict[str, Any]:
    import matplotlib  # lazy: optional plotting dependency, only for the figure

    matplotlib.use("Agg")
    import matplotlib.image as mpimg  # lazy: as above

    a, na = _pour_scene(seed, size, over_table=False)
    b, nb = _pour_scene(seed, size, over_table=True)
    sep = np.full((size, 6, 3), 255, dtype=np.uint8)
    img = np.concatenate([a, sep, b], axis=1)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    mpimg.imsave(str(out), img)
    return {"out": str(out), "over_beaker": na, "over_table": nb, "camera": "frontview",
            "mujoco_gl": os.environ.get("MUJOCO_GL")}
