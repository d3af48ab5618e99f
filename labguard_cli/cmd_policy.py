"""Policy commands: `labguard train act`, `labguard eval runtime`, `labguard demo`."""

from __future__ import annotations

import inspect
import json
import typing
from pathlib import Path
from collections.abc import Callable
from typing import Any, Optional

import typer

from ir.outfile import OutputError
from labguard_cli.apps import app, eval_app, train_app
from labguard_cli.common import (
    JSON_OPTION,
    SEED_MAX,
    BadInput,
    check_out,
    comma_list,
    emit,
    finite_in,
    guarded,
    write_out,
)
from labguard_cli.inputs import rejected_or_fail


# the options `train act` and `train bc` share: (parameter, its type, the option); `record`,
# `dart` and `dart_*` fill TrainRequest's record_episodes, dart_sigma and dart_*_(p|sigma)
_SHARED: tuple[tuple[str, Any, Any], ...] = (
    ("task", str, typer.Option(..., "--task", help="lab task, e.g. PourLiquid")),
    ("demos", Optional[Path], typer.Option(None, "--demos", help="demonstrations (.hdf5 robomimic-style or .npz)")),
    ("record", int, typer.Option(50, "--record", help="scripted demos to record when none exist")),
    ("dart", float, typer.Option(0.0, "--dart", help="DART noise std on the executed motion while recording")),
    ("dart_burst", float, typer.Option(0.0, "--dart-burst", help="structured DART: per-step chance of a burst (a held offset, 4-10 steps)")),
    ("dart_pos", float, typer.Option(0.0, "--dart-pos", help="structured DART: burst offset std on the position commands")),
    ("dart_rot", float, typer.Option(0.0, "--dart-rot", help="structured DART: burst offset std on the rotation commands")),
    ("steps", int, typer.Option(2000, "--steps", help="gradient steps (overridden by --epochs)")),
    ("epochs", Optional[float], typer.Option(None, "--epochs", help="passes over the training windows")),
    ("gripper", str, typer.Option("binary", "--gripper", help="binary (latched, hysteresis) or regress")),
    ("hysteresis", float, typer.Option(0.5, "--hysteresis", help="gripper latch threshold")),
    ("seed", int, typer.Option(0, "--seed", min=0, max=SEED_MAX)),
    ("force", bool, typer.Option(False, "--force", help="allow overwriting a committed checkpoint")),
    ("device", str, typer.Option("cpu", "--device", help="cpu or cuda[:i]")),
    ("synthetic", bool, typer.Option(False, "--synthetic", help="train on toy reaching demos (no envs)")),
)
_REQUEST_FIELD = {"record": "record_episodes", "dart": "dart_sigma", "dart_burst": "dart_burst_p",
                  "dart_pos": "dart_pos_sigma", "dart_rot": "dart_rot_sigma"}


def _train_options(fn: Callable[..., int]) -> Callable[..., int]:
    """`fn(own options..., **shared)` with the `_SHARED` options (and --json) in its signature,
    which typer reads: the shared ones first, --json last."""
    sig = inspect.signature(fn)
    own = [p.replace(kind=inspect.Parameter.KEYWORD_ONLY) for p in sig.parameters.values()
           if p.kind is not inspect.Parameter.VAR_KEYWORD]
    shared = [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=opt, annotation=kind)
              for name, kind, opt in _SHARED]
    as_json = inspect.Parameter("as_json", inspect.Parameter.KEYWORD_ONLY, default=JSON_OPTION, annotation=bool)
    fn.__signature__ = sig.replace(parameters=[*shared, *own, as_json])  # type: ignore[attr-defined]  # read by typer
    fn.__annotations__ = {**{name: kind for name, kind, _ in _SHARED}, **typing.get_type_hints(fn), "as_json": bool}
    return fn


def _train_human(r: dict[str, Any]) -> str:
    val = f", held-out L1 {r['final_val_l1']:.4f}" if r.get("final_val_l1") is not None else ""
    return (f"trained {r.get('algo', 'act').upper()} for {r['task']} ({r.get('obs')} obs, {r['state_dim']} dims): "
            f"{r['episodes']} demos (+{r.get('val_episodes', 0)} held out), {r['windows']} windows, "
            f"{r['steps']} steps = {r['epochs']} epochs in {r['train_time_s']} s, final L1 {r['final_l1']:.4f}{val}, "
            f"{r['params']} params, checkpoint {r['checkpoint']} ({r['checkpoint_bytes'] / 1e6:.2f} MB), "
            f"history {r.get('history')}")


