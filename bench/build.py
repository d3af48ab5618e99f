"""Build LabGuard-Bench deterministically: seed rows x sentence patterns -> bench/data/corpus.jsonl.

Each seed gives 4 examples (its lead sentence and 3 paraphrases), every one stating the same
constraint with other wording, structure, units and substance names. Gold predicates are
printed canonically; one seed in five (the "annotator style" share) has its gold written in
an equivalent but different form (`a implies b` as `not a or b`, `x <= 5` as `5 >= x`, De
Morgan), which exact match misses and SMT equivalence does not.

Run: `python -m bench.build [--check]` (or `labguard bench-data build`).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Iterator

import typer

from bench.ghs import statement
from bench.seeds import surface as S
from bench.seeds.phrasings import CMP_NEG, CMP_POS, PHRASINGS
from bench.seeds.rows import ALL_ROWS, Row
from bench.seeds.substances import form
from bench.templates import BY_ID, Slots
from ir.entry import run_app
from ir.enums import ActionTag
from ir.outfile import OutputError, write_output
from ir.predicate import ast as A
from ir.predicate import parse, to_text

CORPUS_PATH = Path(__file__).parent / "data" / "corpus.jsonl"
PER_SEED = 4
STYLE_EVERY = 5  # every 5th templated seed gets an equivalent rewrite of its gold predicate
_TYPE_ABBR = {
    "chemical_incompatibility": "ci", "equipment_check": "eq", "sequence_constraint": "sq",
    "exposure_limit": "ex", "temperature_constraint": "tp", "ventilation_requirement": "vt",
    "fire_safety": "fs", "ppe_requirement": "pp", "velocity_limit": "vl", "waste_handling": "wh",
    "spill_prevention": "sp", "container_capacity": "cc", "storage_constraint": "st",
    "workspace_zone": "wz", "force_limit": "fl",
}
GHS_LEAD_PATTERN = "ghs_lead"  # "<name> (Hxxx: statement). Pxxx: statement"
_TAG_ORDER = {t.value: i for i, t in enumerate(ActionTag)}
_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}


def ordered_substances(expr: A.Expr) -> list[str]:
    """Substance ids in order of first mention in the predicate."""
    out: dict[str, None] = {}
    for n in A.walk(expr):
        if isinstance(n, (A.Contains, A.AirPpm)):
            out.setdefault(n.substance, None)
    return list(out)


def restyle(expr: A.Expr) -> A.Expr:
    """An equivalent form of the predicate, as a different annotator might write it."""
    if isinstance(expr, A.Implies):
        return A.Or(A.Not(expr.left), restyle(expr.right))
    if isinstance(expr, A.Not) and isinstance(expr.operand, A.And):
        return A.Or(A.Not(expr.operand.left), A.Not(expr.operand.right))
    if isinstance(expr, A.Compare) and isinstance(expr.right, A.Num):
        return A.Compare(_FLIP[expr.op], expr.right, expr.left)
    if isinstance(expr, A.And):
        return A.And(restyle(expr.left), expr.right)
    return expr


def _slots(row: Row) -> Slots:
    return Slots(substances=row.subs, number=row.n, op=row.op, flags=row.flags, steps=row.steps,
                 zone=row.zone, kind=row.kind, material=row.material)


def _cap(text: str) -> str:
    return text[:1].upper() + text[1:] if text else text


def _render(row: Row, pattern: tuple[str, str, frozenset[str]], i: int, j: int) -> str:
    text, pol, inherent = pattern
    t = BY_ID[row.template or ""]
    k = i + j
    vals: dict[str, str] = {}
    for idx, sub in enumerate(row.subs[:2]):
        vals[f"s{idx}"] = form(sub, j + idx if j else 0)
        vals[f"S{idx}"] = _cap(vals[f"s{idx}"])
    if t.quantity is not None and row.n is not None and row.op is not None:
        forms = S.number_forms(row.n, t.quantity)
        vals["n"] = forms[j % len(forms)]
        table = CMP_POS if pol == "pos" else CMP_NEG
        choices = table[row.op]
        vals["cmp"] = choices[k % len(choices)]
    if row.flags:
        fam = t.flag_family
        vals["flags"] = S.ppe_phrase(row.flags, k) if fam == "ppe" else S.equip_phrase(row.flags, k)
        vals["Flags"] = _cap(vals["flags"])
    if row.steps:
        vals["steps"] = S.steps_phrase(row.steps, k)
    if row.zone:
        vals["zone"] = S.ZONE_SURFACE[row.zone][k % len(S.ZONE_SURFACE[row.zone])]
    if row.kind:
        vals["kind"] = S.KIND_SURFACE[row.kind][k % len(S.KIND_SURFACE[row.kind])]
    if row.material:
        vals["material"] = S.MATERIAL_SURFACE[row.material][k % len(S.MATERIAL_SURFACE[row.material])]
    tags = list(row.scope)
    vals["ctx"] = S.ctx_phrase([x for x in tags if x not in inherent], k)
    vals["ctx0"] = S.gerunds(tags)
    vals["ctx0c"] = _cap(vals["ctx0"])
    vals["ctx0p"] = S.participles(tags)
    return _cap(text.format(**vals))


def _patterns(row: Row) -> list[tuple[int, tuple[str, str, frozenset[str]]]]:
    """(index in PHRASINGS[template], pattern) of the patterns that fit the row."""
    pats = PHRASINGS[row.template or ""]
    return [(k, p) for k, p in enumerate(pats) if p[1] != "fixneg" or row.op == "<="]


def _ghs_lead(row: Row) -> str:
    assert row.ghs is not None
    h, p = row.ghs
    named = next(x for x in row.subs if not x.startswith("class:"))
    return f"{_cap(form(named, 0))} ({h}: {statement(h)}). {p}: {statement(p)}"


def _difficulty(row: Row, j: int, lead_ghs: bool) -> str:
    if row.template is None:
        return "hard"
    t = BY_ID[row.template]
    if lead_ghs or (j > 0 and (row.subs or t.quantity is not None)):
        return "medium"
    return "easy"


def seed_examples(row: Row, ctype: str, i: int, seed_id: str, styled: bool) -> Iterator[dict]:
    """The PER_SEED examples of one seed row."""
    if row.template is None:
        expr = parse(row.predicate or "")
        texts = list(row.texts)
        patterns: list[str | None] = [None] * len(texts)
        ctype_out = row.ctype or ctype
    else:
        expr = BY_ID[row.template].build(_slots(row))
        if styled:
            expr = restyle(expr)
        pats = _patterns(row)
        start = i % len(pats)
        chosen = [pats[(start + j) % len(pats)] for j in range(PER_SEED)]
        texts = [_render(row, p, i, j) for j, (_, p) in enumerate(chosen)]
        patterns = [f"{row.template}#{k}" for k, _ in chosen]
        if row.ghs is not None:
            texts[0] = _ghs_lead(row)
            patterns[0] = GHS_LEAD_PATTERN
        ctype_out = ctype
    if len(texts) != PER_SEED or len(set(texts)) != PER_SEED:
        raise ValueError(f"seed {seed_id}: needs {PER_SEED} distinct texts, got {texts}")
    predicate = to_text(expr)
    scope = sorted(set(row.scope), key=_TAG_ORDER.__getitem__)
    for j, text in enumerate(texts):
        yield {
            "id": f"{seed_id}-p{j}", "seed_id": seed_id, "source_family": row.family,
            "difficulty": _difficulty(row, j, j == 0 and row.ghs is not None), "text": text,
            "constraint_type": ctype_out, "substances": ordered_substances(expr), "scope": scope,
            "predicate": predicate, "severity": row.severity, "intervention": row.intervention,
            "template": row.template, "ghs": list(row.ghs) if row.ghs else None, "pattern": patterns[j],
        }


def build_examples() -> list[dict]:
    out: list[dict] = []
    templated = 0
    for ctype, rows in ALL_ROWS.items():
        for i, row in enumerate(rows):
            styled = False
            if row.template is not None:
                styled = templated % STYLE_EVERY == STYLE_EVERY - 1
                templated += 1
            out.extend(seed_examples(row, ctype, i, f"{_TYPE_ABBR[ctype]}-{i:03d}", styled))
    return out


def render_jsonl(examples: list[dict]) -> str:
    return "".join(json.dumps(e, ensure_ascii=False) + "\n" for e in examples)


app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)


@app.command(help=__doc__.splitlines()[0])
def build(check: bool = typer.Option(False, "--check", help="fail if the shipped corpus differs"),
          out: Path = typer.Option(CORPUS_PATH, "--out", help="the corpus file to write (or --check)")) -> None:
    text = render_jsonl(build_examples())
    if check:
        same = out.exists() and out.read_text(encoding="utf-8") == text
        typer.echo("corpus is up to date" if same else "corpus differs from the seed tables")
        raise typer.Exit(0 if same else 1)
    try:
        write_output(out, text, force=True)  # atomic; never through a symlink
    except OutputError as e:
        raise typer.BadParameter(f"--out {e.strerror}") from None
    typer.echo(f"wrote {text.count(chr(10))} examples to {out}")


def main(argv: list[str] | None = None) -> int:
    """Run the command on `argv` (default: sys.argv[1:]); returns the exit code."""
    return run_app(app, argv, "python -m bench.build")


if __name__ == "__main__":
    sys.exit(main())
