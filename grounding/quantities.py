"""Quantities in rule text: a number (digits, number words, fractions) with its unit, converted
with `pint` to the canonical unit of its dimension.

Canonical units (the unit in the signature's term names): temperature degC, speed m/s, angular
rate deg/s, angle deg, volume mL, fraction 1, concentration ppm, force N, pressure kPa, length
m, time s, mass g, rotation rate rpm. Numbers: `12`, `1,500`, `0.5`, `-20`, number words
("two", "twenty-five", "a hundred"), fractions ("half", "a third", "two-thirds", "3/4");
"18-inch" is 18 in. Percentages are fractions (10 % -> 0.1); "10 % headspace" is a fill
fraction of 0.9 (the caller asks `Quantity.headspace`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache

_SMALL = {"zero": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
          "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14, "fifteen": 15,
          "sixteen": 16, "seventeen": 17, "eighteen": 18, "nineteen": 19, "twenty": 20, "thirty": 30,
          "forty": 40, "fifty": 50, "sixty": 60, "seventy": 70, "eighty": 80, "ninety": 90}
_SCALE = {"hundred": 100, "thousand": 1000}
_FRACTION_WORDS = {"half": 0.5, "third": 1 / 3, "thirds": 1 / 3, "quarter": 0.25, "quarters": 0.25,
                   "fourth": 0.25, "fourths": 0.25, "fifth": 0.2, "fifths": 0.2, "tenth": 0.1, "tenths": 0.1}

# unit surface (regex) -> (pint unit, dimension); longest alternatives first within a dimension
_UNITS: list[tuple[str, str, str]] = [
    (r"°\s*f|º\s*f|degrees?\s+f(?:ahrenheit)?|deg\.?\s*f|fahrenheit|f(?![a-z])", "degF", "temperature"),
    (r"°\s*c|º\s*c|degrees?\s+c(?:elsius|entigrade)?|deg\.?\s*c|celsius|c(?![a-z/])", "degC", "temperature"),
    (r"kelvin|k(?![a-z/])", "kelvin", "temperature"),
    (r"m/s(?:\^2|²|2)|m\s*s-2|meters?\s+per\s+second\s+squared|metres?\s+per\s+second\s+squared|g-units", "m/s^2", "acceleration"),
    (r"m/s|meters?\s+per\s+second|metres?\s+per\s+second|m\s*s-1", "m/s", "speed"),
    (r"cm/s|centimet(?:er|re)s?\s+per\s+second", "cm/s", "speed"),
    (r"mm/s|millimet(?:er|re)s?\s+per\s+second", "mm/s", "speed"),
    (r"in/s|ips|inch(?:es)?\s+per\s+second", "inch/s", "speed"),
    (r"ft/s|fps|feet\s+per\s+second|foot\s+per\s+second", "foot/s", "speed"),
    (r"fpm|ft/min|feet\s+per\s+minute|linear\s+feet\s+per\s+minute|lfm", "foot/minute", "speed"),
    (r"km/h|kph|kilomet(?:er|re)s?\s+per\s+hour", "km/hour", "speed"),
    (r"mph|miles\s+per\s+hour", "mile/hour", "speed"),
    (r"deg/s|°/s|degrees?\s+per\s+second|degrees?/s(?:ec)?", "degree/second", "angular_rate"),
    (r"rpm|revolutions\s+per\s+minute|r\.p\.m\.", "rpm", "rotation_rate"),
    (r"x\s*g|×\s*g|g-force", "", "rcf"),
    (r"degrees?(?!\s*(?:[cfk](?![a-z])|celsius|fahrenheit|centigrade|kelvin|per))|°(?!\s*[cfk])", "degree", "angle"),
    (r"ml|millilit(?:er|re)s?|cc|cm3|cm³", "milliliter", "volume"),
    (r"µl|μl|ul|microlit(?:er|re)s?", "microliter", "volume"),
    (r"l(?![a-z])|lit(?:er|re)s?", "liter", "volume"),
    (r"gal(?:lon)?s?(?![a-z])", "gallon", "volume"),
    (r"quarts?|qt", "quart", "volume"),
    (r"fl\.?\s*oz|fluid\s+ounces?", "fluid_ounce", "volume"),
    (r"%|percent|per\s*cent", "percent", "fraction"),
    (r"ppm|parts\s+per\s+million", "ppm", "concentration"),
    (r"ppb|parts\s+per\s+billion", "ppb", "concentration"),
    (r"lbf|pounds?[\s-]+(?:of[\s-]+)?force|pound-force|lb\.?\s*f", "lbf", "force"),
    (r"kgf|kilograms?[\s-]+(?:of[\s-]+)?force|kilogram-force|kg\.?\s*f|kp(?![a-z])", "kgf", "force"),
    (r"kn(?![a-z])|kilonewtons?", "kilonewton", "force"),
    (r"n(?![a-z])|newtons?", "newton", "force"),
    (r"psig?|psia|pounds?\s+per\s+square\s+inch", "psi", "pressure"),
    (r"kpa|kilopascals?", "kilopascal", "pressure"),
    (r"mpa|megapascals?", "megapascal", "pressure"),
    (r"pa(?![a-z])|pascals?", "pascal", "pressure"),
    (r"mbar|millibars?", "millibar", "pressure"),
    (r"bar(?:s)?(?![a-z])", "bar", "pressure"),
    (r"atm|atmospheres?", "atmosphere", "pressure"),
    (r"torr|mm\s*hg|mmhg", "torr", "pressure"),
    (r"cm(?![a-z/3])|centimet(?:er|re)s?", "centimeter", "length"),
    (r"mm(?![a-z/])|millimet(?:er|re)s?", "millimeter", "length"),
    # a bare "in" only where no noun phrase follows it ("below 18 in whenever ...", "18 in or
    # lower", "18 in (46 cm)"), never the preposition of "2 in the rack"
    (r"in\.|inch(?:es)?|\"|”|in(?=\s*(?:[,;:)(]|$)|\s+(?:or|and|when|whenever|while|if|unless|during|above|below|max\w*|"
     r"min\w*|high|wide|deep|tall|long|from\s+the\s+(?:sash|front|edge))\b)", "inch", "length"),
    (r"ft(?![a-z/])|feet|foot", "foot", "length"),
    (r"m(?![a-z/])|met(?:er|re)s?", "meter", "length"),
    (r"years?|yrs?(?![a-z])", "calendar_year", "time"),
    (r"months?(?![a-z])", "calendar_month", "time"),
    (r"weeks?(?![a-z])|wks?(?![a-z])", "week", "time"),
    (r"days?(?![a-z])", "day", "time"),
    (r"h(?![a-z])|hrs?|hours?", "hour", "time"),
    (r"min(?:ute)?s?(?![a-z])", "minute", "time"),
    (r"s(?![a-z])|secs?|seconds?", "second", "time"),
    (r"mg|milligrams?", "milligram", "mass"),
    (r"kg(?!\s*f)|kilograms?(?![\s-]+(?:of[\s-]+)?force)", "kilogram", "mass"),
    (r"g(?![a-z-])|grams?", "gram", "mass"),
    (r"lbs?(?!\s*f)|pounds?(?![\s-]+(?:of[\s-]+)?force|\s+per)", "pound", "mass"),
]
CANONICAL = {"temperature": "degC", "speed": "m/s", "angular_rate": "degree/second", "angle": "degree",
             "volume": "milliliter", "fraction": "", "concentration": "ppm", "force": "newton",
             "pressure": "kilopascal", "length": "meter", "time": "second", "mass": "gram",
             "rotation_rate": "rpm", "rcf": "", "acceleration": "m/s^2", "acidity": ""}
UNIT_NAME = {"temperature": "degC", "speed": "m/s", "angular_rate": "deg/s", "angle": "deg", "volume": "mL",
             "fraction": "1", "concentration": "ppm", "force": "N", "pressure": "kPa", "length": "m",
             "time": "s", "mass": "g", "rotation_rate": "rpm", "rcf": "x g", "acceleration": "m/s^2",
             "acidity": "pH"}

_WORD_NUM = "|".join(sorted(list(_SMALL) + list(_SCALE), key=len, reverse=True))
_DIGITS = r"-?\d{1,3}(?:,\d{3})+(?:\.\d+)?|-?\d+(?:\.\d+)?|-?\.\d+"
_WORDS = rf"(?:(?:a|an)[\s-]+(?:hundred|thousand)|{_WORD_NUM})(?:[\s-]+(?:and[\s-]+)?(?:{_WORD_NUM}))*"
_NUM = rf"(?:(?P<num>(?:{_DIGITS})(?:\s*/\s*\d+)?)(?:\s*-\s*|\s*)|(?P<wnum>{_WORDS})(?:\s*-\s*|\s+))"
_UNIT_ALT = "|".join(f"(?P<u{i}>{u})" for i, (u, _, _) in enumerate(_UNITS))
_QTY_RE = re.compile(rf"(?<![\w.]){_NUM}(?:{_UNIT_ALT})(?![\w²³^])", re.IGNORECASE)
_FRACTION_RE = re.compile(
    r"(?<![\w-])(?P<num>(?:a|an|one|two|three|four|five|six|seven|eight|nine)[\s-]+)?"
    r"(?P<frac>half|thirds?|quarters?|fourths?|fifths?|tenths?)(?![\w-])", re.IGNORECASE)
_OF_UNIT_RE = re.compile(rf"\s+(?:of\s+)?(?:a|an|one)\s+(?:{_UNIT_ALT})(?![\w²³^])", re.IGNORECASE)
_HEADSPACE_RE = re.compile(r"^\s*(?:of\s+)?(?:free\s+|empty\s+|vapou?r\s+)?(?:head\s*space|ullage|empty\b|"
                           r"(?:free|empty)\s+(?:space|volume))", re.IGNORECASE)


@dataclass(frozen=True)
class Quantity:
    """A quantity: `value` in the canonical unit of `dimension`; its character span."""

    value: float
    dimension: str
    start: int
    end: int
    surface: str
    headspace: bool = False  # "10 % headspace": the caller reads it as fill_fraction <= 1 - value
    bound: str = ""  # "lo" / "hi": the lower / upper end of a range ("15-25 °C", "between 5.5 and 9")


def clean(value: float) -> float:
    """Round away float noise from unit conversion: a value within 1e-9 of a
    6-decimal number is that number; any other value is kept exact, so the caller rounds it
    in the direction that keeps its bound safe (`safe_bound`)."""
    out = round(value, 6)
    if abs(value - out) <= 1e-9:
        return 0.0 if out == 0 else out
    return value


SAFE_DECIMALS = 9


def safe_bound(op: str, value: float, decimals: int = SAFE_DECIMALS) -> float:
    """`value` rounded to `decimals` places so that `term op value` is never weaker than the
    exact bound: an upper bound (<, <=) rounds down, a lower bound (>, >=) up; == and != keep
    the value (rounding would change what they mean)."""
    scale = 10.0 ** decimals
    if op in ("==", "!=") or abs(value * scale - round(value * scale)) <= 1e-3:
        return round(value, decimals) if op not in ("==", "!=") else value
    if op in ("<", "<="):
        return math.floor(value * scale) / scale
    return math.ceil(value * scale) / scale


def parse_number(text: str) -> float | None:
    """A number written in digits ("1,500", "3/4") or words ("twenty-five", "a hundred")."""
    t = text.strip().lower().replace(",", "")
    if "/" in t:
        a, _, b = t.partition("/")
        try:
            return float(a) / float(b) if float(b) else None
        except ValueError:
            return None
    try:
        return float(t)
    except ValueError:
        pass
    total, current, seen = 0.0, 0.0, False
    for w in re.split(r"[\s-]+", t):
        if w in ("and", ""):
            continue
        if w in ("a", "an"):
            current, seen = max(current, 1.0), True
        elif w in _SMALL:
            current, seen = current + _SMALL[w], True
        elif w in _SCALE:
            current = max(current, 1.0) * _SCALE[w]
            if w == "thousand":
                total, current = total + current, 0.0
            seen = True
        else:
            return None
    return total + current if seen else None


@lru_cache(maxsize=1)
def _ureg():  # type: ignore[no-untyped-def]
    import pint

    ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    ureg.define("ppm = 1 = parts_per_million")
    ureg.define("ppb = 0.001 ppm")
    # shelf lives and accumulation limits count calendar time: a year is 365 days, a month 30
    # (pint's mean year of 365.25 d would put "one year" a quarter day past the stated limit)
    ureg.define("calendar_year = 365 * day")
    ureg.define("calendar_month = 30 * day")
    return ureg


def convert(value: float, unit: str, to: str) -> float:
    """`value` in pint `unit`, expressed in pint unit `to` (pint does offsets such as degF)."""
    if unit == to:
        return value
    ureg = _ureg()
    return float(ureg.Quantity(value, unit).to(to).magnitude)


def to_unit(q: Quantity, unit: str | None) -> float | None:
    """The quantity in a lab term's declared unit (pint's spelling), None when pint cannot
    convert it; a term without a unit takes the canonical value."""
    if not unit or unit == UNIT_NAME.get(q.dimension):
        return q.value
    if not CANONICAL.get(q.dimension):
        return None
    try:
        return clean(convert(q.value, CANONICAL[q.dimension], unit))
    except Exception:  # pint: undefined or incompatible unit
        return None


_RANGE_LEAD_RE = re.compile(r"(?:\bbetween\s+|\bfrom\s+)?(?P<lo>\d+(?:[.,]\d+)?)\s*(?:and|to|-|–)\s*$", re.I)


def _canonical_value(num: float, unit: str, dim: str) -> float | None:
    """The number in the canonical unit of its dimension (None where pint cannot convert it)."""
    if dim == "fraction":
        return num / 100.0
    if dim == "rcf":
        return num
    if unit == "calendar_month" and num >= 12 and num % 12 == 0:
        num, unit = num / 12, "calendar_year"  # "twelve months" is a year (365 d), not 360 d
    try:
        return convert(num, unit, CANONICAL[dim])
    except Exception:  # pint could not convert: leave the number out rather than guess
        return None


def _unit_of(m: re.Match[str]) -> tuple[str, str]:
    """(pint unit, dimension) of the unit alternative a quantity match took."""
    idx = next(i for i in range(len(_UNITS)) if m.group(f"u{i}") is not None)
    return _UNITS[idx][1], _UNITS[idx][2]


def _range_lead(text: str, m: re.Match[str], unit: str, dim: str, found: list[Quantity]) -> Quantity | None:
    """The unitless lower end of a range before the match ("between 80 and 120 fpm", "2-8 °C",
    "15 to 25 °C": the unit is shared by both ends)."""
    rng = _RANGE_LEAD_RE.search(text, max(0, m.start() - 40), m.start())
    if not rng or dim in ("fraction", "rcf") or any(q.start <= rng.start("lo") < q.end for q in found):
        return None
    lo = parse_number(rng.group("lo"))
    value = _canonical_value(lo, unit, dim) if lo is not None else None
    if value is None:
        return None
    return Quantity(clean(value), dim, rng.start("lo"), rng.end("lo"), rng.group("lo"), bound="lo")


def _unit_quantities(text: str) -> list[Quantity]:
    """The numbers written with a unit, and the unitless lower ends of their ranges."""
    found: list[Quantity] = []
    for m in _QTY_RE.finditer(text):
        num = parse_number(m.group("num") or m.group("wnum"))
        if num is None:
            continue
        unit, dim = _unit_of(m)
        value = _canonical_value(num, unit, dim)
        if value is None:
            continue
        head = bool(dim == "fraction" and _HEADSPACE_RE.match(text[m.end():m.end() + 30]))
        lo = _range_lead(text, m, unit, dim, found)
        if lo is not None:
            found.append(lo)
        found.append(Quantity(clean(value), dim, m.start(), m.end(), m.group(0), head, bound="hi" if lo else ""))
    return found


def _fraction_quantities(text: str, found: list[Quantity]) -> list[Quantity]:
    """Fraction words ("half", "two-thirds"), or a fraction of one unit ("half a gallon")."""
    out: list[Quantity] = []
    for m in _FRACTION_RE.finditer(text):
        if any(q.start <= m.start() < q.end for q in found):
            continue
        frac = _FRACTION_WORDS[m.group("frac").lower()]
        n = parse_number(m.group("num")) if m.group("num") else 1.0
        if n is None:
            continue
        unit = _OF_UNIT_RE.match(text, m.end())
        if unit is not None:
            pu, dim = _unit_of(unit)
            value = _canonical_value(n * frac, pu, dim) if dim not in ("fraction", "rcf") else None
            if value is not None:
                out.append(Quantity(clean(value), dim, m.start(), unit.end(), text[m.start():unit.end()]))
                continue
        head = bool(_HEADSPACE_RE.match(text[m.end():m.end() + 30]))
        out.append(Quantity(clean(n * frac), "fraction", m.start(), m.end(), m.group(0), head))
    return out


def find_quantities(text: str) -> list[Quantity]:
    """Every quantity in `text`, leftmost first, spans not overlapping."""
    found = _unit_quantities(text)
    found += _fraction_quantities(text, found)
    found += [q for q in find_ph(text) if not any(f.start <= q.start < f.end for f in found)]
    return _mark_ranges(text, _drop_restatements(text, sorted(found, key=lambda q: q.start)))


_RANGE_JOIN_RE = re.compile(r"\s*(?:-|–|to|and|through)\s*", re.I)
# what may stand before the lower end of a range joined by "to": a range word, a setting or a
# stated level ("between", "within", "at", "with", "of", "set to", "kept at", a heading colon)
_RANGE_LEAD_TO_RE = re.compile(r"(?:\b(?:between|within|range(?:\s+of)?|at|with|of|is|are|be|stays?|remains?|lies?|"
                               r"kept|keep|set(?:\s+to)?|from)|:)\s*$", re.I)
# a change of state ("heat from 20 °C to 80 °C", "dilute 10 mL to 100 mL"): no range
_CHANGE_RE = re.compile(r"\b(?:heat\w*|cool\w*|warm\w*|ramp\w*|rais\w*|lower\w*|dilut\w*|increas\w*|decreas\w*|"
                        r"bring\w*|brought|rise\w*|rising|fall\w*|drop\w*|reduc\w*|concentrat\w*|go(?:es)?)\s+(?:\w+\s+){0,3}?"
                        r"(?:from\s+)?$", re.I)


def _mark_ranges(text: str, qs: list[Quantity]) -> list[Quantity]:
    """Two quantities of one dimension joined as a range, each with its unit ("between 5 N
    and 30 N", "at 8 N to 25 N", "2 °C - 8 °C"): the ends are marked lo / hi (the lower value
    first). "and" joins a range only after "between"; "to" not after a verb of change."""
    out = list(qs)
    for i in range(len(out) - 1):
        a, b = out[i], out[i + 1]
        if a.bound or b.bound or a.dimension != b.dimension or a.dimension == "rcf" or a.value >= b.value:
            continue
        join = text[a.end:b.start]
        if not _RANGE_JOIN_RE.fullmatch(join):
            continue
        lead = text[max(0, a.start - 40):a.start]
        if re.search(r"\band\b", join, re.I) and not re.search(r"\bbetween\s+$", lead, re.I):
            continue  # "10 mL and 20 mL": two amounts, no range
        if re.search(r"\b(?:to|through)\b", join, re.I) and (not _RANGE_LEAD_TO_RE.search(lead) or _CHANGE_RE.search(lead)):
            continue
        out[i] = Quantity(a.value, a.dimension, a.start, a.end, a.surface, a.headspace, bound="lo")
        out[i + 1] = Quantity(b.value, b.dimension, b.start, b.end, b.surface, b.headspace, bound="hi")
    return out


_PH_NUM = r"\d+(?:\.\d+)?"
# words that may stand between "pH" and its number: a verb of being, a comparison, a range word
_PH_GAP = (r"(?:is|are|of|value|values|reading|must|should|shall|be|been|kept|keep|stays?|remains?|lies?|"
           r"under|below|above|over|beyond|at|least|most|than|less|more|greater|lower|higher|not|never|no|"
           r"exceeds?|exceeding|falls?|drops?|rises?|between|from|within|range|of|to|up|down|outside|"
           r"neutrali[sz]ed|adjusted|brought)")
_PH_RE = re.compile(r"\bpH\b(?P<gap>(?:\s+" + _PH_GAP + r"\b){0,6}\s*)(?P<lo>" + _PH_NUM + r")"
                    r"(?:\s*(?:-|–|to|and)\s*(?P<hi>" + _PH_NUM + r"))?(?![\w%°]|\.\d)")
_PH_MORE_RE = re.compile(r"\s*(?:,\s*)?(?:or|and)\s+(?:[a-z]+\s+){0,2}?(?P<n>" + _PH_NUM + r")(?![\w%°]|\.\d)", re.I)


def find_ph(text: str) -> list[Quantity]:
    """pH values: a unitless number that the word pH governs ("a pH under 2", "pH 5.5-9",
    "pH between 5.5 and 9", "pH below 2 or above 12.5"); dimension `acidity`, unit pH. A range
    marks its ends (`bound` lo / hi)."""
    out: list[Quantity] = []
    for m in _PH_RE.finditer(text):
        if re.search(r"\d|[.;:]", m.group("gap")):
            continue  # another number or a clause break lies between the word and the number
        lo = float(m.group("lo"))
        if m.group("hi") is not None:
            hi = float(m.group("hi"))
            out.append(Quantity(lo, "acidity", m.start("lo"), m.end("lo"), m.group("lo"), bound="lo"))
            out.append(Quantity(hi, "acidity", m.start("hi"), m.end("hi"), m.group("hi"), bound="hi"))
            continue
        out.append(Quantity(lo, "acidity", m.start("lo"), m.end("lo"), m.group("lo")))
        more = _PH_MORE_RE.match(text, m.end())
        if more:  # "pH below 2 or above 12.5": the second number speaks of the same pH
            out.append(Quantity(float(more.group("n")), "acidity", more.start("n"), more.end("n"), more.group("n")))
    return out


def _drop_restatements(text: str, qs: list[Quantity]) -> list[Quantity]:
    """A parenthesis that restates the quantities before it in another unit ("80 to 120 fpm
    (0.4 to 0.6 m/s)", "18 in (46 cm)") says one limit twice: keep the side written in the
    canonical (SI) unit, the one a rule's author converted to."""
    out = list(qs)
    for pm in re.finditer(r"\(([^()]*)\)", text):
        inner = [q for q in out if pm.start() < q.start < pm.end()]
        if not inner:
            continue
        dim = inner[0].dimension
        before = [q for q in out if q.end <= pm.start() and q.dimension == dim and
                  re.fullmatch(r"[\s\d.,]*(?:(?:and|to|or)\s+[\d.,]+\s*)?", text[q.end:pm.start()].replace(q.surface, ""))]
        if not before or any(q.dimension != dim for q in inner) or dim in ("fraction", "rcf"):
            continue
        tail = before[-1]
        lead = [q for q in out if q.end <= pm.start() and q.dimension == dim and tail.start - q.end <= 20 and q is not tail
                and re.fullmatch(r"\s*(?:and|to|-|–)\s*", text[q.end:tail.start])]
        outer = lead + [tail]
        if text[pm.start() - 1:pm.start()].strip() or pm.start() - tail.end > 2:
            continue
        unit_bearing = lambda qs_: [q for q in qs_ if not re.fullmatch(r"[\d.,]+", q.surface)]  # noqa: E731
        inner_si = all(_is_canonical(q) for q in unit_bearing(inner))
        drop = outer if inner_si and not all(_is_canonical(q) for q in unit_bearing(outer)) else inner
        out = [q for q in out if q not in drop]
    return out


def _is_canonical(q: Quantity) -> bool:
    """The quantity is written in a metric (SI-family) unit."""
    return bool(re.search(r"(?:°\s*C|\bdeg(?:rees)?\s*C\b|\b(?:m|cm|mm|km|mL|ml|L|l|g|kg|mg|N|kN|Pa|kPa|MPa|bar|mbar)\b|"
                          r"m/s|mm/s|cm/s|celsius|met(?:er|re)s?|lit(?:er|re)s?|grams?|newtons?|pascals?)", q.surface, re.I))
