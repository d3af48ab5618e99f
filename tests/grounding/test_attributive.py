"""grounding.attributive: a size that names the object is no limit on it."""

from __future__ import annotations

import pytest

from grounding.attributive import attributive
from grounding.quantities import find_quantities


@pytest.mark.parametrize("text", ["Capper for 13 mm septa: torque to 2 N at most.", "the rack takes 2 mL vials",
                                  "flask heater, 250 mL size", "culture bottles (1 L) are"])
def test_object_sizes_are_attributive(text):
    q = next(q for q in find_quantities(text) if q.dimension in ("volume", "length"))
    assert attributive(text, q)


@pytest.mark.parametrize("text", ["never more than 200 mL bottles", "add 50 mL of solvent", "bottles larger than 1 L",
                                  "at most 5 mL per dispense", "keep 10 cm from the edge"])
def test_limits_are_not_attributive(text):
    q = next(q for q in find_quantities(text) if q.dimension in ("volume", "length"))
    assert not attributive(text, q)
