"""Batch grounding throughput of the hybrid (composer) grounder on the documents tier's TRAIN
part or the corpus, and a dump of every output for before/after identity checks.

    python scripts/ground_throughput.py rate --source documents|corpus [--profile N]
    python scripts/ground_throughput.py dump --out F.jsonl
    python scripts/ground_throughput.py compare --base DIR [--source documents] [--rounds 4]

`rate` grounds every rule once (`--passes N`: N times) in a fresh process (memo caches emptied after a warm-up on 8
corpus texts and one unit conversion, not counted; `--cold` leaves pint's start-up in), as `labguard ground --file` does (`ground_all`); documents rules with the
tier's lab (bench/data/documents/lab.yaml). Only the train part of the documents tier is read
(never test.jsonl). `compare` alternates `rate` runs of the code under `--base` (e.g. an
unpacked older commit) and of this checkout, each in a fresh process, and prints both rates
with the load average. `dump` writes one JSON record per rule (documents train and corpus,
each with no lab, the documents lab, the corpus lab and the dev lab; the outside-style sets
of tests/grounding/data under their rows' labs; the stress replay's gold rules under the
scenarios' lab), the record `labguard ground` prints."""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _texts(source: str) -> list[str]:
    if source == "documents":
        from bench.documents import load_documents

        return [r.text for r in load_documents("train")]
    if source == "corpus":
        from bench.corpus import load_corpus

        return [e.text for e in load_corpus()]
    raise SystemExit(f"unknown source {source!r}; expected documents or corpus")


def _grounder(lab: bool):  # type: ignore[no-untyped-def]
    from bench.documents import LAB_PATH
    from grounding.factory import get_grounder
    from grounding.vocabulary import LabVocabulary

    return get_grounder("hybrid", lab=LabVocabulary.load(LAB_PATH)) if lab else get_grounder("hybrid")


# a warm-up rule whose number pint converts (the unit registry's one-off start-up is excluded
# from the timed pass unless --cold)
UNIT_WARMUP = "Never heat the ethanol bath above 140 °F."


def _clear_memos() -> None:
    """Empty the grounders' memo caches where the code under test has them (grounding.memo)."""
    try:
        from grounding.memo import clear
    except ImportError:  # an older checkout without memo caches
        return
    clear()


def rate(source: str, profile: int = 0, cold: bool = False, passes: int = 1) -> dict:
    from bench.corpus import load_corpus
    from labguard_cli.cmd_grounding import ground_all

    texts = _texts(source)
    t0 = time.perf_counter()
    g = _grounder(source == "documents")
    warm = [e.text for e in load_corpus()[-8:]] + ([] if cold else [UNIT_WARMUP])
    ground_all(g, warm)
    warmup_s = time.perf_counter() - t0
    prof = cProfile.Profile() if profile else None
    times = []
    for _ in range(passes):  # pass 1 has the one-off regex compiles in it, later ones only cold memos
        _clear_memos()
        t0 = time.perf_counter()
        if prof:
            prof.enable()
        ground_all(g, texts)
        if prof:
            prof.disable()
        times.append(time.perf_counter() - t0)
    dt = times[0]
    if prof:
        st = pstats.Stats(prof, stream=sys.stderr).sort_stats("cumulative")
        st.print_stats(profile)
        st.sort_stats("tottime").print_stats(profile)
    out = {"source": source, "rules": len(texts), "cold": cold, "warmup_s": round(warmup_s, 3), "seconds": round(dt, 3),
           "rules_per_s": round(len(texts) / dt, 1)}
    if passes > 1:
        out["later_passes_rules_per_s"] = [round(len(texts) / t, 1) for t in times[1:]]
    return out


