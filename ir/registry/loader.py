"""Loading the registry data files: size limit, pydantic validation, loud failure."""

from __future__ import annotations

import functools
from pathlib import Path

from pydantic import ValidationError

from ir.infile import InputError, read_text
from ir.registry.ghs import current_h_codes
from ir.registry.model import ClassRuleFile, SubstanceFile
from ir.registry.registry import Registry
from ir.registry.types import GroupRule, RegistryDataError
from ir.strict_load import loads_json

DATA_DIR = Path(__file__).with_name("data")
SUBSTANCES_FILE = DATA_DIR / "substances.json"
CLASS_RULES_FILE = DATA_DIR / "class_incompatibility.json"
MAX_DATA_BYTES = 16 * 1024 * 1024


def _read_json(path: Path) -> object:
    try:
        return loads_json(read_text(path, MAX_DATA_BYTES))  # regular file only, capped, UTF-8, no repeated keys
    except InputError as e:
        raise RegistryDataError(f"registry data {e}") from None
    except (OSError, ValueError) as e:
        if isinstance(e, RegistryDataError):
            raise
        raise RegistryDataError(f"cannot read registry data {path}: {e}") from None


def _first_error(e: ValidationError, raw: object, path: Path) -> str:
    err = e.errors()[0]
    loc = list(err.get("loc", ()))
    where = ".".join(str(x) for x in loc)
    if len(loc) >= 2 and loc[0] == "substances" and isinstance(loc[1], int) and isinstance(raw, dict):
        try:
            where += f" (cas {raw['substances'][loc[1]].get('cas')!r})"
        except (KeyError, IndexError, TypeError, AttributeError):
            pass
    return f"{path.name}: {where}: {err.get('msg')} ({e.error_count()} error(s))"


def load_registry(substances_path: str | Path = SUBSTANCES_FILE,
                  class_rules_path: str | Path = CLASS_RULES_FILE,
                  check_ghs: bool = True) -> Registry:
    """Load and validate both data files; RegistryDataError names the first bad entry."""
    sp, cp = Path(substances_path), Path(class_rules_path)
    raw_s, raw_c = _read_json(sp), _read_json(cp)
    try:
        sfile = SubstanceFile.model_validate(raw_s)
    except ValidationError as e:
        raise RegistryDataError(_first_error(e, raw_s, sp)) from None
    try:
        cfile = ClassRuleFile.model_validate(raw_c)
    except ValidationError as e:
        raise RegistryDataError(_first_error(e, raw_c, cp)) from None
    rules = []
    for r in cfile.rules:
        if r.a == r.b:
            raise RegistryDataError(f"{cp.name}: rule {r.a}+{r.b} pairs a group with itself")
        rules.append(GroupRule(r.a, r.b, frozenset(r.hazards), r.reason))
    return Registry(sfile.substances, rules, current_h_codes() if check_ghs else None)


@functools.lru_cache(maxsize=1)
def default_registry() -> Registry:
    """The shipped registry (loaded once per process)."""
    return load_registry()
