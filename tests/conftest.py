"""Suite-wide test setup.

Tests are imported with pytest's importlib mode (so two packages may both have a
`test_cli.py`); their helper modules (`shieldkit`, `toy_env`, ...) are importable because each
test folder is put on `sys.path` here.
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path
from typing import Any, Iterator

import pytest

for _folder in sorted(p for p in Path(__file__).parent.iterdir() if p.is_dir() and not p.name.startswith((".", "_"))):
    if str(_folder) not in sys.path:
        sys.path.append(str(_folder))


@pytest.fixture
def ten_seconds() -> Iterator[None]:
    """Fail a test that runs past 10 s (a hang) instead of letting it block the suite."""

    def boom(*_: Any) -> None:
        raise TimeoutError("the test ran past its 10 s bound (a hang)")

    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(10)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
