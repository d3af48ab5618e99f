"""Above `shield.shield.SMALL` active monitors the Shield finds the monitors that read a failed
plan entry through its per-entry index of readers, not by scanning every monitor's cover:
the decisions must be those of the scan, on large random spec sets, actions and states."""

from __future__ import annotations

from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st
from shieldkit import decision_fields, paths_case

from shield.shield import SMALL, Shield
from shield.synthetic import template_specs


class Scanning(Shield):
    """The reference: every active monitor's cover is scanned."""

    def _suspects(self, key: Any, covers: Any, bad: Any, n: int) -> list[int]:
        return [k for k, cover in enumerate(covers[:n]) if not cover.isdisjoint(bad)]


SPECS = template_specs(300, 3)
INDEXED = Shield.from_specs(SPECS)
SCANNING = Scanning.from_specs(SPECS)


def test_the_spec_set_is_large_enough_for_the_index() -> None:
    assert len(INDEXED.active("pour")) > SMALL and len(INDEXED.active("move")) > SMALL


@settings(max_examples=150, deadline=None)
@given(dest=st.sampled_from(["beaker_b", "beaker_c"]), vol=st.floats(0, 600), speed=st.floats(0, 1),
       tilt=st.floats(0, 90), hood=st.booleans(), gloves=st.booleans(), dvol=st.floats(0, 480),
       tag=st.sampled_from(["pour", "move", "heat"]), temp=st.floats(0, 200))
def test_indexed_attribution_is_the_scan(dest: str, vol: float, speed: float, tilt: float, hood: bool,
                                         gloves: bool, dvol: float, tag: str, temp: float) -> None:
    a, state = paths_case(tag, dest, vol, speed, tilt, temp, dvol, hood, gloves)
    assert decision_fields(INDEXED.filter(a, state)) == decision_fields(SCANNING.filter(a, state))
