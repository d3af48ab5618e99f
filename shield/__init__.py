"""LabGuard shield: lab state, semantic actions, the effect model, monitors, and the Shield.

Import the parts you need (`shield.state`, `shield.action`, `shield.effects`, `shield.env`
are light); `Shield`, `compile_spec`, `Decision` are loaded on first use (PEP 562: importing
`shield` alone must not pull numpy, lark and the registry into a CLI's start-up).
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "Shield": "shield.shield", "Decision": "shield.decision", "Violation": "shield.decision",
    "compile_spec": "shield.compiler", "compile_specs": "shield.compiler", "CompileError": "shield.compiler",
    "LabState": "shield.state", "SemanticAction": "shield.action", "apply_effect": "shield.effects",
    "StateEnv": "shield.env", "AuditLog": "shield.audit",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'shield' has no attribute {name!r}")
    return getattr(importlib.import_module(mod), name)
