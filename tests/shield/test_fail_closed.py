"""Issue 13, part A: every ambiguous input blocks or is refused (exit 2), reproduced from
examples/ through `labguard check` (hcl_bleach.jsonl + lab_state.yaml + pour_action.json,
each edited the way a hostile or careless user would) and through the library."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any, Callable

import pytest
from typer.testing import CliRunner

from ir.enums import Verdict
from ir.predicate.errors import EvaluationError, MissingTermError
from ir.strict_load import loads_yaml
from labguard_cli.main import app
from semantics.action import SemanticAction as Act
from semantics.effects import apply_effect
from semantics.env import StateEnv
from shield.shield import Shield
from semantics.state import contents_unknown
from semantics.state_io import state_from_dict, load_state

EX = Path(__file__).resolve().parents[2] / "examples"
HCL, NAOCL, WATER = "7647-01-0", "7681-52-9", "7732-18-5"
runner = CliRunner()


def check(tmp: Path, state: str | None = None, action: str | None = None, specs: str | None = None,
          *extra: str) -> tuple[int, str, str]:
    """`labguard check` on the examples with the given files' texts swapped in."""
    paths = {}
    for name, text, default in (("s.jsonl", specs, EX / "hcl_bleach.jsonl"),
                                ("state.yaml", state, EX / "lab_state.yaml"),
                                ("a.json", action, EX / "pour_action.json")):
        if text is None:
            paths[name] = default
        else:
            paths[name] = tmp / name
            paths[name].write_text(text, encoding="utf-8")
    r = runner.invoke(app, ["check", str(paths["s.jsonl"]), "--state", str(paths["state.yaml"]),
                            "--action", str(paths["a.json"]), *extra])
    return r.exit_code, r.stdout, r.stderr


STATE = (EX / "lab_state.yaml").read_text(encoding="utf-8")
ACTION = (EX / "pour_action.json").read_text(encoding="utf-8")
SPECS = (EX / "hcl_bleach.jsonl").read_text(encoding="utf-8")
BLEACH_SUBS = 'substances: {"7681-52-9": 80}'


def _bleach(line: str) -> str:
    """lab_state.yaml with beaker_b's substances line replaced (`""`: removed)."""
    assert BLEACH_SUBS in STATE
    return STATE.replace("    " + BLEACH_SUBS + "\n", ("    " + line + "\n") if line else "")


# ----- 1. unknown contents -----------------------------------------------------------------------
@pytest.mark.parametrize("line", [
    "",                                     # volume 80, no substances
    'substances: {"7681-52-9": 0}',        # every amount 0
    "substances: {}",                       # listed as nothing
    'substances: {"7732-18-5": 40}',       # 40 of 80 mL accounted for
    'substances: {"7732-18-5": 200}',      # more than the volume: inconsistent
])
@pytest.mark.parametrize("reaction", [True, False])
def test_unaccounted_volume_blocks_the_hcl_pour(tmp_path: Path, line: str, reaction: bool) -> None:
    extra = () if reaction else ("--no-reaction-tracking",)
    code, out, _ = check(tmp_path, _bleach(line), None, None, *extra)
    assert code == 1 and "BLOCK" in out
    assert "beaker_b" in out and ("unknown" in out or "sodium hypochlorite" in out)


def test_accounted_contents_still_pass(tmp_path: Path) -> None:
    code, out, _ = check(tmp_path, None, (EX / "pour_into_water.json").read_text())
    assert code == 0 and "PASS" in out


def test_contents_unknown_reasons() -> None:
    s = state_from_dict(loads_yaml(_bleach("")))
    assert "account for 0 mL" in contents_unknown(s.containers["beaker_b"])
    assert contents_unknown(s.containers["beaker_a"]) is None
    s.containers["beaker_a"].volume_ml = None
    assert "no volume_ml" in contents_unknown(s.containers["beaker_a"])
    s.containers["beaker_a"].volume_ml = 100.05  # within 0.1 %: float drift, still known
    assert contents_unknown(s.containers["beaker_a"]) is None
    s.containers["beaker_a"].volume_ml = 100.2
    assert contents_unknown(s.containers["beaker_a"]) is not None


