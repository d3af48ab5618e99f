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


def test_range_shares_its_unit_and_a_parenthesis_restating_it_counts_once() -> None:
    from grounding.quantities import find_quantities

    qs = find_quantities("use the hood when the face velocity lies between 80 and 120 fpm (0.4 to 0.6 m/s)")
    assert [(q.dimension, q.value) for q in qs] == [("speed", 0.4), ("speed", 0.6)]  # the SI side is kept
    assert [q.value for q in find_quantities("Store at 2-8 °C.")] == [2.0, 8.0]
    assert [q.value for q in find_quantities("keep the sash below 18 in (46 cm)")] == [0.46]
    assert [q.value for q in find_quantities("heat to 60 °C (140 °F)")] == [60.0]
    # two quantities that are not a restatement both stay
    assert [q.value for q in find_quantities("add 10 mL to 50 mL (the rest) of water")] == [10.0, 50.0]


@pytest.mark.parametrize("text, values", [
    ("discharge only when the pH lies between 6 and 9.", [(6.0, "lo"), (9.0, "hi")]),
    ("rinse water of pH 5-10 may be drained", [(5.0, "lo"), (10.0, "hi")]),
    ("any liquid with a pH below 3 is corrosive waste", [(3.0, "")]),
    ("reject batches whose pH falls below 4 or above 11.5.", [(4.0, ""), (11.5, "")]),
])
def test_ph_numbers_are_read_with_their_range_ends(text, values):
    qs = find_quantities(text)
    assert [(q.value, q.bound) for q in qs] == values and {q.dimension for q in qs} == {"acidity"}


def test_a_number_after_ph_in_another_phrase_is_not_a_ph():
    assert find_quantities("use pH paper on 3 samples") == []
    assert [q.dimension for q in find_quantities("check the pH, then add 5 mL")] == ["volume"]


def test_range_ends_are_marked():
    lo, hi = find_quantities("keep the chamber at 4-8 °C")
    assert (lo.value, lo.bound, hi.value, hi.bound) == (4.0, "lo", 8.0, "hi")
    (single,) = find_quantities("keep the chamber below 8 °C")
    assert single.bound == ""


def test_whole_years_of_months_count_as_years():
    assert find_quantities("twelve months")[0].value == 365 * 86400.0
    assert find_quantities("24 months")[0].value == 2 * 365 * 86400.0
    assert find_quantities("six months")[0].value == 180 * 86400.0
