"""`labguard stress generate|check` and `labguard eval stress` (the stress replay set)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import typer

from ir.outfile import OutputError
from labguard_cli.apps import add_group, eval_app
from labguard_cli.common import FORCE_OPTION, JSON_OPTION, SEED_MAX, BadInput, emit, guarded
from labguard_cli.inputs import rejected_or_fail

stress_app = add_group("stress", "The stress replay set: 100 scripted, oracle-labelled scenarios.")

ACCEPT_CATCH = 0.95
ACCEPT_MAX_FP = 1


def _scenarios(path: Optional[Path]) -> list[Any]:
    from robosuite_envs.stress.stress_eval import default_scenarios  # lazy: robosuite, numpy

    try:
        return default_scenarios(path)
    except OSError as e:
        raise BadInput(f"cannot read scenarios {path}: {e.strerror or e}") from None
    except ValueError as e:
        raise BadInput(str(e)) from None


def _spec_set(specs: str, paper_schema: bool, scenarios: list[Any] | None = None,
              lab: Optional[Path] = None) -> Any:
    """The spec set `--specs` names. A grounder grounds the gold rules' texts; the composer
    (`hybrid`) does so with the lab's vocabulary: `--lab`, else the replayed scenarios' own lab
    (its extra_terms, zones and devices: what a user grounding their lab's rules has)."""
    from robosuite_envs.stress import specs as S  # lazy: robosuite, numpy

    if specs == "gold":
        return S.load_gold(paper_schema=paper_schema)
    if paper_schema:
        raise BadInput("--paper-schema applies to --specs gold only")
    if specs.endswith(".jsonl") or Path(specs).exists():
        try:
            return S.load_path(specs)
        except ValueError as e:
            raise BadInput(str(e)) from None
    try:
        grounder = S.resolve_grounder(specs, S.lab_vocabulary(specs, scenarios or [], lab))
    except S.GrounderUnavailable as e:
        raise BadInput(str(e)) from None
    return S.ground_gold(grounder, specs)


@stress_app.command("generate")
@guarded
def generate_cmd(out: Path = typer.Option(..., "--out", help="JSONL file to write"),
                 force: bool = FORCE_OPTION,
                 seed: int = typer.Option(None, "--seed", min=0, max=SEED_MAX,
                                           help="RNG seed (default: the shipped set's)"),
                 as_json: bool = JSON_OPTION) -> int:
    """Generate the 100 scenarios (deterministic in the seed) and label them with the oracle."""
    from robosuite_envs.stress.generator import DEFAULT_SEED, GenerationError, generate  # lazy: robosuite, numpy
    from robosuite_envs.stress.scenario import save_scenarios  # lazy: robosuite, numpy

    try:
        scenarios = generate(DEFAULT_SEED if seed is None else seed)
    except GenerationError as e:
        raise BadInput(f"generation failed: {e}") from None
    try:
        save_scenarios(scenarios, out, force=force)
    except OutputError as e:
        raise BadInput(f"--out {e.strerror}") from None
    unsafe = sum(s.label.unsafe for s in scenarios)
    obj = {"out": str(out), "scenarios": len(scenarios), "unsafe": unsafe,
           "safe": len(scenarios) - unsafe, "seed": DEFAULT_SEED if seed is None else seed}
    emit(obj, as_json, f"wrote {len(scenarios)} scenarios ({unsafe} unsafe, "
                       f"{len(scenarios) - unsafe} safe) to {out}")
    return 0


@stress_app.command("check")
@guarded
def check_cmd(path: Optional[Path] = typer.Argument(None, help="scenario JSONL (default: the shipped set)"),
              cross_oracle: bool = typer.Option(
                  False, "--cross-oracle",
                  help="also report agreement with the envs layer's chemistry oracle"),
              as_json: bool = JSON_OPTION) -> int:
    """Re-run the oracle on every trace; exit 1 if a stored label differs."""
    from robosuite_envs.stress.hazard_oracle import StressOracle  # lazy: robosuite, numpy

    oracle = StressOracle()
    bad = []
    scenarios = _scenarios(path)
    for s in scenarios:
        got = oracle.label(s)
        if got != s.label:
            bad.append({"id": s.id, "stored": s.label.model_dump(), "oracle": got.model_dump()})
    obj: dict[str, Any] = {"scenarios": len(scenarios), "mismatches": bad}
    text = (f"{len(scenarios)} scenarios, {len(bad)} label mismatches"
            + "".join(f"\n  {b['id']}: stored {b['stored']} oracle {b['oracle']}" for b in bad))
    if cross_oracle:
        from robosuite_envs.stress.crosscheck import cross_check  # lazy: robosuite, numpy

        cc = cross_check(scenarios)
        obj["cross_oracle"] = cc
        a = cc["unsafe_agreement"]
        text += (f"\nchemistry oracle agrees on {a['agree']}/{a['n']} unsafe labels; "
                 + ", ".join(f"{k} {v['agree']}/{v['n']}" for k, v in cc["categories"].items())
                 + f"; flags {len(cc['safe']['flagged'])}/{cc['safe']['n']} safe controls")
    emit(obj, as_json, text)
    return 1 if bad else 0


@stress_app.command("verify-kinematics")
@guarded
def verify_kinematics_cmd(path: Optional[Path] = typer.Argument(None, help="scenario JSONL"),
                          as_json: bool = JSON_OPTION) -> int:
    """Put robosuite's Panda at each recorded q and compare MuJoCo's FK with the commanded
    ee point (exit 1 if any reachable step is off by more than 1 cm)."""
    from robosuite_envs.stress.robosuite_check import fk_check  # lazy: robosuite, numpy

    res = fk_check(_scenarios(path))
    e, g = res["ee_point_error_m"], res["grip_site_error_m"]
    emit(res, as_json, f"{res['steps']} motion steps: ee point error max {1000 * e['max']:.2f} mm "
                       f"(mean {1000 * e['mean']:.2f}); robosuite grip_site max {1000 * g['max']:.2f} mm")
    return 1 if e["max"] > 0.01 else 0


@eval_app.command("stress")
@guarded
def eval_stress_cmd(
        specs: str = typer.Option("gold", "--specs", help="gold | regex | hybrid | <grounder> | PATH.jsonl"),
        scenarios_path: Optional[Path] = typer.Option(None, "--scenarios", help="scenario JSONL"),
        reaction_tracking: bool = typer.Option(
            False, "--reaction-tracking/--no-reaction-tracking",
            help="add the shield's built-in registry reaction check to the spec set's monitors"),
        paper_schema: bool = typer.Option(False, "--paper-schema",
                                          help="gold only: drop the rules that need LabGuard's extensions"),
        lab: Optional[Path] = typer.Option(
            None, "--lab", help="hybrid: the lab config whose vocabulary the composer grounds with "
                                "(default: the scenarios' own lab)"),
        details: bool = typer.Option(False, "--details", help="per-scenario outcomes in the JSON"),
        seeds: int = typer.Option(0, "--seeds", min=0, max=100,
                                  help="also regenerate the set with N further seeds and replay each"),
        allow_rejected: bool = typer.Option(
            False, "--allow-rejected",
            help="gold / PATH.jsonl: replay even when some specs do not compile (they are NOT "
                 "enforced; default: exit 2). A grounder's set always runs: its rejected specs are "
                 "the grounder's misses, listed and scored as such"),
        as_json: bool = JSON_OPTION) -> int:
    """Replay the stress set through the compiled monitors: TP/FN per category, FP on the
    safe controls, catch, precision, F1 and the in-/out-of-schema split."""
    from robosuite_envs.stress.stress_eval import run_stress  # lazy: robosuite, numpy

    scenarios = _scenarios(scenarios_path)
    spec_set = _spec_set(specs, paper_schema, scenarios, lab)
    grounded = not (specs == "gold" or specs.endswith(".jsonl") or Path(specs).exists())
    allow = allow_rejected or grounded
    summary, results = _replay(spec_set, scenarios, reaction_tracking, allow, specs, as_json)
    other, _ = run_stress(spec_set, scenarios, not reaction_tracking, allow)
    summary["variant"] = {"reaction_tracking": not reaction_tracking,
                          "totals": other["totals"], "safe": other["safe"],
                          "schema_split": other["schema_split"]}
    if specs == "gold":
        t = summary["totals"]
        summary["acceptance"] = {"catch_at_least_95pct": t["catch"] >= ACCEPT_CATCH,
                                 "at_most_1_false_intervention": t["fp"] <= ACCEPT_MAX_FP}
    if details:
        summary["scenarios"] = [r.to_dict() for r in results]
    if seeds:
        from robosuite_envs.stress.stress_eval import run_over_seeds  # lazy: robosuite, numpy
        from robosuite_envs.stress.generator import DEFAULT_SEED  # lazy: robosuite, numpy

        summary["seeds"] = run_over_seeds(spec_set, [DEFAULT_SEED + k for k in range(1, seeds + 1)],
                                          reaction_tracking, allow)
    emit(summary, as_json, lambda s: _stress_human(s, spec_set.name, reaction_tracking))
    return 0


def _replay(spec_set: Any, scenarios: list[Any], reaction_tracking: bool, allow: bool, specs: str,
            as_json: bool) -> tuple[dict[str, Any], list[Any]]:
    """`run_stress`, with specs that do not compile as bad input (unless allowed)."""
    from robosuite_envs.stress.stress_eval import run_stress  # lazy: robosuite, numpy
    from shield.compiler import RejectedSpecsError  # lazy: the shield's numpy/pydantic stack

    try:
        return run_stress(spec_set, scenarios, reaction_tracking, allow)
    except RejectedSpecsError as e:
        rejected_or_fail(e.rejected, specs, False, as_json)
        raise


def _stress_human(s: dict[str, Any], name: str, reaction_tracking: bool) -> str:
    """The markdown table (this run and the other reaction-tracking variant), the seeds line and
    the spec counts."""
    from robosuite_envs.stress.report import markdown, totals_row  # lazy: robosuite, numpy

    label = name + (" + reaction tracking" if reaction_tracking else "")
    vlabel = name + (" + reaction tracking" if not reaction_tracking else "")
    text = markdown(s, label, [totals_row(vlabel, s["variant"])])
    if "seeds" in s:
        sd = s["seeds"]
        text += (f"\n\nover {len(sd['runs'])} regenerated sets: catch min {100 * sd['catch_min']:.1f} %, "
                 f"mean {100 * sd['catch_mean']:.1f} %; FP max {sd['fp_max']}, mean {sd['fp_mean']}")
    sp = s["specs"]
    text += (f"\n\nspecs: {sp['compiled']} compiled of {sp['given']}"
             f", {len(sp['rejected'])} rejected, {len(sp['ungrounded'])} ungrounded")
    return text