def _request(model: Any, **fields: Any) -> Any:
    """A pydantic request model built from the options; its first validation error is bad input."""
    from pydantic import ValidationError  # lazy: pydantic (CLI start-up)

    try:
        return model(**fields)
    except ValidationError as e:
        err = e.errors()[0]
        raise BadInput(f"{'.'.join(map(str, err['loc']))}: {err['msg']}") from None


def _train(algo: str, **kw: Any) -> int:
    from policy.training import TrainRequest, run_training  # lazy: torch (policy stack)

    as_json = kw.pop("as_json")
    kw = {_REQUEST_FIELD.get(k, k): v for k, v in kw.items()}
    req = _request(TrainRequest, algo=algo, progress=not as_json, **kw)
    try:
        res = run_training(req)
    except ValueError as e:
        raise BadInput(str(e)) from None
    emit(res, as_json, _train_human)
    return 0


@train_app.command("act")
@guarded
@_train_options
def train_act_cmd(
    obs: str = typer.Option("object", "--obs", help="observation: object (object-centric), motion (+ history), focus (+ the liquid-holding container) or keys (all low-dim keys)"),
    batch: int = typer.Option(64, "--batch"),
    chunk: int = typer.Option(20, "--chunk", help="action chunk size K"),
    hidden: int = typer.Option(128, "--hidden"),
    ff: int = typer.Option(256, "--ff", help="transformer feed-forward width"),
    kl: float = typer.Option(10.0, "--kl", callback=finite_in(0.0, 1e4), help="KL weight beta"),
    lr: float = typer.Option(1e-4, "--lr", callback=finite_in(1e-9, 1.0)),
    ensemble_k: float = typer.Option(0.01, "--ensemble-k", help="temporal-ensemble weight k (exp(-k i))"),
    out: Optional[Path] = typer.Option(None, "--out", help="checkpoint FILE.pt or DIR (default runs/checkpoints/act_<task>.pt)"),
    threads: int = typer.Option(1, "--threads", help="torch CPU threads (the machine is shared)"),
    init: Optional[Path] = typer.Option(None, "--init", help="warm-start from this ACT checkpoint (its weights, normaliser and obs; sizes must match)"),
    **shared: Any,
) -> int:
    """Train an ACT policy on a task's scripted demonstrations (recorded if missing)."""
    return _train("act", obs=obs, batch_size=batch, chunk_size=chunk, hidden_dim=hidden, ff_dim=ff, kl_weight=kl,
                  lr=lr, ensemble_k=ensemble_k, out=out, threads=threads, init=init, **shared)


@train_app.command("bc")
@guarded
@_train_options
def train_bc_cmd(
    obs: str = typer.Option("object", "--obs", help="observation: object or keys"),
    batch: int = typer.Option(100, "--batch"),
    hidden: str = typer.Option("256,256", "--hidden", help="MLP hidden sizes, comma-separated"),
    lr: float = typer.Option(1e-3, "--lr", callback=finite_in(1e-9, 1.0)),
    out: Optional[Path] = typer.Option(None, "--out", help="checkpoint FILE.pt or DIR (default runs/checkpoints/bc_<task>.pt)"),
    threads: int = typer.Option(1, "--threads", help="torch CPU threads"),
    **shared: Any,
) -> int:
    """Train the BC-MLP baseline (robomimic-style) on the same demonstrations as ACT."""
    try:
        sizes = tuple(int(h) for h in hidden.split(",") if h.strip())
    except ValueError:
        raise BadInput(f"--hidden {hidden!r}: expected comma-separated integers") from None
    return _train("bc", obs=obs, batch_size=batch, bc_hidden=sizes, lr=lr, out=out, threads=threads, **shared)


