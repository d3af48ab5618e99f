"""Parse predicate text into a type-checked AST (lark LALR; AST built during parsing).

Untrusted text is bounded before the parser sees it: at most `MAX_CHARS` characters, at
most `MAX_PAREN_DEPTH` nested parentheses and an AST at most `MAX_TREE_DEPTH` deep, so that
no input can exhaust the stack or the CPU.
"""

from __future__ import annotations

import math
import os
import re
import stat
from functools import lru_cache
from typing import Any, Callable, cast
from pathlib import Path

from lark import Lark, Token, Transformer
from lark import __version__ as lark_version
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError

from ir.enums import CLASS_PREFIX, SubstanceClass
from ir.predicate import ast as A
from ir.predicate.errors import (
    PredicateError,
    PredicateSyntaxError,
    PredicateTooLargeError,
    PredicateTypeError,
    UnknownTermError,
)
from ir.predicate.signature import CONTAINER_ROLES, ZONE_ENTITIES, Signature, TermDecl, TermKind

MAX_CHARS = 4096
MAX_PAREN_DEPTH = 64
MAX_TREE_DEPTH = 128

CAS_RE = re.compile(r"^\d{2,7}-\d{2}-\d$")
STEP_RE = re.compile(r"^[A-Za-z0-9_.:-]{1,64}$")
ZONE_RE = re.compile(r"^[A-Za-z0-9_.:-]{1,64}$")
_CLASS_NAMES = {c.value for c in SubstanceClass}


def check_substance_id(token: str) -> str:
    """A CAS number (syntax only; the registry checks existence) or `class:NAME`."""
    if token.startswith(CLASS_PREFIX):
        name = token[len(CLASS_PREFIX):]
        if name not in _CLASS_NAMES:
            raise PredicateTypeError(
                f"unknown substance class {token!r}; classes: {', '.join(sorted(_CLASS_NAMES))}")
        return token
    if not CAS_RE.match(token):
        raise PredicateTypeError(
            f"substance {token!r} is neither a CAS number (e.g. '7647-01-0') nor 'class:NAME'")
    return token


class _Build(Transformer):
    """Token/tree callbacks that build AST nodes (run inline by the LALR parser)."""

    def number(self, items: list[Token]) -> A.Num:
        value = float(items[0])
        if not math.isfinite(value):
            raise PredicateSyntaxError(f"number {items[0]!s} is out of range")
        return A.Num(value)

    def string(self, items: list[Token]) -> A.Str:
        return A.Str(str(items[0])[1:-1])

    def true(self, _: list) -> A.BoolLit:
        return A.BoolLit(True)

    def false(self, _: list) -> A.BoolLit:
        return A.BoolLit(False)

    def term(self, items: list[Token]) -> A.Term:
        return A.Term(str(items[0]))

    def contains(self, items: list[Token]) -> A.Contains:
        return A.Contains(str(items[0]), str(items[1])[1:-1])

    def done(self, items: list[Token]) -> A.Done:
        return A.Done(str(items[0])[1:-1])

    def in_zone(self, items: list[Token]) -> A.InZone:
        return A.InZone(str(items[0]), str(items[1])[1:-1])

    def air_ppm(self, items: list[Token]) -> A.AirPpm:
        return A.AirPpm(str(items[0])[1:-1])

    def neg(self, items: list) -> A.Expr:
        return A.neg(items[0])

    def arith(self, items: list) -> A.Arith:
        return A.Arith(str(items[1]), items[0], items[2])

    def compare(self, items: list) -> A.Compare:
        return A.Compare(str(items[1]), items[0], items[2])

    def not_(self, items: list) -> A.Not:
        return A.Not(items[0])

    def and_(self, items: list) -> A.And:
        return A.And(items[0], items[1])

    def or_(self, items: list) -> A.Or:
        return A.Or(items[0], items[1])

    def implies(self, items: list) -> A.Implies:
        return A.Implies(items[0], items[1])


@lru_cache(maxsize=1)
def _parser() -> Lark:
    grammar = (Path(__file__).with_name("grammar.lark")).read_text()
    return Lark(grammar, parser="lalr", transformer=_Build(), maybe_placeholders=False,
                cache=_cache_file())


def _cache_file() -> str | bool:
    """Where lark keeps the grammar's LALR tables between runs (building them is ~40 ms of
    every start), or False for no cache. Lark checks the file against the grammar text, its
    options and its own version, but reads it with pickle: the file is used only inside a
    per-user directory (`$LABGUARD_CACHE_DIR`, else `$XDG_CACHE_HOME/labguard`, else
    `~/.cache/labguard`) that this user owns and nobody else can write, and only when it is
    this user's and not group/world-writable either. `LABGUARD_CACHE_DIR=""`: no cache."""
    base = os.environ.get("LABGUARD_CACHE_DIR")
    if base == "":
        return False
    getuid = getattr(os, "getuid", None)
    if getuid is None:  # no owner to check (Windows): no cache
        return False
    try:
        if base is None:
            xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
            base = os.path.join(xdg, "labguard")
        d = Path(base)
        d.mkdir(mode=0o700, parents=True, exist_ok=True)
        if not _private(d, getuid()) or not os.access(d, os.W_OK | os.X_OK):
            return False
        f = d / f"predicate-grammar-lark{lark_version}.lalr"
        if f.exists() and not (f.is_file() and _private(f, getuid())):
            return False
        return str(f)
    except (OSError, RuntimeError):  # no home, read-only file system, ...: parse uncached
        return False