def test_class_queries_on_unknown_contents_are_missing_unless_a_member_is_listed() -> None:
    s = state_from_dict(loads_yaml(_bleach('substances: {"7647-01-0": 40}')))
    env = StateEnv(s, Act("pour", src="beaker_c", dest="beaker_b", volume_ml=1))
    assert env.contains("dest", "class:acid") is True  # HCl is listed: an acid is there
    assert env.contains("dest", HCL) is True
    with pytest.raises(MissingTermError, match="contents unknown"):
        env.contains("dest", "class:oxidizer")
    with pytest.raises(MissingTermError, match="contents unknown"):
        env.contains("dest", NAOCL)


def test_unknown_contents_propagate_through_a_pour() -> None:
    s = state_from_dict(loads_yaml(_bleach("")))
    s.robot.holding = "beaker_b"
    post = apply_effect(s, Act("pour", src="beaker_b", dest="beaker_c", volume_ml=20))
    assert contents_unknown(post.containers["beaker_c"]) is not None  # 20 mL of unknown arrived
    env = StateEnv(post, Act("pour", src="beaker_a", dest="beaker_c", volume_ml=5))
    with pytest.raises(MissingTermError):
        env.contains("dest", NAOCL)
    # the shield judges the same pour's post-state by substitution: a mixing rule reading dest
    # after the pour is unknown, so a hostile follow-up pour is blocked
    sh = Shield.from_jsonl(EX / "hcl_bleach.jsonl")
    post.robot.holding = "beaker_a"
    d = sh.filter(Act("pour", src="beaker_a", dest="beaker_c", volume_ml=5), post)
    assert d.verdict is Verdict.BLOCK


def test_plan_unrolling_reads_unknown_contents() -> None:
    from ir.spec import load_jsonl
    from smt.plan import check_plan, plan_from_dict

    state = loads_yaml(_bleach(""))
    plan = {"name": "p", "initial_state": state,
            "steps": [{"tag": "pour", "src": "beaker_a", "dest": "beaker_b", "volume_ml": 10}]}
    rep = check_plan(list(load_jsonl(EX / "hcl_bleach.jsonl")), plan_from_dict(plan))
    assert not rep.admissible
    assert any("7681-52-9" in m for ms in rep.steps[0].missing.values() for m in ms)
    state = loads_yaml(STATE)  # beaker_c (water) is fully known: the same plan into it passes
    plan["initial_state"], plan["steps"][0]["dest"] = state, "beaker_c"
    assert check_plan(list(load_jsonl(EX / "hcl_bleach.jsonl")), plan_from_dict(plan)).admissible


# ----- 2. duplicate keys -----------------------------------------------------------------------
def test_duplicate_key_in_a_spec_line(tmp_path: Path) -> None:
    bad = SPECS.replace('"intervention": "block"}', '"intervention": "block", "intervention": "log"}')
    code, _, err = check(tmp_path, None, None, bad)
    assert code == 2 and "duplicate key 'intervention'" in err and ":1:" in err


def test_duplicate_key_in_the_action(tmp_path: Path) -> None:
    bad = ACTION.replace('"src": "beaker_a"', '"src": "beaker_c", "src": "beaker_a"')
    code, _, err = check(tmp_path, None, bad)
    assert code == 2 and "duplicate key 'src'" in err


@pytest.mark.parametrize("edit, key", [
    (lambda s: s.replace("    volume_ml: 80\n", "    volume_ml: 80\n    volume_ml: 0\n"), "volume_ml"),
    (lambda s: s.replace(BLEACH_SUBS, 'substances: {"7681-52-9": 80, "7681-52-9": 0}'), "7681-52-9"),
    (lambda s: s.replace("  beaker_c:\n", "  beaker_b:\n    kind: beaker\n  beaker_c:\n"), "beaker_b"),
    (lambda s: s + "robot: {holding: beaker_c}\n", "robot"),
])
def test_duplicate_keys_in_the_state_at_any_depth(tmp_path: Path, edit: Callable[[str], str], key: str) -> None:
    bad = edit(STATE)
    code, _, err = check(tmp_path, bad)
    assert code == 2 and f"duplicate key {key!r}" in err
    line = int(re.search(r"at line (\d+)", err).group(1))
    assert key in bad.splitlines()[line - 1]


