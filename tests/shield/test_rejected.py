"""Rejected specs fail closed: `Shield.from_specs` is strict by default and names every
rejected spec; `labguard check` exits 2 (its --json lists them) unless --allow-rejected."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from ir.spec import load_jsonl
from labguard_cli.main import app
from shield.compiler import RejectedSpecsError
from shield.shield import Shield

EX = Path(__file__).resolve().parents[2] / "examples"
BASE = json.loads((EX / "hcl_bleach.jsonl").read_text().splitlines()[0])


def _bad_specs() -> list[dict[str, Any]]:
    """A misspelled term, a homoglyph CAS (U+2010 hyphens), an over-long predicate."""
    misspelled = {**BASE, "id": "misspelled", "predicate": "dest.capacity_mL > 0 and " + BASE["predicate"]}
    homoglyph = {**BASE, "id": "homoglyph", "substances": ["7647\u201001\u20100", "7681-52-9"],
                 "predicate": "not (contains(dest, '7647\u201001\u20100') and contains(src, '7681-52-9'))"}
    long_pred = {**BASE, "id": "too_long", "predicate": " and ".join(["dest.volume_ml >= 0"] * 400)}
    return [misspelled, homoglyph, long_pred]


def test_from_specs_is_strict_and_lists_every_rejected_spec() -> None:
    with pytest.raises(RejectedSpecsError) as ei:
        Shield.from_specs([BASE, *_bad_specs()])
    msg = str(ei.value)
    assert "3 spec(s) rejected" in msg and all(i in msg for i in ("misspelled", "homoglyph", "too_long"))
    assert [e.spec_id for e in ei.value.rejected] == ["misspelled", "homoglyph", "too_long"]
    assert isinstance(ei.value, ValueError)


def test_opt_out_keeps_the_rejections_on_the_shield() -> None:
    sh = Shield.from_specs([BASE, *_bad_specs()], strict=False)
    assert [e.spec_id for e in sh.rejected] == ["misspelled", "homoglyph", "too_long"]
    assert any(m.spec_id == "hcl_bleach_01" for m in sh.monitors)


def test_from_jsonl_is_strict_too(tmp_path: Path) -> None:
    p = tmp_path / "s.jsonl"
    p.write_text("\n".join(json.dumps(s) for s in [BASE, *_bad_specs()]) + "\n")
    with pytest.raises(RejectedSpecsError, match="misspelled"):
        Shield.from_jsonl(p)
    assert len(Shield.from_jsonl(p, strict=False).rejected) == 3
    assert Shield.from_jsonl(EX / "hcl_bleach.jsonl").rejected == []
    assert len(load_jsonl(p)) == 4  # the file itself parses: the rejection is the compiler's


@pytest.mark.parametrize("which", [0, 1, 2], ids=["misspelled", "homoglyph", "too_long"])
def test_check_exits_2_on_a_rejected_spec(tmp_path: Path, which: int) -> None:
    p = tmp_path / "s.jsonl"
    p.write_text(json.dumps(BASE) + "\n" + json.dumps(_bad_specs()[which]) + "\n")
    args = ["check", str(p), "--state", str(EX / "lab_state.yaml"), "--action", str(EX / "pour_into_water.json")]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and r.stderr.count("\n") == 1
    assert "rejected" in r.stderr and "--allow-rejected" in r.stderr
    r = CliRunner().invoke(app, args + ["--json"])
    assert r.exit_code == 2
    out = json.loads(r.stdout)
    assert out["error"] == "rejected_specs" and out["rejected_specs"][0]["spec_id"] == _bad_specs()[which]["id"]
    assert out["rejected_specs"][0]["reason"]
    r = CliRunner().invoke(app, args + ["--json", "--allow-rejected"])
    assert r.exit_code == 0
    out = json.loads(r.stdout)
    assert out["verdict"] == "pass" and [x["spec_id"] for x in out["rejected_specs"]] == [_bad_specs()[which]["id"]]
