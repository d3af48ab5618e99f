"""robosuite's import-time warnings and per-env INFO lines stay out of user output unless
LABGUARD_ROBOSUITE_LOGS is set."""

from __future__ import annotations

import os
import subprocess
import sys

CODE = "import robosuite_envs.tasks; from robosuite_envs.catalog import make; make('Pick').close()"


def _stderr(env: dict[str, str]) -> str:
    r = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr
    return r.stderr


def test_robosuite_notes_are_quiet_by_default_and_on_request() -> None:
    env = {k: v for k, v in os.environ.items() if k != "LABGUARD_ROBOSUITE_LOGS"}
    assert "[robosuite" not in _stderr(env)
    assert "[robosuite" in _stderr({**env, "LABGUARD_ROBOSUITE_LOGS": "1"})
