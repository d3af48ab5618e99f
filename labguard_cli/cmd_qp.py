"""CLI for qp_filter: `labguard bench qp`, `labguard eval invariance`, `labguard eval qp-model`."""

from __future__ import annotations

from typing import Any

import typer

from ir.tables import Col, render_table
from labguard_cli.apps import bench_app, eval_app
from labguard_cli.common import JSON_OPTION, SEED_MAX, BadInput, emit, guarded


def _scaling(text: str) -> tuple[int, ...]:
    try:
        vals = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise BadInput(f"--scaling wants comma-separated integers, got {text!r}") from None
    if not vals or min(vals) < 1 or max(vals) > 5000:
        raise BadInput("--scaling values must be between 1 and 5000")
    return vals


@bench_app.command("qp")
@guarded
def bench_qp(episodes: int = typer.Option(5, help="adversarial episodes whose states are replayed"),
             steps: int = typer.Option(300, help="1 kHz steps per episode"),
             scaling: str = typer.Option("10,50,100,400", help="clearance-row counts to time"),
             naive: bool = typer.Option(True, "--naive/--no-naive", help="time qpsolvers rebuilt per step"),
             ref_every: int = typer.Option(5, help="check every Nth state against DAQP's optimum"),
             as_json: bool = JSON_OPTION) -> int:
    """Per-step time of the CBF-QP (Pinocchio terms + build + solve) by verdict path, vs OSQP
    at eps 1e-6 with polish, the clamp and (with --naive) qpsolvers' defaults; accuracy
    against DAQP; the machine and its load average."""
    if not 1 <= episodes <= 100 or not 20 <= steps <= 5000 or not 1 <= ref_every <= 10000:
        raise BadInput("--episodes must be 1..100, --steps 20..5000 and --ref-every 1..10000")
    from qp_filter.timing import run_bench  # lazy: pinocchio, mujoco

    out = run_bench(episodes, steps, _scaling(scaling), naive, ref_every)
    emit(out, as_json, _bench_text)
    return 0


@eval_app.command("invariance")
@guarded
def eval_invariance(episodes: int = typer.Option(1000, help="randomised adversarial episodes"),
                    steps: int = typer.Option(300, help="1 kHz steps per episode"),
                    seed: int = typer.Option(0, min=0, max=SEED_MAX), tol: float = typer.Option(1e-3, help="violation threshold"),
                    progress: bool = typer.Option(False, help="print progress every 50 episodes"),
                    sim_payload_kg: float = typer.Option(
                        0.0, help="mass added to the simulated hand that the filter does not know"),
                    as_json: bool = JSON_OPTION) -> int:
    """Forward invariance in MuJoCo: barrier values with the filter on and off. Exit 1 if
    any barrier value drops below -tol with the filter on."""
    if not 1 <= episodes <= 100000 or not 10 <= steps <= 10000 or not tol > 0 or not 0 <= sim_payload_kg <= 5:
        raise BadInput("--episodes 1..100000, --steps 10..10000, --tol > 0, --sim-payload-kg 0..5")
    from qp_filter.invariance import InvarianceEval  # lazy: pinocchio, mujoco

    rep = InvarianceEval(steps=steps, tol=tol, seed=seed, sim_payload_kg=sim_payload_kg).run(
        episodes, progress=progress)
    s = rep.summary()
    s["sim_payload_kg"] = sim_payload_kg
    emit(s, as_json, lambda d: (f"episodes {d['episodes']} x {d['steps_per_episode']} steps: violated with "
                                f"filter on {d['violation_rate_filter_on']:.3%}, off "
                                f"{d['violation_rate_filter_off']:.3%}; brake steps "
                                f"{d['brake_step_fraction_on']:.4%}; {d['wall_s']} s"))
    return 1 if s["violation_rate_filter_on"] > 0 else 0


