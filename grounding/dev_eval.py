"""Score a grounder on the outside-style development set (tests/grounding/data/outside_dev.jsonl):
rules written in the styles of lab manuals, SDS sections 7/10, equipment manuals, robot-cell
instructions, waste guidelines and chemical hygiene plans, each with a gold spec, or marked
not expressible with the concept it needs (`"expressible": false, "needs": ...`).

    python -m grounding.dev_eval [--grounder hybrid] [--file F | --documents-train dev|holdout|all] [--show]

Columns: type accuracy, Tag F1 and Substance F1 (micro, over the rules grounded), predicate
SMT-equivalence (of the expressible rules), weaker-than-gold (unsafe) share, severity and
intervention accuracy, correct and false abstentions, validity of the outputs."""

from __future__ import annotations

import json
import time
from enum import Enum
from collections import defaultdict
from pathlib import Path
from typing import Any, Optional

import typer

from bench.documents import LAB_PATH, lab_signature, load_documents
from bench.splits import Fold
from grounding.benchmark import _compile_check_under, builder, run_fold, summarize
from grounding.factory import get_grounder
from grounding.vocabulary import LabVocabulary
from ir.entry import run_app
from ir.spec import validate_spec
from smt import compare

DEV = Path(__file__).resolve().parent.parent / "tests" / "grounding" / "data" / "outside_dev.jsonl"


def load(path: Path = DEV) -> list[dict]:
    return [json.loads(ln) for ln in path.read_text(encoding="utf-8").splitlines() if ln.strip()]


def documents_train_rows(half: str = "all") -> list[dict]:
    """The documents tier's TRAIN part (never its test part) as scorer rows, under the tier's
    lab: `dev` = the even-numbered rules of each style, `holdout` = the odd ones, `all` = both."""
    if half not in ("dev", "holdout", "all"):
        raise ValueError(f"unknown half {half!r}; expected dev, holdout or all")
    by: dict[str, list] = defaultdict(list)
    for r in load_documents("train"):
        by[r.style].append(r)
    out = []
    for rules in by.values():
        for i, r in enumerate(rules):
            if half == "all" or (half == "dev") == (i % 2 == 0):
                out.append({"id": r.id, "text": r.text, "expressible": r.expressible, "needs": r.reason,
                            "lab": str(LAB_PATH), "scope": [t.value for t in r.scope], "substances": list(r.substances),
                            "constraint_type": r.constraint_type.value, "severity": r.severity.value,
                            "intervention": r.intervention.value, "predicate": r.predicate})
    return out


def documents_train_eval(half: str = "all", grounder_name: str = "hybrid") -> dict[str, Any]:
    """`labguard eval grounding`'s metrics (grounding.benchmark) on a half of the documents tier's
    train part, the grounder built with the tier's lab (as the documents split builds it)."""
    keep = {r["id"] for r in documents_train_rows(half)}
    rules = tuple(r for r in load_documents("train") if r.id in keep)
    sig = lab_signature()
    opts = {"lab": LabVocabulary.load(LAB_PATH)} if grounder_name in ("hybrid", "composer") else {}
    res = run_fold(Fold(f"documents:train/{half}", (), rules), builder(grounder_name, **opts),  # type: ignore[arg-type]
                   _compile_check_under(sig), sig, similarity=False)
    out = summarize([res])["mean"]
    return {"grounder": grounder_name, "half": half, "rules": len(rules), **{k: round(v, 1) for k, v in out.items()
                                                                          if isinstance(v, (int, float))}}


def _f1(tp: int, fp: int, fn: int) -> float:
    return 2 * tp / (2 * tp + fp + fn) if tp + fp + fn else 1.0


