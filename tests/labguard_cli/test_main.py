"""The console entry point: usage errors are one line on stderr with exit 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

LABGUARD = str(Path(sys.executable).with_name("labguard"))


@pytest.mark.parametrize("args", [["parse"], ["bogus"], ["parse", "--bogus", "x"], ["registry", "lookup"],
                                  ["check"], ["verify"]])
def test_usage_errors_are_one_line(args: list[str]) -> None:
    r = subprocess.run([LABGUARD, *args], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    assert "Traceback" not in r.stderr


def test_help_and_negative_number_arguments() -> None:
    r = subprocess.run([LABGUARD, "--help"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "Usage" in r.stdout
    r = subprocess.run([LABGUARD, "parse", "-1 > dest.volume_ml", "--json"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert '"canonical": "-1 > dest.volume_ml"' in r.stdout


def test_version_and_module_entry_point() -> None:
    from importlib.metadata import version

    r = subprocess.run([LABGUARD, "--version"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == f"labguard {version('labguard')}"
    r = subprocess.run([sys.executable, "-m", "labguard_cli", "--version"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.startswith("labguard ")


def test_packages_are_marked_typed() -> None:
    root = Path(__file__).resolve().parents[2]
    for pkg in ("ir", "smt", "shield", "grounding", "qp_filter", "robosuite_envs", "labguard_cli", "bench", "policy"):
        assert (root / pkg / "py.typed").is_file(), pkg
