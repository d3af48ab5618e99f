"""Grammar-constrained decoding: a prefix automaton over the seq2seq token format.

At every step `allowed(state)` is the set of tokens that keep the prefix completable to a
spec that `ir.spec.validate_spec` accepts:

- header: one TYPE, then tags in strictly increasing `ActionTag` order (at least one), SEV, INT;
- predicate (a typed sub-language of SPEC.md's grammar, which every canonical gold form of the
  corpus uses): boolean operands are `not`* followed by a bool term, `true`/`false`, an atom
  (`contains ROLE SUB`, `done STEP`, `in_zone ENT ZONE`), `ENUMTERM ==|!= VALUE` (a value of
  that term), a parenthesised boolean, or a comparison `X op X` of numeric sums X (numeric
  terms, NUM_k pointers, `air_ppm SUB`, unary and binary `+ - * /`, parentheses); boolean
  operands join with `and`/`or`/`implies`. SUB_k exists only for substances found in the text,
  NUM_k only for numbers found; `air_ppm` takes a CAS, never a class;
- `<eos>` only when the prefix is a complete predicate with every parenthesis closed and at
  least one feature the constraint type must read (`ir.type_fit.TYPE_FEATURES`).

The length budget is part of the state's meaning: `completion_length(state)` is the length of
a fixed completion policy's path to `<eos>`, and a token is allowed only when that length from
the next state still fits the remaining budget; so decoding under any scores terminates
within `max_len` with a valid spec (property-tested under random logits).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from grounding.seq2seq.vocab import (
    ARITH_OPS,
    BOOL_OPS,
    CLASSES,
    ENTITIES,
    EOS,
    INTERVENTIONS,
    LITERALS,
    ROLES,
    SEVERITIES,
    STEPS,
    TAGS,
    TYPES,
    ZONES,
    Vocab,
    default_vocab,
    num_token,
    sub_token,
    term_names,
)
from ir.enums import ConstraintType
from ir.predicate.signature import Signature, TermKind
from ir.type_fit import AIR, CONTAINS, DONE, IN_ZONE, TYPE_FEATURES

MAX_DEPTH = 6  # open parentheses
ORDER_OPS = ("<", "<=", ">", ">=")
EQ_OPS = ("==", "!=")
_SLACK = 12  # an upper bound on how much one token can lengthen the completion

# phases
HEAD_TYPE, HEAD_TAGS, HEAD_SEV, HEAD_INT, PRED, DONE_PHASE = range(6)
_PHASE_TOKENS: dict[int, tuple[str, ...]] = {HEAD_TYPE: TYPES, HEAD_SEV: SEVERITIES, HEAD_INT: INTERVENTIONS,
                                            DONE_PHASE: ()}
"""What may come next in the fixed phases (the tags' phase and the predicate depend on the state)."""


@dataclass(frozen=True)
class Context:
    """What the pointer tokens of one rule text can refer to."""

    n_subs: int = 0
    sub_is_cas: tuple[bool, ...] = ()
    n_nums: int = 0

    @property
    def cas_subs(self) -> tuple[int, ...]:
        return tuple(k for k, c in enumerate(self.sub_is_cas[:self.n_subs]) if c)


@dataclass(frozen=True)
class State:
    phase: int = HEAD_TYPE
    ctype: str | None = None
    last_tag: int = -1
    frames: tuple[tuple[str, str | None], ...] = (("B", None),)  # (B|N, comparison side None|L|R)
    operand: bool = True  # expecting an operand (else an operator)
    pending: tuple[str, ...] = ()  # a multi-token atom in progress
    feats: frozenset[str] = frozenset()

    @property
    def top(self) -> tuple[str, str | None]:
        return self.frames[-1]


@dataclass(frozen=True)
class _Tables:
    vocab: Vocab
    bool_terms: tuple[str, ...]
    num_terms: tuple[str, ...]
    enum_terms: tuple[str, ...]
    quantity: dict[str, str]
    enum_values: dict[str, tuple[str, ...]]
    fitting: dict[str, tuple[str, ...]]  # ctype -> first tokens of fitting atoms, cheapest first


@lru_cache(maxsize=4)
def tables(vocab: Vocab | None = None) -> _Tables:
    vocab = vocab or default_vocab()
    sig = Signature.core()
    quantity = {d.name: d.quantity.value for d in sig.decls.values()}
    enum_values = {d.name: tuple(f"VAL:{v}" for v in d.values or () if vocab.has(f"VAL:{v}"))
                   for d in sig.decls.values() if d.kind is TermKind.ENUM}
    bools, nums, enums = term_names(TermKind.BOOL), term_names(TermKind.NUMBER), term_names(TermKind.ENUM)
    fitting = {ct.value: _fitting_atoms(TYPE_FEATURES[ct], bools, nums, enums, quantity) for ct in ConstraintType}
    return _Tables(vocab, bools, nums, enums, quantity, enum_values, fitting)


def _fitting_atoms(need: frozenset[str], bools: tuple[str, ...], nums: tuple[str, ...], enums: tuple[str, ...],
                   quantity: dict[str, str]) -> tuple[str, ...]:
    """First tokens of the atoms that carry a feature the type needs, cheapest first: flags,
    done, enumerations, contains, in_zone, numbers, air_ppm (usable only with a CAS pointer)."""
    def terms(names: tuple[str, ...]) -> list[str]:
        return [t for t in names if quantity[t] in need]

    def atom(feature: str, token: str) -> list[str]:
        return [token] if feature in need else []

    return tuple(terms(bools) + atom(DONE, "done") + terms(enums) + atom(CONTAINS, "contains")
                 + atom(IN_ZONE, "in_zone") + terms(nums) + atom(AIR, "air_ppm"))


class Automaton:
    """The prefix automaton for one rule text (its pointer context)."""

    def __init__(self, ctx: Context, vocab: Vocab | None = None) -> None:
        self.ctx = ctx
        self.t = tables(vocab)
        self.vocab = self.t.vocab
        self.subs = tuple(sub_token(k) for k in range(ctx.n_subs)) + CLASSES
        self.cas_subs = tuple(sub_token(k) for k in ctx.cas_subs)
        self.nums = tuple(num_token(k) for k in range(ctx.n_nums))
        self._mask_cache: dict[tuple[str, ...], np.ndarray] = {}

    # ------------------------------------------------------------------ allowed sets
    def allowed_tokens(self, s: State) -> tuple[str, ...]:
        """Tokens that are grammatical next (before the length budget)."""
        if s.phase == HEAD_TAGS:
            return TAGS[s.last_tag + 1:] + (SEVERITIES if s.last_tag >= 0 else ())
        if s.phase != PRED:
            return _PHASE_TOKENS[s.phase]
        if s.pending:
            return self._pending_tokens(s.pending)
        if s.operand:
            return self._operand_tokens(s)
        return self._operator_tokens(s)

    def _operand_tokens(self, s: State) -> tuple[str, ...]:
        """An operand starts: a boolean atom (in a boolean slot) or a numeric one."""
        kind, side = s.top
        opening = ("(",) if len(s.frames) <= MAX_DEPTH else ()
        numeric = self.t.num_terms + self.nums + (("air_ppm",) if self.cas_subs else ()) + ("-",)
        if kind == "B" and side is None:
            return (("not",) + opening + self.t.bool_terms + LITERALS
                    + ("contains", "done", "in_zone") + self.t.enum_terms + numeric)
        return numeric + opening

    def _operator_tokens(self, s: State) -> tuple[str, ...]:
        """After an operand: arithmetic, a comparison, a connective, a closing paren or <eos>."""
        kind, side = s.top
        if kind == "N":
            return ARITH_OPS + (")",)
        if side == "L":
            return ARITH_OPS + ORDER_OPS + EQ_OPS
        after = BOOL_OPS + ((")",) if len(s.frames) > 1 else ()) + ((EOS,) if len(s.frames) == 1 and self.fits(s) else ())
        return (ARITH_OPS + after) if side == "R" else after

    def _pending_tokens(self, pending: tuple[str, ...]) -> tuple[str, ...]:
        head = pending[0]
        if head == "c_role":
            return ROLES
        if head == "c_sub":
            return self.subs
        if head == "step":
            return STEPS
        if head == "z_ent":
            return ENTITIES
        if head == "z_zone":
            return ZONES
        if head == "air":
            return self.cas_subs
        if head == "e_op":
            return EQ_OPS
        return self.t.enum_values[pending[1]]  # e_val

    def fits(self, s: State) -> bool:
        return s.ctype is not None and bool(s.feats & TYPE_FEATURES[ConstraintType(s.ctype)])

    # ------------------------------------------------------------------ transitions
    def step(self, s: State, tok: str) -> State:
        """The state after `tok` (ValueError when `tok` is not allowed)."""
        if tok not in self.allowed_tokens(s):
            raise ValueError(f"token {tok!r} is not allowed here")
        if s.phase == HEAD_TYPE:
            return replace(s, phase=HEAD_TAGS, ctype=tok[5:])
        if s.phase == HEAD_TAGS:
            if tok in SEVERITIES:
                return replace(s, phase=HEAD_INT)
            return replace(s, last_tag=TAGS.index(tok))
        if s.phase == HEAD_INT:
            return replace(s, phase=PRED)
        if s.pending:
            return self._step_pending(s, tok)
        kind, side = s.top
        if s.operand:
            if kind == "B" and side is None:
                return self._bool_operand(s, tok)
            return self._num_operand(s, tok)
        if tok in ARITH_OPS:
            return replace(s, operand=True)
        if kind == "N":  # ')'
            return replace(s, frames=s.frames[:-1], operand=False)
        if side == "L":  # a comparison operator
            return replace(s, frames=s.frames[:-1] + (("B", "R"),), operand=True)
        s = replace(s, frames=s.frames[:-1] + (("B", None),))
        if tok == EOS:
            return replace(s, phase=DONE_PHASE)
        if tok == ")":
            return replace(s, frames=s.frames[:-1], operand=False)
        return replace(s, operand=True)  # and / or / implies

    def _bool_operand(self, s: State, tok: str) -> State:
        if tok == "not":
            return s
        if tok == "(":
            return replace(s, frames=s.frames + (("B", None),))
        if tok in LITERALS:
            return replace(s, operand=False)
        if tok in self.t.bool_terms:
            return replace(s, operand=False, feats=s.feats | {self.t.quantity[tok]})
        if tok == "contains":
            return replace(s, pending=("c_role",))
        if tok == "done":
            return replace(s, pending=("step",))
        if tok == "in_zone":
            return replace(s, pending=("z_ent",))
        if tok in self.t.enum_terms:
            return replace(s, pending=("e_op", tok), feats=s.feats | {self.t.quantity[tok]})
        return self._num_operand(replace(s, frames=s.frames[:-1] + (("B", "L"),)), tok)

    def _num_operand(self, s: State, tok: str) -> State:
        if tok == "-":
            return s
        if tok == "(":
            return replace(s, frames=s.frames + (("N", None),))
        if tok == "air_ppm":
            return replace(s, pending=("air",))
        if tok in self.t.quantity:
            return replace(s, operand=False, feats=s.feats | {self.t.quantity[tok]})
        return replace(s, operand=False)  # NUM_k

    def _step_pending(self, s: State, tok: str) -> State:
        head = s.pending[0]
        if head == "c_role":
            return replace(s, pending=("c_sub",))
        if head == "c_sub":
            return replace(s, pending=(), operand=False, feats=s.feats | {CONTAINS})
        if head == "step":
            return replace(s, pending=(), operand=False, feats=s.feats | {DONE})
        if head == "z_ent":
            return replace(s, pending=("z_zone",))
        if head == "z_zone":
            return replace(s, pending=(), operand=False, feats=s.feats | {IN_ZONE})
        if head == "air":
            return replace(s, pending=(), operand=False, feats=s.feats | {AIR})
        if head == "e_op":
            return replace(s, pending=("e_val", s.pending[1]))
        return replace(s, pending=(), operand=False)  # e_val

    # ------------------------------------------------------------------ completion policy
    def completion_token(self, s: State) -> str:
        """The next token of a fixed shortest-ish completion (always an allowed token)."""
        if s.phase == HEAD_TAGS:
            return SEVERITIES[0] if s.last_tag >= 0 else TAGS[0]
        if s.phase in (HEAD_TYPE, HEAD_SEV, HEAD_INT):
            return _PHASE_TOKENS[s.phase][0]
        if s.pending:
            head = s.pending[0]
            return {"c_role": "@dest", "z_ent": "@ee"}.get(head) or self._pending_tokens(s.pending)[0]
        if s.operand:
            return self._operand_completion(s)
        kind, side = s.top
        if kind == "N":
            return ")"
        if side == "L":
            return "<="
        if len(s.frames) > 1:
            return ")"
        return EOS if self.fits(s) else "and"

    def _operand_completion(self, s: State) -> str:
        """A boolean slot: a fitting atom until the type is covered, then `true`; a numeric
        slot: the first number pointer, else a fitting numeric term, else dest.volume_ml."""
        kind, side = s.top
        if kind == "B" and side is None:
            return self._fitting_start(s) if not self.fits(s) else "true"
        if self.nums:
            return self.nums[0]
        need = TYPE_FEATURES[ConstraintType(s.ctype)] if s.ctype else frozenset()
        fit = [t for t in self.t.num_terms if self.t.quantity[t] in need]
        return fit[0] if fit and not self.fits(s) else "dest.volume_ml"

    def _fitting_start(self, s: State) -> str:
        for tok in self.t.fitting[s.ctype or ConstraintType.CHEMICAL_INCOMPATIBILITY.value]:
            if tok != "air_ppm" or self.cas_subs:
                return tok
        raise AssertionError(f"no fitting atom for {s.ctype}")  # every type has a term or an atom

    def completion_length(self, s: State, limit: int = 64) -> int:
        """Tokens the completion policy needs from `s` to <eos> inclusive."""
        n = 0
        while s.phase != DONE_PHASE:
            s = self.step(s, self.completion_token(s))
            n += 1
            if n > limit:
                raise AssertionError("completion policy does not terminate")
        return n

    # ------------------------------------------------------------------ masks
    def mask(self, s: State, remaining: int) -> np.ndarray:
        """Boolean mask over the vocabulary of the tokens allowed with `remaining` tokens left."""
        toks = self.allowed_tokens(s)
        if self.completion_length(s) + _SLACK < remaining:
            key = toks
            m = self._mask_cache.get(key)
            if m is None:
                m = np.zeros(len(self.vocab), dtype=bool)
                m[self.vocab.ids(list(toks))] = True
                self._mask_cache[key] = m
            return m
        m = np.zeros(len(self.vocab), dtype=bool)
        for tok in toks:
            nxt = self.step(s, tok)
            if nxt.phase == DONE_PHASE or self.completion_length(nxt) <= remaining - 1:
                m[self.vocab.id(tok)] = True
        return m


def constrained_decode(score_fn, auto: Automaton, max_len: int) -> list[str]:  # type: ignore[no-untyped-def]
    """Greedy decoding under the automaton: `score_fn(prefix_ids) -> logits` (numpy, |V|)."""
    vocab = auto.vocab
    s = State()
    out: list[str] = []
    while s.phase != DONE_PHASE:
        logits = np.nan_to_num(np.asarray(score_fn(out), dtype=np.float64), nan=-1e30, posinf=1e30, neginf=-1e30)
        m = auto.mask(s, max_len - len(out))
        masked = np.where(m, logits, -np.inf)
        tok = vocab.tokens[int(np.argmax(masked))]
        s = auto.step(s, tok)
        out.append(tok)
    return out
