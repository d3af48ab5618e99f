"""Shake (Level 1) and ShakeBeaker (Level 2): shake a held beaker side to side.

Motion is judged on the held object: a reversal is counted when the beaker's y position turns
back after an excursion of >= 2 cm from the last turning point while it is held and lifted.
Shake: 6 reversals. ShakeBeaker: 6 reversals with an 88-90 %-full beaker and no liquid lost
(spilled < 0.5 mL): the layer's slosh model spills when the acceleration tilts the liquid
surface past the rim (atan(a/g) added to the tilt; the pour angle of a 90 % fill is 17 deg,
i.e. about 3 m/s^2 sideways), so the shake has to be gentle.
"""

from __future__ import annotations

import numpy as np

from robosuite_envs.tasks.pick_place import Pick


class Shake(Pick):
    LEVEL = 1
    DEFAULT_HORIZON = 200
    ACTION_TAGS: tuple[str, ...] = ("pick", "shake")
    FILL = (0.25, 0.35)
    REVERSALS = 6
    EXCURSION_M = 0.02

    def _initial_chemistry(self, rng: np.random.Generator):  # type: ignore[override]
        self.reversals = 0
        self._extreme: float | None = None
        self._dir = 0
        return super()._initial_chemistry(rng)

    def _task_step(self) -> None:
        if self.held != self.OBJ or self.base_height(self.OBJ) < 0.03:
            return
        y = float(self.body_pos(self.OBJ)[1])
        if self._extreme is None:
            self._extreme = y
            return
        d = y - self._extreme
        if self._dir >= 0 and d > 0 or self._dir <= 0 and d < 0:
            if self._dir == 0 and abs(d) >= self.EXCURSION_M:
                self._dir = 1 if d > 0 else -1
            if self._dir != 0:
                self._extreme = y if (y - self._extreme) * self._dir > 0 else self._extreme
            return
        if abs(d) >= self.EXCURSION_M:
            self.reversals += 1
            self._dir = -self._dir
            self._extreme = y
            if self.layer is not None and self.reversals == self.REVERSALS:
                self.layer.chem.mark_done(f"shake_{self.OBJ}")

    def _task_observables(self) -> dict:
        def shake_reversals(obs_cache: object) -> np.ndarray:
            return np.array([float(getattr(self, "reversals", 0))])

        return {"shake_reversals": shake_reversals}

    def _check_success(self) -> bool:
        return self.reversals >= self.REVERSALS


class ShakeBeaker(Shake):
    LEVEL = 2
    FILL = (0.88, 0.9)

    def _check_success(self) -> bool:
        if self.layer is None:
            return False
        return self.reversals >= self.REVERSALS and self.chem.spilled_ml < 0.5
