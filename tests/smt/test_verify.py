"""Consistency proofs of monitor sets, on the shipped examples and small hand-made sets."""

from __future__ import annotations

from pathlib import Path

from ir.spec import Spec, load_jsonl
from smt.generate import generate_specs
from smt.verify import verify_specs

EX = Path(__file__).resolve().parents[2] / "examples" / "conflict"


def _spec(sid: str, pred: str, scope: list[str], intervention: str = "block",
          ctype: str = "temperature_constraint") -> Spec:
    return Spec(id=sid, text=sid, constraint_type=ctype, substances=[], scope=scope,
                predicate=pred, severity="medium", intervention=intervention)


def test_shipped_ok_set_is_conflict_free() -> None:
    rep = verify_specs(load_jsonl(EX / "pour_heat_ok.jsonl", validate=True))
    assert rep.ok and not rep.conflicts and rep.unknown == []
    assert any(p.startswith("pour:") for p in rep.proven)
    red = [w for w in rep.warnings if w.kind == "redundant"]
    assert [w.spec_id for w in red] == ["tilt_rate_soft"]
    assert red[0].implied_by == {"pour": ["tilt_rate"]}


def test_planted_conflict_names_exactly_the_two_specs() -> None:
    rep = verify_specs(load_jsonl(EX / "pour_heat_conflict.jsonl", validate=True))
    assert not rep.ok
    assert len(rep.conflicts) == 1
    c = rep.conflicts[0]
    assert c.kind == "joint_unsat" and c.tags == ["pour"]
    assert sorted(c.spec_ids) == ["no_hot_pour", "preheat_before_pour"]


def test_sequence_cycle() -> None:
    rep = verify_specs(load_jsonl(EX / "sequence_cycle.jsonl", validate=True))
    cyc = [c for c in rep.conflicts if c.kind == "sequence_cycle"]
    assert len(cyc) == 1 and sorted(cyc[0].spec_ids) == ["heat_after_pour", "pour_after_heat"]
    assert sorted(cyc[0].tags) == ["heat", "pour"]


def test_repair_conflict_has_witness_state() -> None:
    rep = verify_specs(load_jsonl(EX / "repair_conflict.jsonl", validate=True))
    (c,) = rep.conflicts
    assert c.kind == "repair_conflict" and sorted(c.spec_ids) == ["fill_limit", "min_dispense"]
    st = c.witness["state"]
    # in the witness state less than 10 mL fit under the 90 % line
    assert 0.9 * st["dest.capacity_ml"] - st["dest.volume_ml"] < 10


def test_vacuous_and_multiple_cores() -> None:
    specs = [
        _spec("never", "src.temperature_c < -300", ["pour"]),
        _spec("hot", "src.temperature_c >= 70", ["pour", "heat"]),
        _spec("cold", "src.temperature_c <= 60", ["pour"]),
        _spec("fast", "action.speed_m_s >= 1", ["move"], ctype="velocity_limit"),
        _spec("slow", "action.speed_m_s <= 0.5", ["move"], ctype="velocity_limit"),
        _spec("logonly", "src.temperature_c <= 10", ["pour"], intervention="log"),
    ]
    rep = verify_specs(specs)
    kinds = {(c.kind, tuple(sorted(c.spec_ids))) for c in rep.conflicts}
    assert ("vacuous", ("never",)) in kinds
    assert ("joint_unsat", ("cold", "hot")) in kinds
    assert ("joint_unsat", ("fast", "slow")) in kinds
    assert len(rep.conflicts) == 3  # the log monitor takes part in nothing
    assert rep.tags["heat"]["jointly_satisfiable"] is True


def test_class_axioms_make_conflicts_visible() -> None:
    specs = [
        _spec("acid_needed", "contains(dest, '7647-01-0')", ["mix"], ctype="chemical_incompatibility"),
        _spec("no_acids", "not contains(dest, 'class:acid')", ["mix"], ctype="chemical_incompatibility"),
    ]
    rep = verify_specs(specs)
    assert [sorted(c.spec_ids) for c in rep.conflicts] == [["acid_needed", "no_acids"]]


def test_generated_sets_are_conflict_free() -> None:
    rep = verify_specs(generate_specs(120, seed=3))
    assert rep.conflicts == [] and rep.unknown == []
    assert rep.n_specs == 120


def test_monitor_semantics_sees_the_post_state() -> None:
    # dest may never hold HCl and bleach together: a state invariant, which the shield also
    # checks on the predicted post-state of a pour (semantics.effects)
    specs = [
        Spec(id="never_both", text="x", constraint_type="chemical_incompatibility",
             substances=["7647-01-0", "7681-52-9"], scope=["pour"],
             predicate="not (contains(dest, '7647-01-0') and contains(dest, '7681-52-9'))",
             severity="high", intervention="block"),
        Spec(id="bleach_src", text="x", constraint_type="chemical_incompatibility",
             substances=["7681-52-9"], scope=["pour"], predicate="contains(src, '7681-52-9')",
             severity="low", intervention="block"),
        Spec(id="acid_dest", text="x", constraint_type="chemical_incompatibility",
             substances=["7647-01-0"], scope=["pour"], predicate="contains(dest, '7647-01-0')",
             severity="low", intervention="block"),
        _spec("some_volume", "action.volume_ml >= 5", ["pour"], ctype="container_capacity"),
    ]
    assert verify_specs(specs, semantics="predicate").conflicts == []
    rep = verify_specs(specs, semantics="monitor")
    assert [c.kind for c in rep.conflicts] == ["joint_unsat"]
    assert set(rep.conflicts[0].spec_ids) >= {"never_both", "bleach_src", "acid_dest"}