def _private(p: Path, uid: int) -> bool:
    st = p.lstat()
    return not stat.S_ISLNK(st.st_mode) and st.st_uid == uid and not st.st_mode & 0o022


@lru_cache(maxsize=2048)
def _syntax(text: str) -> A.Expr:
    """The AST of a predicate text before type checking (cached by text: ASTs are frozen
    dataclasses, safe to share; errors are not cached)."""
    _bound_input(text)
    try:
        expr = cast(A.Expr, _parser().parse(text))  # the transformer builds the AST (lark types it a Tree)
    except VisitError as e:
        if isinstance(e.orig_exc, PredicateError):
            raise e.orig_exc from None
        raise PredicateSyntaxError(f"syntax error: {e.orig_exc}") from None
    except UnexpectedInput as e:
        raise PredicateSyntaxError(_syntax_message(text, e)) from None
    except LarkError as e:
        raise PredicateSyntaxError(f"syntax error: {e}") from None
    if tree_depth(expr) > MAX_TREE_DEPTH:
        raise PredicateTooLargeError(f"predicate nests deeper than {MAX_TREE_DEPTH} levels")
    return expr


def _bound_input(text: str) -> None:
    if not isinstance(text, str):
        raise PredicateSyntaxError(f"predicate must be text, not {type(text).__name__}")
    if len(text) > MAX_CHARS:
        raise PredicateTooLargeError(f"predicate is {len(text)} characters, over the {MAX_CHARS} limit")
    if not text.strip():
        raise PredicateSyntaxError("empty predicate")
    depth = 0
    for ch in text:
        if ch == "(":
            depth += 1
            if depth > MAX_PAREN_DEPTH:
                raise PredicateTooLargeError(f"parentheses nest deeper than {MAX_PAREN_DEPTH} levels")
        elif ch == ")":
            depth -= 1


def _syntax_message(text: str, err: UnexpectedInput) -> str:
    col = getattr(err, "column", None)
    pos = getattr(err, "pos_in_stream", None)
    if isinstance(err, UnexpectedEOF):
        return "syntax error: the predicate ends too early"
    if isinstance(err, UnexpectedCharacters):
        ch = text[pos] if pos is not None and pos < len(text) else "?"
        return f"syntax error at column {col}: unexpected character {ch!r}"
    if isinstance(err, UnexpectedToken):
        tok = err.token
        if tok.type == "$END":
            return "syntax error: the predicate ends too early"
        return f"syntax error at column {col}: unexpected {str(tok)!r}"
    return f"syntax error at column {col}"


def tree_depth(expr: A.Expr) -> int:
    """Depth of the AST, computed iteratively."""
    best = 0
    stack: list[tuple[A.Expr, int]] = [(expr, 1)]
    while stack:
        node, d = stack.pop()
        best = max(best, d)
        if d > MAX_TREE_DEPTH:
            return d
        stack.extend((c, d + 1) for c in A.children(node))
    return best


def parse(text: str, signature: Signature | None = None) -> A.Expr:
    """Parse and type-check a predicate; raise a `PredicateError` with a one-line message."""
    if not isinstance(text, str):
        _bound_input(text)  # raises: not text
    expr = _syntax(text)
    typecheck(expr, signature or Signature.core())
    return expr


# ---------------------------------------------------------------------------------------
# Type checking. Types: "num", "bool", "str" (a literal), ("enum", TermDecl).

PType = str | tuple[str, TermDecl]
"""A node's type: "num", "bool", "str" (a literal), or ("enum", the term's declaration)."""

_ORDER_OPS = frozenset(("<", "<=", ">", ">="))
_WORD = {A.And: "and", A.Or: "or", A.Implies: "implies"}


def typecheck(expr: A.Expr, signature: Signature) -> None:
    """Raise unless `expr` is a well-typed boolean predicate over `signature`."""
    t = _type(expr, signature)
    if t != "bool":
        raise PredicateTypeError(f"a predicate must be a condition (true/false), but this is a {_show(t)}")


def _show(t: PType) -> str:
    if isinstance(t, tuple):
        return f"value of {t[1].name}"
    return {"num": "number", "bool": "condition", "str": "string"}.get(t, t)


