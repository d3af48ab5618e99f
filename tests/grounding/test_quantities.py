"""grounding.quantities: numbers (digits, words, fractions) with pint unit conversion."""

from __future__ import annotations

import pytest

from grounding.quantities import find_quantities, parse_number


@pytest.mark.parametrize("text, value, dim", [
    ("5 lbf", 22.241108, "force"), ("2 kgf", 19.6133, "force"), ("3 kN", 3000.0, "force"), ("10 N", 10.0, "force"),
    ("15 psi", 103.421359, "pressure"), ("100 kPa", 100.0, "pressure"),
    ("6 in/s", 0.1524, "speed"), ("1 ft/s", 0.3048, "speed"), ("25 cm/s", 0.25, "speed"), ("250 mm/s", 0.25, "speed"),
    ("100 fpm", 0.508, "speed"),
    ("5 gallons", 18927.05892, "volume"), ("4 L", 4000.0, "volume"), ("500 mL", 500.0, "volume"),
    ("50 ppb", 0.05, "concentration"), ("25 ppm", 25.0, "concentration"),
    ("140 °F", 60.0, "temperature"), ("60°C", 60.0, "temperature"), ("300 K", 26.85, "temperature"),
    ("an 18-inch opening", 0.4572, "length"), ("two inches", 0.0508, "length"),
    ("twenty-five newtons", 25.0, "force"), ("10,000 rpm", 10000.0, "rotation_rate"),
    ("15 degrees of upright", 15.0, "angle"), ("100 degrees per second", 100.0, "angular_rate"),
    ("2 m/s^2", 2.0, "acceleration"), ("half full", 0.5, "fraction"), ("two-thirds", 0.666667, "fraction"),
    ("90 % of capacity", 0.9, "fraction"),
])
def test_units_are_normalised(text, value, dim):
    (q,) = find_quantities(text)
    assert q.dimension == dim and q.value == pytest.approx(value, rel=1e-6)


def test_headspace_is_flagged():
    (q,) = find_quantities("leave 10 % headspace")
    assert q.headspace and q.value == pytest.approx(0.1)


@pytest.mark.parametrize("text, value", [("1,500", 1500.0), ("3/4", 0.75), ("twenty-five", 25.0),
                                          ("a hundred", 100.0), ("two thousand", 2000.0)])
def test_number_words(text, value):
    assert parse_number(text) == pytest.approx(value)


def test_articles_are_not_numbers():
    assert [q.dimension for q in find_quantities("an 18-inch sash")] == ["length"]
    assert find_quantities("Heat a sample") == []
