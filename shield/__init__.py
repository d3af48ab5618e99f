"""LabGuard shield: the runtime over `semantics`: monitors, repair, and the Shield.

Lab state, semantic actions, the effect model and the term environment live in `semantics`
(`semantics.state`, `semantics.action`, `semantics.effects`, `semantics.env`); `Shield`,
`compile_spec`, `Decision` are loaded on first use (PEP 562: importing `shield` alone must not
pull numpy, lark and the registry into a CLI's start-up).
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "Shield": "shield.shield", "Decision": "shield.decision", "Violation": "shield.decision",
    "compile_spec": "shield.compiler", "compile_specs": "shield.compiler",
    "AuditLog": "shield.audit",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'shield' has no attribute {name!r}")
    return getattr(importlib.import_module(mod), name)