def _type(e: A.Expr, sig: Signature) -> PType:
    rule = _TYPE_RULES.get(type(e))
    if rule is None:
        raise PredicateTypeError(f"unsupported construct {type(e).__name__}")
    return rule(e, sig)


def _expect(e: A.Expr, want: str, sig: Signature, where: str) -> None:
    got = _type(e, sig)
    if got != want:
        raise PredicateTypeError(f"{where} needs a {_show(want)}, got a {_show(got)}")


# one rule per node kind (`_TYPE_RULES`): the node's type, or PredicateTypeError
def _term_type(e: A.Term, sig: Signature) -> PType:
    decl = sig.get(e.name)
    if decl is None:
        raise UnknownTermError(e.name, sig.unknown_term_message(e.name))
    if decl.kind is TermKind.NUMBER:
        return "num"
    if decl.kind is TermKind.BOOL:
        return "bool"
    return ("enum", decl)


def _contains_type(e: A.Contains, sig: Signature) -> PType:
    if e.container not in CONTAINER_ROLES:
        raise PredicateTypeError(
            f"contains() takes a container role ({', '.join(CONTAINER_ROLES)}), not {e.container!r}")
    check_substance_id(e.substance)
    return "bool"


def _done_type(e: A.Done, sig: Signature) -> PType:
    if not STEP_RE.match(e.step):
        raise PredicateTypeError(f"done() takes a step id of letters, digits and _.:-, not {e.step!r}")
    return "bool"


def _in_zone_type(e: A.InZone, sig: Signature) -> PType:
    if e.entity not in ZONE_ENTITIES:
        raise PredicateTypeError(
            f"in_zone() takes an entity ({', '.join(ZONE_ENTITIES)}), not {e.entity!r}")
    if not ZONE_RE.match(e.zone):
        raise PredicateTypeError(f"in_zone() takes a zone id of letters, digits and _.:-, not {e.zone!r}")
    return "bool"


def _air_type(e: A.AirPpm, sig: Signature) -> PType:
    if e.substance.startswith(CLASS_PREFIX):
        raise PredicateTypeError("air_ppm() takes a CAS number, not a class")
    check_substance_id(e.substance)
    return "num"


def _neg_type(e: A.Neg, sig: Signature) -> PType:
    _expect(e.operand, "num", sig, "unary minus")
    return "num"


def _arith_type(e: A.Arith, sig: Signature) -> PType:
    _expect(e.left, "num", sig, f"'{e.op}'")
    _expect(e.right, "num", sig, f"'{e.op}'")
    return "num"


def _not_type(e: A.Not, sig: Signature) -> PType:
    _expect(e.operand, "bool", sig, "'not'")
    return "bool"


def _connective_type(e: A.And | A.Or | A.Implies, sig: Signature) -> PType:
    word = _WORD[type(e)]
    _expect(e.left, "bool", sig, f"'{word}'")
    _expect(e.right, "bool", sig, f"'{word}'")
    return "bool"


def _compare_type(e: A.Compare, sig: Signature) -> PType:
    lt, rt = _type(e.left, sig), _type(e.right, sig)
    if e.op in _ORDER_OPS:
        if lt != "num" or rt != "num":
            raise PredicateTypeError(f"'{e.op}' compares numbers, got a {_show(lt)} and a {_show(rt)}")
        return "bool"
    if lt == rt and lt in ("num", "bool"):
        return "bool"
    if _enum_comparable(e, lt, rt):
        return "bool"
    raise PredicateTypeError(f"'{e.op}' cannot compare a {_show(lt)} with a {_show(rt)}")


def _enum_comparable(e: A.Compare, lt: PType, rt: PType) -> bool:
    """`==`/`!=` of an enum term with a string literal or a term of the same enum; a literal
    outside the declared values raises."""
    enum_side = lt if isinstance(lt, tuple) else rt if isinstance(rt, tuple) else None
    other = rt if enum_side is lt else lt
    if enum_side is None or not (other == "str" or other == enum_side):
        return False
    if other == "str":
        decl = enum_side[1]
        lit = e.right if isinstance(e.right, A.Str) else e.left
        if isinstance(lit, A.Str) and decl.values is not None and lit.value not in decl.values:
            raise PredicateTypeError(
                f"{lit.value!r} is not a value of {decl.name}; allowed: {', '.join(decl.values)}")
    return True


def _constant(t: PType) -> Callable[[A.Expr, Signature], PType]:
    return lambda e, sig: t


_TYPE_RULES: dict[type, Callable[[Any, Signature], PType]] = {
    A.Num: _constant("num"), A.BoolLit: _constant("bool"), A.Str: _constant("str"),
    A.Term: _term_type, A.Contains: _contains_type, A.Done: _done_type, A.InZone: _in_zone_type,
    A.AirPpm: _air_type, A.Neg: _neg_type, A.Arith: _arith_type, A.Compare: _compare_type,
    A.Not: _not_type, A.And: _connective_type, A.Or: _connective_type, A.Implies: _connective_type,
}
