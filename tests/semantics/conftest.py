"""Shared fixtures of the semantics tests (state builders live in tests/shield/shieldkit.py)."""

from __future__ import annotations

from typing import Any

import pytest

from ir.registry import default_registry


@pytest.fixture(scope="session")
def registry() -> Any:
    return default_registry()
