"""Scripted experts resume from the live state (`WaypointExpert.resume`): a fresh expert built
mid-task starts after the last phase already done and still completes the task."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from robosuite_envs.catalog import make, make_expert
from robosuite_envs.experts.base import R_DOWN, Phase, Target, WaypointExpert, resume_start

# (task, steps the expert runs before a fresh expert resumes, phases the resumed one may start at)
CUTS = [
    ("Pick", 30, {"clear", "approach", "descend", "close", "lift"}),
    ("Place", 55, {"lift", "carry_over"}),
    ("Pour", 40, {"lift", "hover"}),
    ("Pour", 90, {"lift", "hover", "tilt"}),
    ("PourLiquid", 55, {"lift", "hover"}),
    ("Shake", 70, {"swing0", "swing1", "swing2"}),
    ("ShakeBeaker", 130, {"swing3", "swing4", "swing5"}),
    ("TransportBeaker", 90, {"lift", "carry_over"}),
    ("HeatLiquid", 130, {"retreat", "wait"}),
    ("CleanBeaker", 130, {"hover", "tilt", "untilt", "to_sink"}),
    ("Stir", 90, {"lift", "over"}),
]


@pytest.mark.parametrize("task,cut,starts", CUTS, ids=[f"{t}-{k}" for t, k, _ in CUTS])
def test_a_fresh_expert_resumed_mid_task_completes_it(task: str, cut: int, starts: set[str]) -> None:
    env = make(task)
    try:
        env.set_seed(0)
        env.reset()
        first = make_expert(task, env)
        first.reset()
        for _ in range(cut):
            env.step(first.act())
            assert not env._check_success(), "cut too late: the task is done before the hand-over"
        resumed = make_expert(task, env)
        start = resumed.resume()
        assert start in starts, f"resumed at {start!r} (the first expert was in {first.phase_name!r})"
        ok = False
        for _ in range(env.horizon - cut):
            env.step(resumed.act())
            ok = bool(env._check_success())
            if ok:
                break
        assert ok, f"{task}: the expert resumed at {start!r} after {cut} steps did not complete the task"
    finally:
        env.close()


class _Env(SimpleNamespace):
    """A point 'gripper' without physics: enough for the phase bookkeeping."""


def _expert(env: _Env, flags: dict[str, bool]) -> WaypointExpert:
    def tgt() -> Target:
        return Target(env.eef_pos.copy(), R_DOWN, 1.0)

    class E(WaypointExpert):
        def plan(self) -> list[Phase]:
            return [Phase("pre", tgt, max_steps=2, hold=True, resume_only=True, done=lambda: flags["pre_ok"]),
                    Phase("a", tgt, max_steps=3, hold=True, done=lambda: flags["a"]),
                    Phase("b", tgt, max_steps=3, hold=True, done=lambda: flags["b"]),
                    Phase("c", tgt, max_steps=3, hold=True)]

    return E(env)


def test_resume_starts_after_the_last_done_phase_and_runs_needed_preambles_once() -> None:
    env = _Env(eef_pos=np.zeros(3), eef_mat=R_DOWN.copy())
    flags = {"pre_ok": False, "a": False, "b": False}
    ex = _expert(env, flags)
    ex.reset()
    assert [p.name for p in ex.phases] == ["a", "b", "c"]  # preambles never run from reset
    assert ex.resume() == "pre" and [p.name for p in ex.phases] == ["pre", "a", "b", "c"]
    flags["b"] = True  # b done (a need not be: the last done phase decides)
    assert ex.resume() == "c" and [p.name for p in ex.phases] == ["c"]  # the preamble precedes a, not c
    flags["b"], flags["pre_ok"] = False, True
    assert ex.resume() == "a"  # preamble not needed
    flags["pre_ok"] = False
    ex.resume()
    flags["a"] = True  # while the preamble runs, a gets done: the re-plan after it starts at b
    names = []
    for _ in range(4):
        ex.act()
        names.append(ex.phase_name)
    assert names[:2] == ["pre", "pre"] and names[2] == "b"
    assert "pre" not in [p.name for p in ex.phases]
    assert resume_start([]) == 0
