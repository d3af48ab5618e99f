"""Shared fixtures of the shield tests (helpers live in shieldkit.py)."""

from __future__ import annotations

from typing import Any

import pytest
from shieldkit import make_state

from ir.registry import default_registry
from semantics.state import LabState


@pytest.fixture(scope="session")
def registry() -> Any:
    return default_registry()


@pytest.fixture
def state() -> LabState:
    return make_state()
