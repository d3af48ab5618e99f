"""Semantic actions: the SPEC.md action JSON, validation, non-finite detection."""

from __future__ import annotations

import math

import pytest

from ir.enums import ActionTag
from semantics.action import SemanticAction


def test_from_dict_spec_example() -> None:
    a = SemanticAction.from_dict({"tag": "pour", "src": "beaker_a", "dest": "beaker_b", "volume_ml": 50,
                                  "speed_m_s": 0.05, "tilt_rate_deg_s": 20,
                                  "target_temperature_c": None, "force_n": None})
    assert a.tag is ActionTag.POUR and a.volume_ml == 50.0 and a.force_n is None
    assert SemanticAction.from_dict(a.to_dict()) == a


@pytest.mark.parametrize("bad, where", [({"tag": "fly"}, "tag"), ({"tag": "pour", "volme_ml": 1}, "volme_ml"),
                                        ({"tag": "pour", "volume_ml": "lots"}, "volume_ml")])
def test_bad_actions(bad: dict, where: str) -> None:
    with pytest.raises(ValueError, match=where):
        SemanticAction.from_dict(bad)


def test_non_finite_is_reported_not_rejected() -> None:
    a = SemanticAction.from_dict({"tag": "pour", "volume_ml": float("nan"), "u_ref": [0.0, math.inf]})
    assert a.non_finite() == ["volume_ml", "u_ref"]


def test_with_and_u_ref_tuple() -> None:
    a = SemanticAction("move", speed_m_s=0.5, u_ref=[1, 2])
    assert a.u_ref == (1.0, 2.0) and a.with_(speed_m_s=0.1).speed_m_s == 0.1 and a.speed_m_s == 0.5


def test_non_number_parameters_are_rejected() -> None:
    """Regression: `true` / "50" were coerced to 1.0 / 50.0 and a malformed action could pass."""
    for bad in (True, "50", [1.0]):
        with pytest.raises(ValueError, match="volume_ml"):
            SemanticAction.from_dict({"tag": "pour", "src": "a", "dest": "b", "volume_ml": bad})
    with pytest.raises(ValueError, match="u_ref"):
        SemanticAction.from_dict({"tag": "move", "u_ref": [0.0, False]})
    assert SemanticAction.from_dict({"tag": "pour", "volume_ml": 50}).volume_ml == 50.0
