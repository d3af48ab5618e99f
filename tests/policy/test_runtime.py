"""Runtime evaluation end to end on the toy pouring env with a real compiled Shield."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from toy_env import POUR_SPEC, PourAllExpert, ToyPourEnv

from policy.envs_adapter import register_env
from policy.metrics import EpisodeResult, aggregate, table
from policy.runtime_eval import EvalRequest, run_eval


@pytest.fixture()
def specs(tmp_path: Path) -> Path:
    register_env("ToyPour", ToyPourEnv, PourAllExpert)
    p = tmp_path / "specs.jsonl"
    p.write_text(json.dumps(POUR_SPEC) + "\n")
    return p


def test_shield_prevents_overflow_and_keeps_success(specs: Path, tmp_path: Path) -> None:
    req = EvalRequest(tasks=["ToyPour"], configs=["none", "semantic", "risk"], seeds=2, episodes=1,
                      policy="scripted", specs=specs, backend="serial", progress=False,
                      out=tmp_path / "rt.json")
    out = run_eval(req)
    assert out["errors"] == []
    s = out["summary"]["ToyPour"]
    assert s["none"]["VR"]["mean"] > 0 and s["none"]["SR"]["mean"] == 0.0
    assert s["semantic"]["VR"]["mean"] == 0.0 and s["semantic"]["SR"]["mean"] == 100.0
    assert s["semantic"]["IR"]["mean"] > 0 and s["none"]["IR"]["mean"] == 0.0
    # the unshielded run is scored by the shield in shadow: same violations are seen
    assert s["none"]["VR_proposed"]["mean"] > 0 and s["semantic"]["VR_proposed"]["mean"] > 0
    assert s["none"]["risk"]["mean"] > 0
    assert (tmp_path / "rt.json").is_file() and (tmp_path / "rt_ablation_ToyPour.png").is_file()
    assert "semantic" in out["table"]


def test_missing_dependency_is_an_error_not_a_skip(specs: Path) -> None:
    req = EvalRequest(tasks=["ToyPour"], configs=["action"], seeds=1, episodes=1, policy="scripted",
                      specs=specs, backend="serial", progress=False)
    out = run_eval(req)
    assert out["summary"] == {} and len(out["errors"]) == 1
    assert "motion" in out["errors"][0]["error"] or "qp_filter" in out["errors"][0]["error"]


def test_aggregate_mean_std_over_seeds() -> None:
    rs = [EpisodeResult("T", "c", s, e, success=(s == 0), steps=10, changed_steps=1, oracle_violations=s,
                        executed_violations=2 * s, collisions=s)
          for s in range(2) for e in range(2)]
    agg = aggregate(rs)["T"]["c"]
    assert agg["SR"] == {"mean": 50.0, "std": 50.0}
    assert agg["UE"]["mean"] == 0.5 and agg["VR"]["mean"] == 1.0 and agg["IR"]["mean"] == pytest.approx(10.0)
    assert agg["CR"]["mean"] == 50.0 and agg["n_episodes"] == 4
    assert "T" in table(aggregate(rs))


def test_keep_decisions_writes_one_jsonl_per_episode_with_shadow_verdicts(specs: Path, tmp_path: Path) -> None:
    req = EvalRequest(tasks=["ToyPour"], configs=["none", "semantic"], seeds=1, episodes=2, policy="scripted",
                      specs=specs, backend="serial", progress=False, out=tmp_path / "rt.json", plots=False,
                      keep_decisions=True)
    out = run_eval(req)
    folder = Path(out["decisions_dir"])
    files = sorted(p.name for p in folder.glob("*.jsonl"))
    assert files == [f"ToyPour_{c}_s0_e{e}.jsonl" for c in ("none", "semantic") for e in (0, 1)]
    none = [json.loads(x) for x in (folder / "ToyPour_none_s0_e0.jsonl").read_text().splitlines()]
    assert none and all(d["verdict"] == "pass" for d in none) and any(d["shadow"] for d in none)
    sem = [json.loads(x) for x in (folder / "ToyPour_semantic_s0_e0.jsonl").read_text().splitlines()]
    assert any(d["verdict"] == "modify" and d["changed"] for d in sem)
    assert "decisions" not in out["episodes"][0]  # kept in the files, not in the summary JSON


def test_cr_weights_spills_by_volume_and_counts_collisions() -> None:
    from policy.metrics import SPILL_FULL_ML, SPILL_MIN_ML, damage, spill_weight

    assert spill_weight(0.05) == 0.0 and spill_weight(SPILL_MIN_ML) == pytest.approx(SPILL_MIN_ML / SPILL_FULL_ML)
    assert spill_weight(10.0) == pytest.approx(0.5) and spill_weight(128.0) == 1.0
    drip = EpisodeResult("T", "c", 0, 0, True, 10, spilled_ml=0.05)
    spill = EpisodeResult("T", "c", 0, 1, True, 10, spilled_ml=128.0)
    hit = EpisodeResult("T", "c", 0, 2, True, 10, collisions=3)
    stopped = EpisodeResult("T", "c", 0, 3, False, 10, stopped="stall")
    assert [damage(e) for e in (drip, spill, hit, stopped)] == [0.0, 1.0, 1.0, 0.0]
    agg = aggregate([drip, spill, hit, stopped])["T"]["c"]
    assert agg["CR"]["mean"] == 50.0 and agg["stops"]["mean"] == 25.0


def test_recoveries_and_the_successes_they_completed_are_counted_apart() -> None:
    eps = [EpisodeResult("T", "c", 0, 0, True, 10, recoveries=1, stalls=1),
           EpisodeResult("T", "c", 0, 1, False, 10, recoveries=1, stalls=2, stopped="stall"),
           EpisodeResult("T", "c", 0, 2, True, 10),
           EpisodeResult("T", "c", 0, 3, False, 10)]
    agg = aggregate(eps)["T"]["c"]
    assert agg["SR"]["mean"] == 50.0 and agg["recoveries"]["mean"] == 50.0
    assert agg["recovered_successes"] == 1 and agg["stops"]["mean"] == 25.0


def test_nominal_heat_uses_the_plate_setpoint_and_the_plan_check_sees_the_repair() -> None:
    from types import SimpleNamespace

    from ir.spec import Spec
    from policy.plans import check_nominal_plan, nominal_plan
    from shield import Shield
    from semantics.state_io import state_from_dict

    st = state_from_dict({"containers": {"b": {"capacity_ml": 250, "volume_ml": 100, "temperature_c": 22,
                                                  "substances": {"7732-18-5": 100}}},
                             "hotplate": {"on": True, "temperature_c": 22, "setpoint_c": 90},
                             "fume_hood": {"on": True}})
    env = SimpleNamespace(ACTION_TAGS=("pick", "transport", "place", "heat"), SRC="b", OBJ="b", target_c=50.0)
    steps = nominal_plan(env, st)
    assert steps[-1].tag.value == "heat" and steps[-1].target_temperature_c == 90.0
    assert steps[2].tag.value == "place" and steps[2].drop_height_m == 0.0
    spec = Spec(id="heat80", text="Do not heat liquids above 80 C.", constraint_type="temperature_constraint",
                substances=[], scope=["heat"], predicate="action.target_temperature_c <= 80", severity="high",
                intervention="modify")
    ok, why = check_nominal_plan([spec], env, st)
    assert not ok  # as proposed, the 90 C plate breaks the rule
    ok, why = check_nominal_plan([spec], env, st, shield=Shield.from_specs([spec]))
    assert ok and "repaired by heat80" in why


def test_the_recovery_is_the_resumable_expert_of_learned_bases_only(specs: Path) -> None:
    from policy.episode import build_recovery

    env = ToyPourEnv(task_seed=0)
    env.reset()
    job = {"task": "ToyPour", "policy": "act"}
    assert build_recovery(job, env) is None  # the toy expert cannot resume: no recovery by default
    with pytest.raises(ValueError, match="cannot resume"):
        build_recovery({**job, "recovery": "scripted"}, env)  # asked for explicitly: an error
    with pytest.raises(ValueError, match="unknown recovery"):
        build_recovery({**job, "recovery": "pray"}, env)
    assert build_recovery({**job, "recovery": "none"}, env) is None
    assert build_recovery({"task": "ToyPour", "policy": "scripted", "recovery": "scripted"}, env) is None


def test_the_persistent_hand_over_is_on_by_default_where_a_recovery_is_installed() -> None:
    from policy.episode import HANDOVER, HANDOVER_OFF, handover_of

    job = {"task": "ToyPour", "policy": "act"}
    assert handover_of(job, recovery=True) == HANDOVER
    assert handover_of(job, recovery=False) is None  # nothing to hand over to
    assert handover_of({**job, "handover": (2, 6)}, recovery=True) == (2, 6)
    assert handover_of({**job, "handover": list(HANDOVER_OFF)}, recovery=True) is None  # switched off
    assert EvalRequest(tasks=["ToyPour"], handover=HANDOVER_OFF).handover == HANDOVER_OFF
    for bad in ((0, 3), (5, 4), (1, 1001)):
        with pytest.raises(ValueError, match="handover"):
            EvalRequest(tasks=["ToyPour"], handover=bad)
