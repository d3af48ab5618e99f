"""Repair conflicts: modify monitors M_1..M_k of tag T demand incompatible repairs when some
state s lets each be repaired alone (exists a: M_i(s, a)) but no action repairs all of them at
once (forall a: not and_i M_i(s, a)).

`a` ranges over the action parameters the monitors' shield classes may repair
(`REPAIR_FIELDS`; every `action.*` term in predicate mode), the others are part of s; the
witness is such a state and a minimal set of monitors with no common repair in it."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import z3

from ..decode import decode, units
from ..groups import GuardedSolver, components
from .context import TAGS, VerifyContext
from .findings import Conflict


def _is_action_key(k: str) -> bool:
    return k.startswith("action.")


def _has_action_key(keys: Iterable[str]) -> bool:
    return any(_is_action_key(k) for k in keys)


@dataclass
class _Split:
    """The variables of one component: read `keys`, repairable action keys `act`, the state
    keys `st` (everything else in the closure)."""

    keys: frozenset[str]
    act: list[str]
    st: list[str]


def _split(ctx: VerifyContext, idx: list[int], tag: str) -> _Split:
    keys: frozenset[str] = frozenset().union(*(ctx.items[i].at(tag).keys for i in idx))
    closed = ctx.vocab.closure(keys)
    fields: set[str] | None = None  # None: any action parameter may change
    if all(ctx.items[i].repair_fields is not None for i in idx):
        fields = {f for i in idx for f in ctx.items[i].repair_fields or ()}
    act = sorted(k for k in closed if _is_action_key(k) and (fields is None or k in fields))
    return _Split(keys, act, sorted(k for k in closed if k not in act))


def _incompatibility(ctx: VerifyContext, forms: list[z3.BoolRef], sp: _Split) -> z3.Solver:
    """A solver whose models are states where each formula has a repair (a fresh action copy
    per monitor) but no single action satisfies all of them."""
    vocab = ctx.vocab
    avars = [vocab.vars[k] for k in sp.act]
    ax_act = [a for k in sp.act for a in vocab.axioms.get(k, ())]
    s = z3.Solver()
    s.set("timeout", int(ctx.timeout_ms))
    s.add([a for k in sp.st for a in vocab.axioms.get(k, ())])
    for n, f in enumerate(forms):
        sub = [(v, z3.FreshConst(v.sort(), f"a{n}")) for v in avars]
        s.add(z3.substitute(f, *sub) if sub else f)
        s.add([z3.substitute(a, *sub) for a in ax_act] if sub else ax_act)
    s.add(z3.ForAll(avars, z3.Implies(z3.And(ax_act) if ax_act else z3.BoolVal(True),
                                      z3.Not(z3.And(forms)))))
    return s


def _culprits(ctx: VerifyContext, idx: list[int], tag: str, model: z3.ModelRef,
              sp: _Split) -> list[int]:
    """A minimal subset of the modify monitors with no common repair in the witness state."""
    vocab = ctx.vocab
    fix = [(vocab.vars[k], model.eval(vocab.vars[k], model_completion=True)) for k in sp.st]
    forms = [z3.substitute(ctx.items[i].at(tag).allowed, *fix) if fix
             else ctx.items[i].at(tag).allowed for i in idx]
    gs = GuardedSolver(ctx.ids(idx), forms, vocab, frozenset(sp.act), ctx.timeout_ms)
    if gs.check(range(len(idx))) != z3.unsat:
        return idx
    core = gs.minimal_core(list(range(len(idx))))
    return [idx[j] for j in (core or range(len(idx)))]


def _check_component(ctx: VerifyContext, idx: list[int], tag: str) -> None:
    sp = _split(ctx, idx, tag)
    if not sp.act:
        return  # no monitor here can change the action: a violation simply blocks
    s = _incompatibility(ctx, [ctx.items[i].at(tag).allowed for i in idx], sp)
    ctx.report.n_queries += 1
    res = s.check()
    ids = ctx.ids(idx)
    if res == z3.unknown:
        ctx.report.unknown.append(f"repair compatibility of {', '.join(ids)} on {tag}: "
                                  f"{s.reason_unknown()}")
        return
    if res == z3.unsat:
        ctx.report.proven.append(f"{tag}: modify monitors {', '.join(ids)} can always be "
                                 f"repaired together when each can be repaired alone")
        return
    model = s.model()
    witness = decode(model, ctx.vocab, [k for k in sp.keys if k not in sp.act])
    culprits = ctx.ids(_culprits(ctx, idx, tag, model, sp))
    ctx.report.conflicts.append(Conflict(
        "repair_conflict", culprits, [tag],
        f"in the witness state each of {', '.join(culprits)} can be "
        f"repaired alone, but no {tag} action satisfies them together",
        {"state": witness, "units": units(ctx.vocab, sp.keys)}))


def _modify_components(ctx: VerifyContext, tag: str, conflicted: set[str]) -> Iterator[list[int]]:
    """Components of >= 2 modify monitors of `tag` that read an action parameter (outside
    conflicts and vacuous members)."""
    group = [i for i, it in enumerate(ctx.items)
             if tag in it.scope and it.intervention == "modify" and i not in ctx.vacuous
             and it.id not in conflicted and _has_action_key(it.at(tag).keys)]
    if len(group) < 2:
        return
    for comp in components([ctx.items[i].at(tag).keys for i in group], ctx.vocab):
        if len(comp) >= 2:
            yield sorted(group[j] for j in comp)


def run_repairs(ctx: VerifyContext) -> None:
    """Repair compatibility of every tag's modify monitors, each distinct component once."""
    with ctx.phase("repairs"):
        conflicted = {sid for c in ctx.report.conflicts for sid in c.spec_ids}
        seen: set[frozenset[tuple[int, int]]] = set()
        for tag in TAGS:
            for idx in _modify_components(ctx, tag, conflicted):
                ck = frozenset((i, id(ctx.items[i].at(tag))) for i in idx)
                if ck in seen:
                    continue
                seen.add(ck)
                _check_component(ctx, idx, tag)
