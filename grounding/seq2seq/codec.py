"""Spec <-> token sequence (see `grounding.seq2seq.vocab` for the format).

`encode_spec` serialises a gold spec against the pointers of its text (None when the gold
needs a substance or number the text does not yield, or a step/zone outside the lexicon);
`decode_tokens` turns any token list back into a Spec, leniently: a missing header field
takes the first value of its vocabulary, and an ill-formed predicate is kept as text (it then
fails validation; that is what the unconstrained ablation measures).
"""

from __future__ import annotations

import re
from typing import Callable, Sequence

from grounding.hybrid import ordered_substances
from grounding.seq2seq.pointers import Pointers
from grounding.seq2seq.vocab import (
    BOS,
    CLASSES,
    EOS,
    INTERVENTIONS,
    PAD,
    SEVERITIES,
    TAGS,
    TYPES,
    Vocab,
    default_vocab,
    entity_token,
    num_token,
    sub_token,
)
from ir.enums import ActionTag, ConstraintType, Intervention, Severity
from ir.predicate import parse, to_text
from ir.predicate.printer import format_number
from ir.spec import Spec

_LEX = re.compile(r"""
    (?P<contains>contains\((?P<c_role>\w+),\s*'(?P<c_sub>[^']*)'\))
  | (?P<done>done\('(?P<d_step>[^']*)'\))
  | (?P<zone>in_zone\((?P<z_ent>\w+),\s*'(?P<z_zone>[^']*)'\))
  | (?P<air>air_ppm\('(?P<a_sub>[^']*)'\))
  | (?P<str>'(?P<s_val>[^']*)')
  | (?P<num>\d+(?:\.\d+)?(?:[eE][+-]?\d+)?)
  | (?P<word>[a-z_][a-z0-9_]*(?:\.[a-z_][a-z0-9_]*)?)
  | (?P<op><=|>=|==|!=|[<>+\-*/()])
  | (?P<ws>\s+)
""", re.VERBOSE)
_OPERAND_BEFORE = frozenset({None, "(", "not", "and", "or", "implies", "<", "<=", ">", ">=", "==", "!=",
                             "+", "-", "*", "/"})


class Untokenisable(ValueError):
    """The gold spec cannot be written in the closed vocabulary for this text."""


def _sub(sid: str, ptr: Pointers, vocab: Vocab) -> str:
    k = ptr.sub_index(sid)
    if k is not None:
        return sub_token(k)
    if sid.startswith("class:") and vocab.has("CLASS:" + sid[6:]):
        return "CLASS:" + sid[6:]
    raise Untokenisable(f"substance {sid} is not found in the text")


def _air(m: re.Match[str], ptr: Pointers, vocab: Vocab) -> list[str]:
    sid = m.group("a_sub")
    if sid.startswith("class:"):
        raise Untokenisable("air_ppm of a class")
    return ["air_ppm", _sub(sid, ptr, vocab)]


_Lexeme = Callable[["re.Match[str]", Pointers, Vocab], list[str]]
_LEXEMES: dict[str, _Lexeme] = {
    "contains": lambda m, ptr, v: ["contains", entity_token(m.group("c_role")), _sub(m.group("c_sub"), ptr, v)],
    "done": lambda m, ptr, v: ["done", _need(v, "STEP:" + m.group("d_step"))],
    "zone": lambda m, ptr, v: ["in_zone", _need(v, entity_token(m.group("z_ent"))), _need(v, "ZONE:" + m.group("z_zone"))],
    "air": _air,
    "str": lambda m, ptr, v: [_need(v, "VAL:" + m.group("s_val"))],
    "ws": lambda m, ptr, v: [],
}
"""Tokens of each lexeme kind but numbers (which may absorb a unary minus) and plain words/operators."""


def _number(value: float, out: list[str], ptr: Pointers) -> None:
    """Append the pointer of a number; a unary minus just before it is folded into the pointer
    when the text holds the negative number (the pointer carries the sign)."""
    prev_unary = len(out) >= 1 and out[-1] == "-" and (out[-2] if len(out) >= 2 else None) in _OPERAND_BEFORE
    k = ptr.num_index(-value) if prev_unary else None
    if k is not None:
        out[-1] = num_token(k)
        return
    k = ptr.num_index(value)
    if k is None:
        raise Untokenisable(f"number {value} is not found in the text")
    out.append(num_token(k))


def predicate_tokens(predicate: str, ptr: Pointers, vocab: Vocab | None = None) -> list[str]:
    """Tokens of the canonical form of `predicate` (raises Untokenisable / PredicateError)."""
    vocab = vocab or default_vocab()
    text = to_text(parse(predicate))
    out: list[str] = []
    pos = 0
    while pos < len(text):
        m = _LEX.match(text, pos)
        if m is None or m.lastgroup is None:  # every alternative of _LEX is a named group
            raise Untokenisable(f"cannot lex {text[pos:pos + 20]!r}")
        pos = m.end()
        kind = m.lastgroup  # the outermost named group of the alternative that matched
        if kind == "num":
            _number(float(m.group("num")), out, ptr)
        elif kind in _LEXEMES:
            out += _LEXEMES[kind](m, ptr, vocab)
        else:
            out.append(_need(vocab, m.group(kind)))
    return out