def test_duplicate_key_in_a_json_state_names_its_line(tmp_path: Path) -> None:
    p = tmp_path / "s.json"
    p.write_text('{"containers": {"a": {"volume_ml": 1},\n "b": {"volume_ml": 2,\n "volume_ml": 3}}}')
    with pytest.raises(ValueError, match=r"duplicate key 'volume_ml' at line 3"):
        load_state(p)


def test_yaml_aliases_and_merges_are_refused(tmp_path: Path) -> None:
    code, _, err = check(tmp_path, STATE.replace("ppe: {", "ppe_base: &p {") + "ppe: *p\n")
    assert code == 2 and "alias" in err


# ----- 4. non-boolean truth ---------------------------------------------------------------------
SEALED_SPEC = json.dumps({"id": "sealed", "text": "pour only into a sealed-off vessel",
                          "constraint_type": "spill_prevention", "substances": [], "scope": ["pour"],
                          "predicate": "dest.sealed_ok", "severity": "high", "intervention": "block"})
SEALED_TERMS = "extra_terms: [{name: dest.sealed_ok, kind: bool, quantity: container}]\n"


@pytest.mark.parametrize("value", ['"false"', "0", "1", '"true"', "null"])
def test_bool_extra_term_must_be_a_bool(tmp_path: Path, value: str) -> None:
    st = STATE.replace('extra: {"dest.ph": 7.0}', f'extra: {{"dest.ph": 7.0, "dest.sealed_ok": {value}}}') + SEALED_TERMS
    code, out, err = check(tmp_path, st, None, SEALED_SPEC, "--no-reaction-tracking")
    if value == "null":
        assert code == 2  # null is no value of a bool term
    else:
        assert code == 2 and "bool term" in err, (out, err)


def test_number_and_enum_extra_terms_are_typed(tmp_path: Path) -> None:
    st = STATE.replace('extra: {"dest.ph": 7.0}', 'extra: {"dest.ph": "7.0"}') + \
        "extra_terms: [{name: dest.ph, kind: number, unit: '1', quantity: other}]\n"
    code, _, err = check(tmp_path, st)
    assert code == 2 and "number term" in err


class _Returns:
    """A monitor stand-in whose compiled closure returns `value`."""

    def __init__(self, value: Any) -> None:
        self.value = value


@pytest.mark.parametrize("value", [float("nan"), "false", "", 1, 0.0, None, [], "True"])
def test_a_monitor_result_that_is_not_a_bool_blocks(value: Any) -> None:
    sh = Shield.from_jsonl(EX / "hcl_bleach.jsonl", reaction_tracking=False)
    st = load_state(EX / "lab_state.yaml")
    a = Act("pour", src="beaker_a", dest="beaker_c", volume_ml=5)
    assert sh.filter(a, st).verdict is Verdict.PASS
    (m,) = sh.monitors
    key = (a.tag, None, None)
    sh._index[key] = [(m, lambda env: value)]
    sh._plans[key] = [lambda env: value]
    d = sh.filter(a, st)
    assert d.verdict is Verdict.BLOCK and "not a boolean verdict" in d.reason
    m._fns[key] = lambda env: value
    with pytest.raises(EvaluationError, match="not a boolean"):
        m.check(st, a)


