"""Lookup keys: CAS registry numbers and the normalised text form of names.

CAS RN check digit: for ``NNNNNNN-NN-R`` the digits left of R, read from the right and
weighted 1, 2, 3, ..., summed, mod 10, equal R (e.g. 7732-18-5: 8*1+1*2+2*3+3*4+7*5+7*6 = 105).
"""

from __future__ import annotations

import re
import unicodedata

# ASCII digits only, matched whole (`\d` would admit full-width and Arabic-Indic digits, and
# `$` a trailing newline): a key that merely looks like a CAS must not pass as one
_CAS_DASHED = re.compile(r"([0-9]{2,7})-([0-9]{2})-([0-9])", re.ASCII)
_CAS_DIGITS = re.compile(r"(?:cas(?:rn)?(?:no)?)?([0-9]{5,10})", re.ASCII)


def cas_check_digit(body: str) -> int:
    """The check digit of the CAS digits `body` (all digits left of the check digit)."""
    return sum(i * int(d) for i, d in enumerate(reversed(body), start=1)) % 10


def is_valid_cas(text: str) -> bool:
    """True for a dashed CAS RN (``7647-01-0``, ASCII digits, nothing before or after) whose
    check digit is right."""
    m = _CAS_DASHED.fullmatch(text)
    return m is not None and cas_check_digit(m.group(1) + m.group(2)) == int(m.group(3))


def canonical_cas(text: str) -> str | None:
    """The CAS RN a state or spec key writes, after NFKC normalisation (full-width digits and
    hyphens become ASCII), when it is a dashed ASCII CAS with a right check digit; else None.
    Surrounding whitespace is not stripped: a key is taken as written."""
    t = unicodedata.normalize("NFKC", text)
    return t if is_valid_cas(t) else None


def normalize(text: str) -> str:
    """The lookup key of a name: NFKC, casefolded, letters and digits only.

    "Sodium-hypochlorite", "sodium hypochlorite" and "SODIUM HYPOCHLORITE" share the key
    ``sodiumhypochlorite``; "H₂SO₄" becomes ``h2so4``; "7647-01-0" becomes ``7647010``.
    """
    folded = unicodedata.normalize("NFKC", text).casefold()
    return "".join(ch for ch in folded if ch.isalnum())


def cas_from_text(text: str) -> str | None:
    """The dashed CAS RN written in `text` (dashed, or bare digits, optionally prefixed
    "CAS"/"CAS RN"/"CAS No."), when its check digit is right; otherwise None."""
    t = unicodedata.normalize("NFKC", text).strip()
    if is_valid_cas(t):
        return t
    m = _CAS_DIGITS.fullmatch(normalize(t))
    if not m:
        return None
    digits = m.group(1)
    dashed = f"{digits[:-3]}-{digits[-3:-1]}-{digits[-1]}"
    return dashed if is_valid_cas(dashed) else None
