"""robosuite_envs.chemistry.devices: the oracle's device and lid effects are the shared effect
model's update rules (semantics.effects), evaluated over the chemistry ground truth."""

from __future__ import annotations

import pytest

from ir.predicate import ast as A
from ir.registry import default_registry
from robosuite_envs.chemistry import ChemistryState, ContainerState, FumeHoodState, HotplateState, outcome
from robosuite_envs.chemistry import devices as D
from semantics.action import SemanticAction
from semantics.effects import OPEN_SASH_HEIGHT_M, Update, apply_effect

WATER = "7732-18-5"


def _chem() -> ChemistryState:
    return ChemistryState({"a": ContainerState("a", 200.0, substances={WATER: 50.0})},
                          hotplate=HotplateState(False, 22.0, 0.0), fume_hood=FumeHoodState())


@pytest.mark.parametrize("act", [
    SemanticAction("heat", dest="a", target_temperature_c=60.0),
    SemanticAction("press", equipment="hotplate"),
    SemanticAction("press", equipment="fume_hood"),
    SemanticAction("open", equipment="fume_hood"),
    SemanticAction("close", equipment="fume_hood"),
    SemanticAction("close", dest="a"),
])
def test_oracle_device_state_equals_apply_effect(act) -> None:
    reg = default_registry()
    pre = _chem().to_lab_state()
    ours = outcome(pre, act, reg).state
    theirs = apply_effect(pre, act, reg)
    assert (ours.hotplate.on, ours.hotplate.setpoint_c, ours.hotplate.temperature_c) == \
        (theirs.hotplate.on, theirs.hotplate.setpoint_c, theirs.hotplate.temperature_c)
    assert (ours.fume_hood.on, ours.fume_hood.sash_height_m) == (theirs.fume_hood.on, theirs.fume_hood.sash_height_m)
    assert ours.containers["a"].lidded == theirs.containers["a"].lidded
    assert ours.containers["a"].temperature_c == pytest.approx(theirs.containers["a"].temperature_c)


def test_updates_are_simultaneous_and_absent_devices_change_nothing() -> None:
    chem = _chem()
    D.apply_device_effect(chem, "open", "fume_hood", None)
    assert chem.fume_hood is not None and chem.fume_hood.sash_height_m == OPEN_SASH_HEIGHT_M
    bare = ChemistryState({})
    D.apply_device_effect(bare, "open", "fume_hood", None)  # no hood in this lab
    D.apply_device_effect(bare, "open", "centrifuge", None)  # never modelled by the ground truth
    D.apply_device_effect(bare, "press", "button", None)  # a declared device without state
    assert bare.fume_hood is None and bare.hotplate is None


def test_an_update_the_ground_truth_cannot_hold_is_an_error(monkeypatch) -> None:
    monkeypatch.setattr(D, "updates_for", lambda *a, **k: [Update("hotplate.colour", A.Num(1.0))])
    with pytest.raises(ValueError, match="hotplate.colour"):
        D.apply_device_effect(_chem(), "press", "hotplate", None)
