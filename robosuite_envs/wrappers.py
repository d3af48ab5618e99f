"""A Gymnasium-style wrapper over a lab task.

    env = LabGymEnv("PourLiquid", seed=0)
    obs, info = env.reset(seed=3)
    obs, reward, terminated, truncated, info = env.step(action)

`obs` is robosuite's observation dict (or, with `flat=True`, the concatenation of
`robot0_proprio-state`, `object-state` and `chem_state`). `info['lab_state']` is a
`semantics.state.LabState`, `info['events']` the chemistry oracle's hazard events of this step,
`info['semantic']` the semantic actions the action amounted to (predicted before the step),
`info['success']` the task's success check. `terminated` = success, `truncated` = horizon.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from robosuite_envs.catalog import make

FLAT_KEYS = ("robot0_proprio-state", "object-state", "chem_state")


class LabGymEnv:
    def __init__(self, task: str, seed: int | None = None, flat: bool = False, semantic: bool = True,
                 **make_kwargs: Any) -> None:
        self.task = task
        self.env = make(task, **make_kwargs)
        self.flat = flat
        self.semantic = semantic
        self._seed = seed
        self._t = 0
        low, high = self.env.action_spec
        self.action_low, self.action_high = np.asarray(low), np.asarray(high)

    @property
    def horizon(self) -> int:
        return int(self.env.horizon)

    def _obs(self, obs: dict[str, np.ndarray]) -> Any:
        if not self.flat:
            return obs
        return np.concatenate([np.asarray(obs[k], dtype=np.float64).ravel() for k in FLAT_KEYS if k in obs])

    def reset(self, seed: int | None = None) -> tuple[Any, dict[str, Any]]:
        s = seed if seed is not None else self._seed
        self.env.set_seed(s)
        if s is not None and seed is None:
            self._seed = s + 1  # the next plain reset draws a new layout
        obs = self.env.reset()
        self._t = 0
        return self._obs(obs), {"lab_state": self.env.lab_state(), "events": list(self.env.step_events),
                                "success": bool(self.env._check_success())}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=np.float64), self.action_low, self.action_high)
        sem = []
        if self.semantic:
            sem = self.env.semantic_actions(a)
        obs, reward, done, _ = self.env.step(a)
        self._t += 1
        success = bool(self.env._check_success())
        info = {"lab_state": self.env.lab_state(), "events": list(self.env.step_events), "semantic": sem,
                "success": success, "held": self.env.held}
        return self._obs(obs), float(reward), success, bool(done) and not success, info

    def close(self) -> None:
        self.env.close()