@eval_app.command("policy")
@guarded
def eval_policy_cmd(
    task: str = typer.Option(..., "--task", help="lab task"),
    checkpoint: list[Path] = typer.Option(..., "--checkpoint", help="ACT or BC-MLP checkpoint (repeatable)"),
    seeds: int = typer.Option(3, "--seeds", help="evaluation seeds 0..N-1 (episode seed 1000 s + e)"),
    episodes: int = typer.Option(5, "--episodes", help="episodes per seed"),
    ensemble_k: Optional[float] = typer.Option(None, "--ensemble-k", help="override ACT's ensembling weight"),
    hysteresis: Optional[float] = typer.Option(None, "--hysteresis", help="override the gripper latch threshold"),
    max_steps: Optional[int] = typer.Option(None, "--max-steps"),
    out: Optional[Path] = typer.Option(None, "--out", help="write the full results JSON here"),
    force: bool = typer.Option(False, "--force", help="overwrite an existing --out (never through a symlink)"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Unshielded success rate of learned checkpoints (same evaluation seeds for each)."""
    from policy.learn_eval import evaluate, table  # lazy: torch, robosuite (policy stack)

    if not 1 <= seeds <= 100 or not 1 <= episodes <= 1000:
        raise BadInput("--seeds must lie in [1, 100] and --episodes in [1, 1000]")
    if ensemble_k is not None and not 0 <= ensemble_k <= 10:
        raise BadInput("--ensemble-k must lie in [0, 10]")
    if hysteresis is not None and not 0 <= hysteresis < 1:
        raise BadInput("--hysteresis must lie in [0, 1)")
    check_out(out, force)  # before the episodes run
    res = evaluate(task, [str(c) for c in checkpoint], list(range(seeds)), episodes, ensemble_k, max_steps,
                   progress=not as_json, hysteresis=hysteresis)
    if out is not None:
        write_out(out, json.dumps(res, indent=1), force)
    emit(res, as_json, table)
    return 0


@eval_app.command("runtime")
@guarded
def eval_runtime_cmd(
    tasks: str = typer.Option("PourLiquid", "--tasks", help="comma-separated lab tasks"),
    config: list[str] = typer.Option(["none", "full"], "--config",
                                     help="shield configuration(s): none, planning, semantic, action, risk, full "
                                          "(repeat or comma-separate)"),
    seeds: int = typer.Option(3, "--seeds"),
    episodes: int = typer.Option(10, "--episodes", help="episodes per seed"),
    policy: str = typer.Option("act", "--policy", help="act | scripted | perturbed"),
    base: str = typer.Option("act", "--base", help="the policy 'perturbed' perturbs: act | scripted"),
    gain: float = typer.Option(1.6, "--gain", callback=finite_in(0.0, 10.0), help="perturbed: action gain"),
    noise: float = typer.Option(0.15, "--noise", callback=finite_in(0.0, 5.0), help="perturbed: action noise std"),
    checkpoints: Optional[Path] = typer.Option(None, "--checkpoints", help="folder with act_<task>.pt"),
    specs: Optional[Path] = typer.Option(None, "--specs", help="compiled rule set (.jsonl)"),
    max_steps: Optional[int] = typer.Option(None, "--max-steps"),
    backend: str = typer.Option("process", "--backend", help="serial | process | ray"),
    workers: Optional[int] = typer.Option(None, "--workers"),
    ray_address: Optional[str] = typer.Option(
        None, "--ray-address",
        help="backend ray: the cluster to run on. TRUST BOUNDARY: the driver unpickles every "
             "result the cluster returns, so this must be a cluster you trust as you trust this "
             "machine (docs/policy.md)"),
    allow_rejected: bool = typer.Option(
        False, "--allow-rejected",
        help="run even when some specs do not compile (they are NOT enforced); default: exit 2"),
    out: Optional[Path] = typer.Option(None, "--out", help="write JSON (+ PNG plots next to it)"),
    force: bool = typer.Option(False, "--force", help="overwrite an existing --out (never through a symlink)"),
    keep_decisions: bool = typer.Option(False, "--keep-decisions",
                                        help="write every decision, one JSONL per episode, to OUT_decisions/ "
                                             "(needs --out)"),
    preset: Optional[str] = typer.Option(None, "--preset", help="'results': regenerate results/"),
    recovery: Optional[str] = typer.Option(None, "--recovery",
                                           help="after a stall: scripted (the task's expert resumed from the live "
                                                "state, shielded; the default where it can resume) | none (stop)"),
    stall_k: Optional[int] = typer.Option(None, "--stall-k", help="identical held refusals in a row that make a stall"),
    progress_limit: Optional[int] = typer.Option(None, "--progress-limit",
                                                 help="steps in a row one repair may run before it is a stall"),
    handover: Optional[str] = typer.Option(None, "--handover",
                                           help="M,W: M of the base's last W proposals changed hands over to the "
                                                "recovery too (default 4,10 where a recovery is installed; 0,0: off)"),
    as_json: bool = JSON_OPTION,
) -> int:
    """SR, VR (executed / proposed violations), UE (oracle events), IR, CR, stops, recoveries, risk, EL, TCT."""
    if preset is not None:
        return _run_preset(preset, backend, workers, as_json)
    if keep_decisions and out is None:
        raise BadInput("--keep-decisions writes next to --out: give --out")
    from policy.runtime_eval import EvalRequest  # lazy: torch, robosuite (policy stack)

    kw: dict[str, Any] = {} if specs is None else {"specs": specs}
    req = _request(EvalRequest, tasks=comma_list(tasks), configs=comma_list(*config), seeds=seeds,
                   episodes=episodes, policy=policy, base=base, gain=gain, noise=noise,
                   checkpoint_dir=checkpoints, max_steps=max_steps, backend=backend, workers=workers,
                   ray_address=ray_address, out=out, progress=not as_json,
                   allow_rejected=allow_rejected, force=force, keep_decisions=keep_decisions,
                   recovery=recovery, stall_k=stall_k, progress_limit=progress_limit, handover=_pair(handover, "--handover"), **kw)
    res = _run_eval(req, as_json)
    if as_json:
        emit({k: v for k, v in res.items() if k != "table"}, True)
    else:
        _print_runtime(res, out)
    return 1 if res["errors"] and not res["summary"] else 0


def _pair(text: Optional[str], option: str) -> Optional[tuple[int, int]]:
    """'M,W' -> (M, W); None stays None; anything else is bad input."""
    if text is None:
        return None
    parts = text.split(",")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise BadInput(f"{option} takes two integers M,W, got {text!r}")
    return int(parts[0]), int(parts[1])


def _print_runtime(res: dict[str, Any], out: Path | None) -> None:
    """The human form of `eval runtime`: the table, the first ten episode errors, the file written."""
    typer.echo(res["table"])
    for e in res["errors"][:10]:
        typer.echo(f"error: {e['task']}/{e['config']} seed {e['seed']} ep {e['episode']}: {e['error']}")
    if out is not None:
        typer.echo(f"wrote {out}")


def _run_preset(preset: str, backend: str, workers: int | None, as_json: bool) -> int:
    """`--preset results`: regenerate every table of results/."""
    if preset != "results":
        raise BadInput(f"unknown preset {preset!r} (known: results)")
    from policy.results import regenerate  # lazy: torch, robosuite (policy stack)

    emit(regenerate(progress=not as_json, backend=backend, workers=workers), as_json,
         lambda r: "\n\n".join(f"{k}:\n{v['table']}" for k, v in r.items() if isinstance(v, dict)))
    return 0


def _run_eval(req: Any, as_json: bool) -> dict[str, Any]:
    """`policy.runtime_eval.run_eval`, with rejected specs and a refused --out as bad input."""
    from policy.runtime_eval import run_eval  # lazy: torch, robosuite (policy stack)
    from shield.compiler import RejectedSpecsError  # lazy: the shield's numpy/pydantic stack

    try:
        return run_eval(req)
    except RejectedSpecsError as e:
        rejected_or_fail(e.rejected, str(req.specs), False, as_json)
        raise
    except OutputError as e:
        raise BadInput(f"--out {e.strerror}") from None


@app.command("demo")
@guarded
def demo_cmd(
    sop: Optional[Path] = typer.Option(None, "--sop", help="SOP text, one rule per line (default: the shipped example)"),
    grounder: str = typer.Option("hybrid", "--grounder"),
    tasks: str = typer.Option("PourLiquid,HeatLiquid", "--tasks"),
    episodes: int = typer.Option(2, "--episodes", help="episodes per task and configuration"),
    out: Optional[Path] = typer.Option(None, "--out", help="run directory (default runs/demo-<timestamp>)"),
    allow_rejected: bool = typer.Option(
        False, "--allow-rejected",
        help="run even when some grounded specs do not compile (they are NOT enforced); default: exit 2"),
    as_json: bool = JSON_OPTION,
) -> int:
    """Ground an example SOP, verify, compile, and run shielded vs unshielded ACT episodes."""
    from policy.demo import SOP, run_demo  # lazy: torch, robosuite (policy stack)

    if not 1 <= episodes <= 20:
        raise BadInput("--episodes must be between 1 and 20")
    say = (lambda s: None) if as_json else typer.echo
    res = run_demo(out_dir=out, sop=sop or SOP, grounder=grounder,
                   tasks=tuple(comma_list(tasks)), episodes=episodes,
                   progress=not as_json, say=say, allow_rejected=allow_rejected)
    if as_json:
        emit(res, True)
    else:
        typer.echo(f"\nwrote {res['files']['results']}, {res['files']['audit']}, {res['files']['plot']} "
                   f"in {res['wall_s']} s")
    comp = next((s for s in res["stages"] if s["name"] == "compile"), None)
    if comp is not None and comp.get("rejected") and not allow_rejected:
        raise BadInput(f"demo stopped: {len(comp['rejected'])} spec(s) rejected and so not enforceable: "
                       f"{comp['rejected'][0]} (--allow-rejected runs without them)")
    failed = [s for s in res["stages"] if s["status"] == "failed"]
    return 1 if failed else 0