def dump(out: Path) -> int:
    from labguard_cli.cmd_grounding import ground_all

    from grounding.dev_eval import DEV, load
    from grounding.factory import get_grounder

    n = 0
    with out.open("w", encoding="utf-8") as fh:
        def write(source: str, lab: object, texts: list[str], g: object) -> None:
            nonlocal n
            for t, res in zip(texts, ground_all(g, texts), strict=True):
                rec = {"source": source, "lab": str(lab), "text": t, **res.to_dict()}
                fh.write(json.dumps(rec, ensure_ascii=False, sort_keys=True) + "\n")
                n += 1

        for source, lab in (("documents", True), ("documents", False), ("corpus", False), ("corpus", True)):
            write(source, lab, _texts(source), _grounder(lab))
        for lab_file in (ROOT / "grounding" / "data" / "corpus_lab.yaml", DEV.parent / "dev_lab.yaml"):
            g = get_grounder("hybrid", lab=lab_file)
            for source in ("documents", "corpus"):
                write(source, lab_file.name, _texts(source), g)
        for part in ("dev", "holdout", "blind"):  # the outside-style sets, each row under its own lab (if any)
            for row in load(DEV.parent / f"outside_{part}.jsonl"):
                lab_path = DEV.parent / row["lab"] if row.get("lab") else None
                write(f"outside_{part}", row.get("lab"), [row["text"]], get_grounder("hybrid", lab=lab_path))
        write("stress_gold", "stress lab", *_stress_gold())
    return n


def _stress_gold() -> tuple[list[str], object]:
    """The stress replay's gold rule texts and the composer with the scenarios' lab (as
    `labguard eval stress --specs hybrid` grounds them)."""
    from grounding.composer import ComposerGrounder
    from grounding.vocabulary import LabVocabulary
    from semantics.state_io import state_from_dict

    data = ROOT / "robosuite_envs" / "stress" / "data"
    texts = [json.loads(ln)["text"] for ln in (data / "gold_specs.jsonl").read_text(encoding="utf-8").splitlines() if ln.strip()]
    lab = json.loads((data / "scenarios.jsonl").read_text(encoding="utf-8").splitlines()[0])["lab"]
    return texts, ComposerGrounder(LabVocabulary.from_state(state_from_dict(lab)))


def compare(base: Path, source: str, rounds: int, cold: bool = False, passes: int = 1) -> dict:
    runs: dict[str, list[float]] = {"base": [], "new": []}
    later: dict[str, list[float]] = {"base": [], "new": []}
    for _ in range(rounds):
        for name, root in (("base", base), ("new", ROOT)):
            env = {**os.environ, "PYTHONPATH": str(root)}
            p = subprocess.run([sys.executable, str(ROOT / "scripts" / "ground_throughput.py"), "rate", "--source", source,
                                *(["--cold"] if cold else []), "--passes", str(passes)],
                               cwd=root, env=env, capture_output=True, text=True, check=True)
            res = json.loads(p.stdout.strip().splitlines()[-1])
            runs[name].append(res["rules_per_s"])
            later[name] += res.get("later_passes_rules_per_s", [])
    med = {k: sorted(v)[len(v) // 2] for k, v in runs.items()}
    steady = {f"later_passes_{k}_median": sorted(v)[len(v) // 2] for k, v in later.items() if v}
    return {**steady, "source": source, "cold": cold, "rounds": rounds, "base_rules_per_s": runs["base"], "new_rules_per_s": runs["new"],
            "median_base": med["base"], "median_new": med["new"], "speedup": round(med["new"] / med["base"], 2),
            "load_average": [round(x, 2) for x in os.getloadavg()]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("rate")
    r.add_argument("--source", default="documents", choices=("documents", "corpus"))
    r.add_argument("--profile", type=int, default=0, help="print the N top cProfile rows (stderr)")
    r.add_argument("--cold", action="store_true", help="time the unit registry's start-up too")
    r.add_argument("--passes", type=int, default=1, help="passes over the rules (memos emptied before each)")
    d = sub.add_parser("dump")
    d.add_argument("--out", type=Path, required=True)
    c = sub.add_parser("compare")
    c.add_argument("--base", type=Path, required=True)
    c.add_argument("--source", default="documents", choices=("documents", "corpus"))
    c.add_argument("--rounds", type=int, default=4)
    c.add_argument("--cold", action="store_true", help="time the unit registry's start-up too")
    c.add_argument("--passes", type=int, default=1, help="passes per run (memos emptied before each)")
    a = ap.parse_args()
    if a.cmd == "rate":
        print(json.dumps(rate(a.source, a.profile, a.cold, a.passes)))
    elif a.cmd == "dump":
        print(json.dumps({"records": dump(a.out), "out": str(a.out)}))
    else:
        print(json.dumps(compare(a.base.resolve(), a.source, a.rounds, a.cold, a.passes)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