def _need(vocab: Vocab, token: str) -> str:
    if not vocab.has(token):
        raise Untokenisable(f"token {token!r} is outside the vocabulary")
    return token


def header_tokens(spec: Spec) -> list[str]:
    tags = sorted({ActionTag(t) for t in spec.scope}, key=list(ActionTag).index)
    return ([f"TYPE:{ConstraintType(spec.constraint_type).value}"] + [f"TAG:{t.value}" for t in tags]
            + [f"SEV:{Severity(spec.severity).value}", f"INT:{Intervention(spec.intervention).value}"])


def encode_spec(spec: Spec, ptr: Pointers, vocab: Vocab | None = None) -> list[str]:
    """<bos> header predicate <eos> (raises Untokenisable)."""
    return [BOS] + header_tokens(spec) + predicate_tokens(spec.predicate, ptr, vocab) + [EOS]


# ------------------------------------------------------------------------------ decoding

def predicate_text(tokens: Sequence[str], ptr: Pointers) -> str:
    """The predicate text of predicate tokens (not necessarily well-formed)."""
    parts: list[str] = []
    toks = list(tokens)
    i = 0

    def sub(tok: str) -> str:
        if tok.startswith("SUB_"):
            k = int(tok[4:])
            return ptr.substances[k].id if k < len(ptr.substances) else "?"
        if tok.startswith("CLASS:"):
            return "class:" + tok[6:]
        return "?"

    def arg(j: int) -> str:
        return toks[j] if j < len(toks) else "?"

    while i < len(toks):
        t = toks[i]
        if t == "contains":
            parts.append(f"contains({arg(i + 1).lstrip('@')}, '{sub(arg(i + 2))}')")
            i += 3
            continue
        if t == "done":
            parts.append(f"done('{arg(i + 1).split(':', 1)[-1]}')")
            i += 2
            continue
        if t == "in_zone":
            parts.append(f"in_zone({arg(i + 1).lstrip('@')}, '{arg(i + 2).split(':', 1)[-1]}')")
            i += 3
            continue
        if t == "air_ppm":
            parts.append(f"air_ppm('{sub(arg(i + 1))}')")
            i += 2
            continue
        if t.startswith("NUM_"):
            k = int(t[4:])
            parts.append(format_number(ptr.numbers[k].value) if k < len(ptr.numbers) else "?")
        elif t.startswith("VAL:"):
            parts.append(f"'{t[4:]}'")
        elif t.startswith(("STEP:", "ZONE:")):
            parts.append(f"'{t.split(':', 1)[1]}'")
        elif t.startswith("SUB_") or t.startswith("CLASS:"):
            parts.append(f"'{sub(t)}'")
        elif t.startswith("@"):
            parts.append(t[1:])
        else:
            parts.append(t)
        i += 1
    return " ".join(parts)


def _first(tokens: Sequence[str], family: tuple[str, ...]) -> str:
    return next((t for t in tokens if t in family), family[0])


def _predicate_and_substances(body: list[str], ptr: Pointers) -> tuple[str, list[str]]:
    """The predicate text of the body tokens (canonical when it parses) and its substance ids
    in order of mention; an ill-formed prediction keeps its raw text and the ids it points at."""
    predicate = predicate_text(body, ptr)
    try:
        expr = parse(predicate)
        return to_text(expr), ordered_substances(expr)
    except Exception:  # noqa: BLE001 - any parse failure keeps the raw text (it fails validation later)
        subs = list(dict.fromkeys(
            ptr.substances[int(t[4:])].id if t.startswith("SUB_") and int(t[4:]) < len(ptr.substances)
            else "class:" + t[6:] for t in body if t.startswith("SUB_") or t in CLASSES))
        return predicate, [s for s in subs if s]


def decode_tokens(tokens: Sequence[str], ptr: Pointers, text: str, id: str) -> Spec:
    """A Spec from a generated token list (<bos>/<eos> optional)."""
    toks = [t for t in tokens if t not in (BOS, PAD)]
    if EOS in toks:
        toks = toks[:toks.index(EOS)]
    header = set(TYPES + TAGS + SEVERITIES + INTERVENTIONS)
    ctype = _first(toks, TYPES)[5:]
    tags = [t[4:] for t in dict.fromkeys(toks) if t in TAGS] or [TAGS[0][4:]]
    sev = _first(toks, SEVERITIES)[4:]
    intv = _first(toks, INTERVENTIONS)[4:]
    predicate, subs = _predicate_and_substances([t for t in toks if t not in header], ptr)
    return Spec(id=id, text=text, constraint_type=ConstraintType(ctype), substances=subs,
                scope=[ActionTag(t) for t in tags], predicate=predicate or "true", severity=Severity(sev),
                intervention=Intervention(intv))