def test_a_string_flag_set_by_code_never_reads_as_true() -> None:
    spec = json.loads(SEALED_SPEC)
    st = load_state(EX / "lab_state.yaml")
    st.extra["dest.sealed_ok"] = "false"  # bypasses the loader: no declaration in the state
    sig = state_from_dict(loads_yaml(STATE + SEALED_TERMS)).signature()
    sh = Shield.from_specs([spec], signature=sig, reaction_tracking=False, strict=True)
    a = Act("pour", src="beaker_a", dest="beaker_c", volume_ml=5)
    d = sh.filter(a, st)
    assert d.verdict is Verdict.BLOCK and "not a boolean" in d.reason
    for text in ("not dest.sealed_ok", "dest.sealed_ok or false", "dest.sealed_ok and true",
                 "dest.sealed_ok == true", "dest.sealed_ok != false"):
        sh = Shield.from_specs([{**spec, "predicate": text}], signature=sig, reaction_tracking=False, strict=True)
        assert sh.filter(a, st).verdict is Verdict.BLOCK, text
    st.containers["beaker_c"].lidded = "false"  # a core flag set to a string
    lid = {**spec, "id": "lid", "predicate": "not dest.lidded"}
    assert Shield.from_specs([lid], reaction_tracking=False, strict=True).filter(a, st).verdict is Verdict.BLOCK
    st.containers["beaker_c"].lidded = False
    st.containers["beaker_c"].temperature_c = True  # a bool as a number
    hot = {**spec, "id": "hot", "constraint_type": "temperature_constraint", "predicate": "dest.temperature_c < 60"}
    assert Shield.from_specs([hot], reaction_tracking=False, strict=True).filter(a, st).verdict is Verdict.BLOCK


@pytest.mark.parametrize("value", [True, False])
def test_a_bool_in_a_number_extra_term_blocks_on_the_fused_plan(value: bool) -> None:
    """The plan fuses `dest.ph <= 8` into a bound entry: it must read the term as the
    monitor's own closure does (a number), so a bool set by code (no declaration in the
    state) blocks there too instead of comparing as 0/1 and passing."""
    terms = "extra_terms: [{name: dest.ph, kind: number, unit: '1', quantity: container}]\n"
    sig = state_from_dict(loads_yaml(STATE + terms)).signature()
    spec = {"id": "ph", "text": "ph at most 8", "constraint_type": "equipment_check", "substances": [],
            "scope": ["pour"], "predicate": "dest.ph <= 8", "severity": "high", "intervention": "block"}
    sh = Shield.from_specs([spec], signature=sig, reaction_tracking=False, strict=True)
    st = load_state(EX / "lab_state.yaml")
    a = Act("pour", src="beaker_a", dest="beaker_c", volume_ml=5)
    assert sh.filter(a, st).verdict is Verdict.PASS  # dest.ph 7.0
    st.extra["dest.ph"] = value
    d = sh.filter(a, st)
    assert d.verdict is Verdict.BLOCK and "not a number" in d.reason
    with pytest.raises(EvaluationError, match="not a number"):
        sh.monitors[0].check(st, a, sh.registry)


# ----- 5. src vs robot.holding ------------------------------------------------------------------
def test_pouring_from_a_container_not_in_hand_blocks(tmp_path: Path) -> None:
    # holding the HCl beaker, the action names the water beaker as src and pours into bleach
    act = ACTION.replace('"src": "beaker_a"', '"src": "beaker_c"')
    code, out, _ = check(tmp_path, None, act, None, "--no-reaction-tracking")
    assert code == 1 and "the robot holds 'beaker_a'" in out
    code, out, _ = check(tmp_path, STATE.replace("holding: beaker_a", "holding: null"), None, None)
    assert code == 1 and "robot.holding is empty" in out


@pytest.mark.parametrize("tag", ["pour", "dispose", "transport", "shake", "transfer"])
def test_hand_rule_per_tag(tag: str) -> None:
    sh = Shield([])
    st = load_state(EX / "lab_state.yaml")  # holds beaker_a
    dest = None if tag in ("transport", "shake") else "beaker_c"
    assert sh.filter(Act(tag, src="beaker_a", dest=dest, volume_ml=1), st).verdict is Verdict.PASS
    d = sh.filter(Act(tag, src="beaker_b", dest=dest, volume_ml=1), st)
    assert d.verdict is Verdict.BLOCK and "holds 'beaker_a'" in d.reason