def score(grounder_name: str = "hybrid", rows: list[dict] | None = None, show: bool = False) -> dict[str, Any]:
    rows = rows if rows is not None else load()
    labs: dict[str, Any] = {}
    n_expr = sum(r["expressible"] for r in rows)
    n_not = len(rows) - n_expr
    c = {"type": 0, "equiv": 0, "weaker": 0, "stricter": 0, "sev": 0, "intv": 0, "valid": 0, "grounded": 0,
         "abst_ok": 0, "abst_false": 0, "not_abstained": 0}
    tag = [0, 0, 0]
    sub = [0, 0, 0]
    t0 = time.perf_counter()
    for r in rows:
        lab = None
        if r.get("lab"):
            if r["lab"] not in labs:
                labs[r["lab"]] = LabVocabulary.load(DEV.parent / r["lab"])
            lab = labs[r["lab"]]
        try:
            g = get_grounder(grounder_name, lab=lab) if lab is not None else get_grounder(grounder_name)
        except Exception:  # noqa: BLE001 - a grounder without lab support grounds with the core signature
            g = get_grounder(grounder_name)
        try:
            spec, reason = g.ground(r["text"], r["id"]), None
        except ValueError as e:
            spec, reason = None, str(e)
        if not r["expressible"]:
            if spec is None:
                c["abst_ok"] += 1
            else:
                c["not_abstained"] += 1
            if show:
                print(f"{r['id']} [{'ok' if spec is None else 'NOT ABSTAINED'}] needs {r['needs']}: "
                      f"{reason or spec.predicate}")  # type: ignore[union-attr]
            continue
        if spec is None:
            c["abst_false"] += 1
            tag[2] += len(r["scope"])
            sub[2] += len(r["substances"])
            if show:
                print(f"{r['id']} [ABSTAINED] {r['text'][:80]} -> {reason}")
            continue
        c["grounded"] += 1
        sig = lab.signature if lab is not None else None
        try:
            validate_spec(spec, signature=sig)
            c["valid"] += 1
        except ValueError:
            pass
        c["type"] += spec.constraint_type.value == r["constraint_type"]
        c["sev"] += spec.severity.value == r["severity"]
        c["intv"] += spec.intervention.value == r["intervention"]
        ps, gs = {t.value for t in spec.scope}, set(r["scope"])
        tag[0] += len(ps & gs)
        tag[1] += len(ps - gs)
        tag[2] += len(gs - ps)
        pu, gu = set(spec.substances), set(r["substances"])
        sub[0] += len(pu & gu)
        sub[1] += len(pu - gu)
        sub[2] += len(gu - pu)
        rel = compare(spec.predicate, r["predicate"], signature=sig).relation
        c["equiv"] += rel == "equivalent"
        c["weaker"] += rel in ("weaker", "overlapping", "disjoint", "unparseable")
        c["stricter"] += rel == "stricter"
        if show:
            flag = "==" if rel == "equivalent" else rel
            print(f"{r['id']} [{flag}] {spec.constraint_type.value}/{r['constraint_type']} "
                  f"{sorted(ps)}/{sorted(gs)} {spec.severity.value}/{r['severity']} "
                  f"{spec.intervention.value}/{r['intervention']}\n    got  {spec.predicate}\n    gold {r['predicate']}")
    dt = time.perf_counter() - t0
    pct = lambda a, b: round(100.0 * a / b, 1) if b else 0.0  # noqa: E731
    return {
        "grounder": grounder_name, "rules": len(rows), "expressible": n_expr, "not_expressible": n_not,
        "type_acc": pct(c["type"], n_expr), "tag_f1": round(100 * _f1(*tag), 1), "substance_f1": round(100 * _f1(*sub), 1),
        "pred_equiv": pct(c["equiv"], n_expr), "pred_stricter": pct(c["stricter"], n_expr),
        "weaker_or_other": pct(c["weaker"], n_expr), "severity_acc": pct(c["sev"], n_expr),
        "intervention_acc": pct(c["intv"], n_expr), "valid_of_grounded": pct(c["valid"], c["grounded"]),
        "false_abstentions": c["abst_false"], "correct_abstentions": c["abst_ok"],
        "missed_abstentions": c["not_abstained"], "seconds": round(dt, 2),
    }


class Half(str, Enum):
    DEV = "dev"
    HOLDOUT = "holdout"
    ALL = "all"


app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)


@app.command(help=__doc__.split("\n\n")[0])
def run(
    grounder: str = typer.Option("hybrid", "--grounder"),
    file: Path = typer.Option(DEV, "--file", help="scorer rows (.jsonl)"),
    show: bool = typer.Option(False, "--show", help="print one line per rule before the scores"),
    documents_train: Optional[Half] = typer.Option(
        None, "--documents-train", help="score the documents tier's train part (its dev / holdout half) instead of --file"),
    eval_metrics: bool = typer.Option(
        False, "--eval-metrics", help="with --documents-train: labguard eval grounding's metrics (grounding.benchmark) instead"),
) -> None:
    if eval_metrics and documents_train:
        typer.echo(json.dumps(documents_train_eval(documents_train.value, grounder), indent=1))
        return
    rows = documents_train_rows(documents_train.value) if documents_train else load(file)
    typer.echo(json.dumps(score(grounder, rows, show), indent=1))


def main(argv: list[str] | None = None) -> int:
    """Run the command on `argv` (default: sys.argv[1:]); returns the exit code."""
    return run_app(app, argv, "python -m grounding.dev_eval")


if __name__ == "__main__":
    raise SystemExit(main())
