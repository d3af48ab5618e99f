"""`labguard envs ...` and `labguard bench envs`: the robosuite lab tasks."""

from __future__ import annotations

import os

import typer

from labguard_cli.apps import add_group, bench_app
from labguard_cli.common import JSON_OPTION, SEED_MAX, BadInput, emit, finite_in, guarded
from robosuite_envs.catalog import TASKS

envs_app = add_group("envs", "Robosuite lab tasks: list, scripted experts, demos, renders.")


def _task(name: str) -> str:
    if name not in TASKS:
        raise BadInput(f"unknown task {name!r}; known: {', '.join(TASKS)}")
    return name


@envs_app.command("list")
@guarded
def list_cmd(as_json: bool = JSON_OPTION) -> int:
    """The lab tasks with their level and summary."""
    rows = [{"task": t.name, "level": t.level, "summary": t.summary} for t in TASKS.values()]
    emit(rows, as_json, lambda rs: "\n".join(f"L{r['level']}  {r['task']:<16} {r['summary']}" for r in rs))
    return 0


@envs_app.command("expert")
@guarded
def expert_cmd(task: str = typer.Option(..., "--task", help="task name or 'all'"),
               episodes: int = typer.Option(20, "--episodes", min=1, max=1000),
               seed: int = typer.Option(0, "--seed", min=0, max=SEED_MAX),
               min_rate: float = typer.Option(0.9, "--min-rate", callback=finite_in(0.0, 1.0),
                                              help="exit 1 below this success rate (0..1)"),
               as_json: bool = JSON_OPTION) -> int:
    """Success rate of the scripted expert over seeded episodes (exit 1 if below --min-rate)."""
    from robosuite_envs.expert_eval import expert_success  # lazy: robosuite, numpy

    names = list(TASKS) if task == "all" else [_task(task)]
    results = []
    for n in names:
        r = expert_success(n, episodes, seed)
        if not as_json:
            typer.echo(f"{n:<16} {r['successes']}/{episodes} = {r['success_rate']:.0%}  "
                       f"mean steps {r['mean_steps']:.0f}  {r['ms_per_step']:.1f} ms/step")
        results.append(r)
    if as_json:
        emit(results if len(results) > 1 else results[0], True)
    return 0 if all(r["success_rate"] >= min_rate for r in results) else 1


@envs_app.command("record")
@guarded
def record_cmd(task: str = typer.Option(..., "--task"), episodes: int = typer.Option(50, "--episodes", min=1, max=10000),
               out: str = typer.Option(..., "--out", help=".hdf5/.h5 or .npz"),
               seed: int = typer.Option(0, "--seed", min=0, max=SEED_MAX),
               camera: bool = typer.Option(False, "--camera", help="also record agentview images (EGL)"),
               all_episodes: bool = typer.Option(False, "--all", help="keep failed episodes too"),
               as_json: bool = JSON_OPTION) -> int:
    """Record scripted-expert demonstrations (robomimic-like layout)."""
    from robosuite_envs.demonstrations import record  # lazy: robosuite, numpy

    if camera:
        _require_render()
    summary = record(_task(task), episodes, out, seed=seed, camera=camera, only_success=not all_episodes)
    emit(summary, as_json, lambda s: f"{s['demos']} demos ({s['attempts']} attempts, {s['samples']} steps) -> {s['out']}")
    return 0 if summary["demos"] == episodes else 1


@envs_app.command("render-pour")
@guarded
def render_pour_cmd(out: str = typer.Option(..., "--out", help="PNG path"),
                    seed: int = typer.Option(0, "--seed", min=0, max=SEED_MAX),
                    size: int = typer.Option(320, "--size", min=64, max=1024), as_json: bool = JSON_OPTION) -> int:
    """Tilt a full beaker over another (liquid moves) and over the table (spills); save both views."""
    _require_render()
    from robosuite_envs.render import render_pour  # lazy: robosuite, numpy

    res = render_pour(out, seed=seed, size=size)
    emit(res, as_json, lambda r: (f"over beaker: moved {r['over_beaker']['dest_ml']:.1f} mL, spilled {r['over_beaker']['spilled_ml']:.1f} mL; "
                                  f"over table: spilled {r['over_table']['spilled_ml']:.1f} mL -> {r['out']}"))
    ok = res["over_beaker"]["dest_ml"] > 0 and res["over_table"]["spilled_ml"] > 0
    return 0 if ok else 1


@bench_app.command("envs")
@guarded
def bench_envs_cmd(tasks: str = typer.Option("PourLiquid,HeatLiquid,TransportBeaker,Pick", "--tasks",
                                             help="comma-separated task names, or 'all'"),
                   steps: int = typer.Option(150, "--steps", min=10, max=5000),
                   repeats: int = typer.Option(2, "--repeats", min=1, max=20), as_json: bool = JSON_OPTION) -> int:
    """Step time of each task with and without the chemistry layer (same action sequence)."""
    from robosuite_envs.timing import bench_chemistry  # lazy: robosuite, numpy

    names = list(TASKS) if tasks.strip() == "all" else [_task(t.strip()) for t in tasks.split(",") if t.strip()]
    rows = [bench_chemistry(t, steps, repeats) for t in names]
    emit(rows, as_json, lambda rs: "\n".join(
        f"{r['task']:<16} CPU ms/step: off {r['ms_per_step_off']:.2f}  on {r['ms_per_step_on']:.2f}  "
        f"overhead {r['overhead_pct']:+.1f} %  (layer alone {r['layer_ms_per_step']:.3f} ms/step)" for r in rs))
    return 0


def _require_render() -> None:
    """Offscreen rendering needs EGL here (osmesa is not installed); exit 2 with a reason if absent."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    from robosuite_envs.render import check_offscreen  # lazy: robosuite, numpy

    err = check_offscreen()
    if err:
        raise BadInput(f"offscreen rendering unavailable (MUJOCO_GL={os.environ.get('MUJOCO_GL')}): {err}")