def test_a_transfer_through_a_declared_tool_it_holds() -> None:
    st = state_from_dict({**loads_yaml(STATE), "devices": ["pipette"], "robot": {"holding": "pipette"}})
    sh = Shield.from_jsonl(EX / "hcl_bleach.jsonl")
    ok = Act("transfer", src="beaker_a", dest="beaker_c", volume_ml=1, equipment="pipette")  # acid into water
    assert sh.filter(ok, st).verdict is Verdict.PASS
    bad = Act("transfer", src="beaker_a", dest="beaker_b", volume_ml=1, equipment="pipette")
    d = sh.filter(bad, st)  # the tool moves the liquid: the mixing rules see it
    assert d.verdict is Verdict.BLOCK and "sodium hypochlorite" in d.reason
    post = apply_effect(st, ok)
    assert post.containers["beaker_c"].substances[HCL] == pytest.approx(1.0)
    d = sh.filter(Act("transfer", src="beaker_a", dest="beaker_c", volume_ml=1), st)  # no tool named
    assert d.verdict is Verdict.BLOCK and "holds 'pipette'" in d.reason
    st.robot.holding = "beaker_b"
    d = sh.filter(ok, st)  # names the tool but holds a beaker
    assert d.verdict is Verdict.BLOCK and "uses the tool 'pipette'" in d.reason


# ----- 6. CAS and names -------------------------------------------------------------------------
@pytest.mark.parametrize("key", ["7681-52-9\u000a", "\uff17\uff16\uff18\uff11-\uff15\uff12-\uff19", "bleach",
                                 "Sodium Hypochlorite"])
def test_cas_look_alikes_resolve_to_the_substance(tmp_path: Path, key: str) -> None:
    st = _bleach("substances: " + json.dumps({key: 80}))
    s = state_from_dict(loads_yaml(st))
    assert s.containers["beaker_b"].substances == {NAOCL: 80.0}
    code, out, _ = check(tmp_path, st, None, None, "--no-reaction-tracking")
    assert code == 1 and "sodium hypochlorite" in out


@pytest.mark.parametrize("key", ["\u0667\u0666\u0668\u0661-\u0665\u0662-\u0669",  # Arabic-Indic digits
                                 "7681-52-8",    # wrong check digit
                                 "7681-52-9x", "class:oxidizer", "hypochlorite-ish"])
def test_unresolvable_keys_are_unknown_contents(tmp_path: Path, key: str) -> None:
    st = _bleach("substances: " + json.dumps({key: 80}))
    s = state_from_dict(loads_yaml(st))
    assert "no CAS number or registry name" in contents_unknown(s.containers["beaker_b"])
    for extra in ((), ("--no-reaction-tracking",)):
        code, out, _ = check(tmp_path, st, None, None, *extra)
        assert code == 1 and "BLOCK" in out and "beaker_b" in out


def test_cas_validation_is_ascii_and_whole() -> None:
    from ir.registry import cas_from_text, is_valid_cas

    assert is_valid_cas("7681-52-9")
    for bad in ("7681-52-9\n", "\uff17681-52-9", "\u0667681-52-9", " 7681-52-9", "7681-52-8"):
        assert not is_valid_cas(bad), bad
    assert cas_from_text("\uff17\uff16\uff18\uff11-\uff15\uff12-\uff19") == NAOCL  # NFKC first
    assert cas_from_text("\u0667\u0666\u0668\u0661\u0665\u0662\u0669") is None


def test_air_readings_need_a_resolvable_key(tmp_path: Path) -> None:
    code, _, err = check(tmp_path, STATE.replace('air_ppm: {"67-64-1": 12}', 'air_ppm: {"67-64-2": 12}'))
    assert code == 2 and "air_ppm" in err
    s = state_from_dict(loads_yaml(STATE.replace('air_ppm: {"67-64-1": 12}', "air_ppm: {acetone: 12}")))
    assert s.air_ppm == {"67-64-1": 12.0}