@eval_app.command("qp-model")
@guarded
def eval_qp_model(samples: int = typer.Option(20), robosuite_env: bool = typer.Option(
                      True, "--robosuite/--bare", help="also check against a robosuite Lift env's model"),
                  as_json: bool = JSON_OPTION) -> int:
    """Pinocchio vs MuJoCo: FK, mass matrix and bias on random states. Exit 1 on mismatch."""
    if not 1 <= samples <= 10000:
        raise BadInput("--samples must be 1..10000")
    import mujoco  # lazy: mujoco

    from qp_filter.model import PandaModel, robosuite_panda_xml  # lazy: pinocchio, mujoco
    from qp_filter.model_check import compare_with_mujoco  # lazy: pinocchio, mujoco

    mj = mujoco.MjModel.from_xml_path(str(robosuite_panda_xml()))
    reports = {"bare_robot_xml": compare_with_mujoco(PandaModel.load(), mj, samples=samples)}
    if robosuite_env:
        from qp_filter.robosuite_wrapper import make_lift_env  # lazy: pinocchio, mujoco

        env = make_lift_env()
        m, d = env.sim.model._model, env.sim.data._data
        pm = PandaModel.for_mujoco(m, "robot0_", mj_data=d)
        reports["robosuite_lift"] = compare_with_mujoco(pm, m, d, "robot0_", samples=samples)
        env.close()
    out: dict[str, Any] = {k: v.to_dict() for k, v in reports.items()}
    out["ok"] = all(r.ok() for r in reports.values())
    emit(out, as_json)
    return 0 if out["ok"] else 1


TIMED = (("cbf_qp_osqp", "CBF-QP, QP every step"), ("nominal", "CBF-QP, nominal u_ref (pass test)"),
         ("tail_forced_osqp", "CBF-QP, active set off (OSQP tail)"), ("osqp_1e-6", "OSQP eps 1e-6 + polish"),
         ("clamp", "paper-style clamp"), ("naive_qpsolvers", "naive qpsolvers (defaults)"))
"""(key in `run_bench`'s result, label) of each timed filter, in table order."""


def _timing_table(d: dict) -> str:
    """One row per timed filter (CPU median too), then its verdict paths and the CBF-QP's parts."""
    def row(name: str, v: dict, cpu: bool = True) -> list[object]:
        return [name, v["n"], v["median_us"], v["p99_us"], v["max_us"],
                v["cpu_median_us"] if cpu and "cpu_median_us" in v else ""]

    rows = []
    for k, label in TIMED:
        if k in d:
            rows.append(row(label, d[k]))
            rows += [row(f"  path {p}", v, cpu=False) for p, v in d[k].get("paths", {}).items()]
    rows += [row(f"  part {k}", v, cpu=False) for k, v in d.get("cbf_qp_parts", {}).items()]
    cols = ["filter / path"] + [Col(c, right=True) for c in ("n", "median us", "p99 us", "max us", "cpu med")]
    return render_table(cols, rows)


def _bench_text(d: dict) -> str:
    m = d.get("machine", {})
    lines = [f"machine: {m.get('cpu', '?')} ({d.get('cpu_count')} CPUs), load average 1 min "
             f"{d['load_avg_1min'][0]} -> {d['load_avg_1min'][1]}",
             f"{d['states']} replayed states, {d['rows']} barrier rows ({', '.join(d['barriers'])})",
             _timing_table(d)]
    if "naive_qpsolvers" in d:
        lines.append(f"naive qpsolvers: max row violation {d['naive_qpsolvers']['max_row_violation']:.3g} N m on "
                     f"{d['naive_qpsolvers']['steps_violating_1e-5']} of {d['naive_qpsolvers']['n']} steps")
    ref = d.get("reference_daqp")
    if ref:
        lines.append(f"accuracy vs DAQP on {ref['checked_states']} states (max |u - u_daqp| and max row "
                     "violation in N m over non-brake answers; brakes where DAQP solved):")
        for k, v in ref.items():
            if isinstance(v, dict):
                lines.append(f"  {k:<14}{v['max_abs_diff_nm']:.3g}  {v['max_row_violation_nm']:.3g}  "
                             f"{v['brakes_on_feasible']}")
    lines.append("scaling: clearance / total rows -> median, p99, max (us); forced OSQP tail (screened) "
                 "median, max; unscreened tail median, max")
    for s in d["scaling"]:
        t, u = s.get("tail_forced_osqp", {}), s.get("tail_full_osqp", {})
        lines.append(f"  {s['clearance_rows']:>5} / {s['total_rows']:>5} -> {s['median_us']}, {s['p99_us']}, "
                     f"{s['max_us']}; tail {t.get('median_us')}, {t.get('max_us')}; "
                     f"unscreened {u.get('median_us', '-')}, {u.get('max_us', '-')}")
    return "\n".join(lines)
