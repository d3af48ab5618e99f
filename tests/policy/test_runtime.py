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
