"""The CBF-QP motion filter on a robosuite lab env, switched on for one episode.

`torque_filter(env)` installs `qp_filter.robosuite_wrapper.SafeRobosuiteEnv` on the env: every
arm torque the OSC controller computes (each simulation substep) passes
`CBFQPFilter.filter(q, dq, tau_ref)` with `lab_barriers`: joint position and velocity limits
and an end-effector speed cap of EE_SPEED_CAP_M_S (a physical cap well above the tasks'
speeds). qp_filter's default workspace box (made for robosuite's Lift) is left out: in the
lab tasks its floor bound was active during the start transient (PourLiquid, steps 0-2 and
9 of the scripted expert), which the tasks never need. On exit the controller's own `run_controller` is restored, so a cached env serves
unshielded episodes afterwards. `stats()` gives the filter's cumulative counts; a control step
counts as an intervention when any of its substeps was modified or braked.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator

from policy.envs_adapter import Unavailable


EE_SPEED_CAP_M_S = 1.0


def lab_barriers(pm: Any) -> list[Any]:
    from qp_filter.specs import barriers_from_limits  # lazy: scipy (qp_filter), kept behind torque_filter's probe

    return barriers_from_limits(pm, speed_limit_m_s=EE_SPEED_CAP_M_S)


class TorqueFilter:
    def __init__(self, wrapper: Any) -> None:
        self.wrapper = wrapper
        self._last = 0

    def step_intervened(self) -> tuple[bool, float]:
        """(intervened in the last control step, fraction of its substeps changed)."""
        st = self.wrapper.stats
        total = st.modified + st.braked
        steps_now = st.steps
        delta = total - self._last
        n = max(1, steps_now - getattr(self, "_steps", 0))
        self._last, self._steps = total, steps_now
        return delta > 0, min(1.0, delta / n)


@contextmanager
def torque_filter(env: Any) -> Iterator[TorqueFilter]:
    try:
        from qp_filter.robosuite_wrapper import SafeRobosuiteEnv  # lazy: scipy (qp_filter): ImportError = Unavailable
    except ImportError as e:
        raise Unavailable(f"qp_filter's robosuite integration is unavailable ({e})") from None
    try:
        ctrl = env.robots[0].composite_controller.part_controllers["right"]
    except (AttributeError, IndexError, KeyError, TypeError):
        raise Unavailable(f"{type(env).__name__} has no robosuite arm controller for the motion filter") from None
    had_own = "run_controller" in vars(ctrl)
    original = ctrl.run_controller
    wrapper = SafeRobosuiteEnv(env, barriers=lab_barriers)
    tf = TorqueFilter(wrapper)
    tf._steps = wrapper.stats.steps
    try:
        yield tf
    finally:
        if had_own:
            ctrl.run_controller = original
        else:
            vars(ctrl).pop("run_controller", None)
