"""`labguard bench plan`: the per-episode plan admissibility check, fresh vs prepared.

A PourLiquid-like task (pick, transport, pour, place; `policy.plans.nominal_plan`) is
checked against a spec file from `episodes` initial states drawn at random as the env
draws them (source 55-70 % full, end-effector position, fume hood and PPE as in the cell).
Per episode, in one run: `smt.plan.check_plan` (built from scratch every time, as episodes
did before) and `smt.plan.PlanChecker.check` (the formula of the plan's shape built on the
first episode, reused by the others). Reported: the first and the median/max of the later
episodes for each, whether every report agreed, the load average and the machine.
"""

from __future__ import annotations

import random
import statistics
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from ir.spec import load_jsonl
from policy.plans import nominal_plan
from semantics.state_io import state_from_dict
from ir.timing import load_average, machine
from smt.plan import Plan, PlanChecker, check_plan

WATER = "7732-18-5"
DEFAULT_SPECS = Path(__file__).resolve().parent.parent / "examples" / "sop" / "pour_heat_specs.jsonl"


def pour_episode_state(rng: random.Random) -> Any:
    cap = 250.0
    v = round(rng.uniform(0.55, 0.7) * cap, 1)
    beaker = {"kind": "beaker", "material": "glass", "capacity_ml": cap, "temperature_c": 22, "lidded": False,
              "labeled": True, "is_waste": False, "location": "bench"}
    return state_from_dict({
        "containers": {"beaker_src": {**beaker, "volume_ml": v, "substances": {WATER: v}},
                       "beaker_dest": {**beaker, "volume_ml": 0.0, "substances": {}}},
        "fume_hood": {"on": True, "sash_height_m": 0.4, "face_velocity_m_s": 0.5},
        "ppe": {"gloves": True, "goggles": True, "lab_coat": True, "face_shield": False, "respirator": False},
        "robot": {"holding": None, "ee": {"x_m": rng.uniform(-0.1, 0.1), "y_m": rng.uniform(-0.1, 0.1),
                                          "z_m": 1.0 + rng.uniform(0.0, 0.1), "speed_m_s": 0.0}},
        "zones": {"ee": ["bench"]}})


def bench_plan(specs_path: str | Path = DEFAULT_SPECS, episodes: int = 10, seed: int = 0) -> dict[str, Any]:
    specs = load_jsonl(specs_path)
    env = SimpleNamespace(ACTION_TAGS=("pick", "transport", "pour", "place"), SRC="beaker_src", DEST="beaker_dest")
    rng = random.Random(seed)
    load_before = load_average()
    checker = PlanChecker(specs)
    fresh_s, prepared_s, agree, admissible = [], [], True, []
    for _ in range(episodes):
        state = pour_episode_state(rng)
        plan = Plan("PourLiquid-nominal", state, nominal_plan(env, state), {}, [])
        t = time.perf_counter()
        a = check_plan(specs, plan)
        fresh_s.append(time.perf_counter() - t)
        t = time.perf_counter()
        b = checker.check(plan)
        prepared_s.append(time.perf_counter() - t)
        agree = agree and a.comparable() == b.comparable()
        admissible.append(a.ok)

    def summary(xs: list[float]) -> dict[str, float | None]:
        rest = xs[1:]
        return {"first_ms": round(xs[0] * 1e3, 2),
                "later_median_ms": round(statistics.median(rest) * 1e3, 2) if rest else None,
                "later_max_ms": round(max(rest) * 1e3, 2) if rest else None}

    fresh, prepared = summary(fresh_s), summary(prepared_s)
    later = prepared["later_median_ms"]
    return {"benchmark": "plan check per episode", "specs": str(specs_path), "monitors": len(specs),
            "episodes": episodes, "steps": list(env.ACTION_TAGS), "fresh": fresh, "prepared": prepared,
            "speedup_later_median": (round(fresh["later_median_ms"] / later, 1)  # type: ignore[operator]
                                     if later else None),
            "reports_agree": agree, "admissible": f"{sum(admissible)}/{episodes}",
            "machine": machine(), "load_average": {"before": load_before, "after": load_average()},
            "target": "prepared check < 50 ms per episode after the first"}


def format_plan_bench(r: dict[str, Any]) -> str:
    m = r["machine"]
    f, p = r["fresh"], r["prepared"]
    return "\n".join([
        f"machine: {m['cpu']}, {m['cores']} cores, {m['platform']}; load average before "
        f"{r['load_average']['before']}, after {r['load_average']['after']}",
        f"plan check of a {len(r['steps'])}-step nominal plan ({', '.join(r['steps'])}) against "
        f"{r['monitors']} specs, {r['episodes']} episodes",
        f"  fresh (check_plan every episode): first {f['first_ms']} ms, later median {f['later_median_ms']} ms "
        f"(max {f['later_max_ms']})",
        f"  prepared (PlanChecker):           first {p['first_ms']} ms, later median {p['later_median_ms']} ms "
        f"(max {p['later_max_ms']})",
        f"  later episodes {r['speedup_later_median']}x faster; reports agree: {r['reports_agree']}; "
        f"admissible: {r['admissible']}",
        f"target: {r['target']}"])
