"""LabGuard shield: the runtime over `semantics`: monitors, repair, and the Shield.

Lab state, semantic actions, the effect model and the term environment live in `semantics`
(`semantics.state`, `semantics.action`, `semantics.effects`, `semantics.env`); `Shield`,
`compile_spec`, `Decision` are loaded on first use.
"""

from __future__ import annotations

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
    import importlib

    return getattr(importlib.import_module(mod), name)