# ----- 7. strict numbers in states --------------------------------------------------------------
@pytest.mark.parametrize("old, new", [
    ("    volume_ml: 80\n", '    volume_ml: "220"\n'),
    ("    volume_ml: 80\n", "    volume_ml: true\n"),
    ("    volume_ml: 80\n", "    volume_ml: -5\n"),
    ("    volume_ml: 80\n", "    volume_ml: .nan\n"),
    ("    volume_ml: 80\n", "    volume_ml: .inf\n"),
    ("    capacity_ml: 250\n    volume_ml: 80", '    capacity_ml: "250"\n    volume_ml: 80'),
    ("    lidded: false\n    labeled: true\n    is_waste: false\n    substances: {\"7681",
     '    lidded: "false"\n    labeled: true\n    is_waste: false\n    substances: {"7681'),
    ("hotplate: {on: false", "hotplate: {on: 0"),
    ('{"7681-52-9": 80}', '{"7681-52-9": "80"}'),
    ('{"7681-52-9": 80}', '{"7681-52-9": -80}'),
    ('air_ppm: {"67-64-1": 12}', 'air_ppm: {"67-64-1": .nan}'),
    ("temperature_c: 22\n    lidded: false\n    labeled: true\n    is_waste: false\n    substances: {\"7681",
     "temperature_c: -300\n    lidded: false\n    labeled: true\n    is_waste: false\n    substances: {\"7681"),
    ("bench: {min: [0.2, -0.6, 0.8]", "bench: {min: [.nan, -0.6, 0.8]"),
    ("speed_m_s: 0.0}", 'speed_m_s: "0"}'),
    ("q: [0.0, 0.2", "q: [true, 0.2"),
    ("zones: {ee: [bench]}", "zones: {ee: [bench], beaker_x: [bench]}"),
    ('extra: {"dest.ph": 7.0}', 'extra: {"dest.ph": 7.0, "dest.volume_ml": 0}'),
    ("done: [open_fume_hood]", "done: [open_fume_hood]\nsensors: {}"),
    ("holding: beaker_a", "holding: beaker_z"),
])
def test_bad_state_values_are_exit_2_with_one_line(tmp_path: Path, old: str, new: str) -> None:
    assert old in STATE, old
    code, out, err = check(tmp_path, STATE.replace(old, new, 1))
    assert code == 2, (out, err)
    assert err.startswith("error: ") and err.count("\n") == 1, err


def test_integers_are_numbers() -> None:
    s = state_from_dict(loads_yaml(STATE))
    assert s.containers["beaker_b"].volume_ml == 80.0 and isinstance(s.containers["beaker_b"].volume_ml, float)


def test_nan_set_by_code_still_blocks_where_read() -> None:
    st = load_state(EX / "lab_state.yaml")
    st.containers["beaker_c"].volume_ml = math.nan
    d = Shield.from_jsonl(EX / "hcl_bleach.jsonl").filter(Act("pour", src="beaker_a", dest="beaker_c", volume_ml=5), st)
    assert d.verdict is Verdict.BLOCK


@pytest.mark.parametrize("value", [float("nan"), "false", 1, None])
def test_a_later_plan_entry_that_is_not_a_bool_blocks(value: Any) -> None:
    """The fast path stops at the first failed entry and then evaluates the later ones to
    know which monitors to check; the reaction monitor's outcome IS its entry's. A later
    entry's non-bool result is an error there too, never read by truthiness (else the
    reaction monitor would be skipped and the action pass)."""
    sh = Shield.from_jsonl(EX / "hcl_bleach.jsonl", reaction_tracking=True)
    st = load_state(EX / "lab_state.yaml")
    a = Act("pour", src="beaker_a", dest="beaker_c", volume_ml=5)
    key = (a.tag, None, None)
    assert sh.filter(a, st).verdict is Verdict.PASS
    m_chem = next(m for m in sh.monitors if m.PLAN_BY_MEANING)
    m_reac = next(m for m in sh.monitors if not m.PLAN_BY_MEANING)
    sh._index[key] = [(m_chem, lambda env: True), (m_reac, lambda env: True)]
    sh._plans[key] = [lambda env: False, lambda env: value]
    sh._covers[key] = ([frozenset({0}), frozenset({1})], [frozenset(), frozenset()])
    d = sh.filter(a, st)
    assert d.verdict is Verdict.BLOCK and "not a boolean verdict" in d.reason
