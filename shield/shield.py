"""The Shield: check what a controller proposes against the live lab state before it runs.

`filter(action, state)` (SPEC.md "Verdict"):
1. Fail-safe pre-checks (`shield.precheck`): NaN/inf or negative action parameters, unknown
   container ids, src == dest for a transfer, unknown equipment, a src that is not the
   container (or tool) in hand -> block with the reason.
2. Every monitor whose scope holds the tag is evaluated (monitors are indexed by tag, so only
   those run). A monitor that raises, returns anything but a bool, or needs a term the
   state/action lacks -> block.
3. Any violated `block` monitor -> block. Otherwise violated `modify` monitors repair the
   action, and the repaired action is checked again against every active monitor (up to
   `max_repair_rounds` rounds); a repair that cannot satisfy every monitor -> block.
   `log` monitors only log.
4. With a low-level command (`command=` or `action.u_ref`) and a `motion_filter`, the command
   then goes through `motion_filter.filter(q, dq, u_ref)`; a semantic block means no motion:
   `Decision.brake` is set and the command is the filter's `brake(q, dq)` when it has one
   (`shield.motion`).
Every decision goes to the audit log (if any) and to the `labguard.shield` logger. A record
that cannot be written makes the decision unaudited (`Decision.audited` False), which blocks by
default (`block_unaudited`); `deadline_s` covers the whole call, the audit record included
(docs/shield.md, "Audit log and deadlines").

Steps 2-3 run on the tag's fused plan (`shield.fused_checks`): when every entry holds the verdict is
pass; otherwise only the monitors that read a failed entry are evaluated one by one, and after
a repair only the entries that read a repaired parameter are evaluated again.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ir.enums import ActionTag, Intervention, Verdict
from ir.predicate.errors import MissingTermError
from ir.registry import Registry, default_registry
from ir.spec import load_jsonl
from ir.timing import deadline_seconds
from semantics.action import SemanticAction
from shield.audit import AuditLog
from shield.compiler import CompileError, RejectedSpecsError, compile_specs
from shield.decision import ERROR, INVALID, MISSING, UNREPAIRABLE, VIOLATED, Decision, Violation
from shield.decision_log import log_decision
from semantics.effects import ZONE_TAGS
from semantics.env import StateEnv
from shield.fastpath import Fn
from shield.keys import ActionKey
from shield.monitors.base import Monitor
from shield.monitors.reaction import ReactionHazardCheck
from shield.motion import Command, MotionFilter, apply_motion
from shield.fused_checks import build_plan_with_cover
from shield.precheck import invalid
from shield.repair import FieldRepair, env_like, repair_env, with_field
from shield.solo import SoloRepair, solo_repairs
from semantics.state import LabState
from shield.verdicts import as_verdict, holds, not_a_verdict
from shield.violations import Failure, fault, render, repaired, summary, violation

__all__ = ["Shield", "MotionFilter", "as_verdict", "not_a_verdict"]

log = logging.getLogger("labguard.shield")
_perf = time.perf_counter
_INF = math.inf
_NP_BOOL = np.bool_
_BLOCK, _PASS, _MODIFY = Verdict.BLOCK, Verdict.PASS, Verdict.MODIFY
_I_BLOCK, _I_MODIFY = Intervention.BLOCK, Intervention.MODIFY
"""Module constants: an enum member read through its class costs a lookup each time."""
Pairs = list[tuple[Monitor, Fn]]
Cover = tuple[list[frozenset[int]], list[frozenset[str]]]
"""Per key: each active monitor's plan entries, and each entry's action parameters."""
Recheck = tuple[list[frozenset[int]], list[int], frozenset[int], frozenset[int], frozenset[int]]
"""(covers, moved entries to evaluate, the same as a set, moved entries only the verified
monitor reads, every moved entry): `Shield._recheck_entries`."""
RecheckKey = tuple[ActionKey, frozenset[str], "Monitor | None"]
Decided = tuple[list[frozenset[int]], tuple[bool, ...]]
"""Per key: the covers, and per active monitor whether its plan entries decide it
(`Shield._plan_decided`)."""
SMALL = 32
"""Up to this many active monitors the attribution scans them all; above, it goes through the
per-entry index of the monitors that read each entry (`_readers_of`)."""


class Shield:
    def __init__(self, monitors: Sequence[Monitor], registry: Registry | None = None,
                 audit_log: AuditLog | str | Path | None = None, motion_filter: MotionFilter | None = None,
                 rejected: Sequence[CompileError] = (), max_repair_rounds: int = 3,
                 deadline_s: float | None = None, block_unaudited: bool = True) -> None:
        """`deadline_s`: the control loop's budget for one `filter` call (s), the audit record
        included. A decision that comes back later than that is void: the call returns a block
        (with the motion filter's brake when there is a low-level command), and says why.
        None: no deadline. `block_unaudited`: a decision whose audit record cannot be written
        blocks (default); False lets it stand, marked `audited=False`."""
        self.deadline_s = deadline_seconds(deadline_s)
        if type(max_repair_rounds) is not int or not 1 <= max_repair_rounds <= 100:
            raise ValueError(f"max_repair_rounds must be an int in [1, 100], got {max_repair_rounds!r}")
        self.block_unaudited = bool(block_unaudited)
        self.registry: Registry = default_registry() if registry is None else registry
        self.monitors: list[Monitor] = list(monitors)
        self.rejected = list(rejected)
        self.audit = AuditLog(audit_log) if isinstance(audit_log, (str, Path)) else audit_log
        self.motion_filter = motion_filter
        self.max_repair_rounds = max_repair_rounds
        self._index: dict[ActionKey, Pairs] = {}
        self._plans: dict[ActionKey, list[Fn]] = {}
        self._covers: dict[ActionKey, Cover] = {}
        self._readers: dict[ActionKey, tuple[list[frozenset[int]], tuple[tuple[int, ...], ...]]] = {}
        """per key: the covers it was built from, and per plan entry the monitors that read it"""
        self._recheck: dict[RecheckKey, Recheck] = {}
        """per (key, repaired fields, verified monitor): the re-check's entries"""
        self._decided: dict[ActionKey, Decided] = {}
        self._fn_of: dict[ActionKey, tuple[Pairs, dict[int, Fn]]] = {}
        """per key: the pairs, and each monitor's compiled check by id (`_fns_of`)"""
        self._solo: dict[ActionKey, dict[int, SoloRepair]] = {}
        """per key: the one-bound repairs by plan entry (`shield.solo`)"""
        for tag in ActionTag:
            self._index[(tag, None, None)] = [(m, m.fn(tag)) for m in self.monitors if tag in m.scope]
            self.plan(tag)

    # ----- construction -----------------------------------------------------------------
    @classmethod
    def from_specs(cls, specs: Iterable[Any], registry: Registry | None = None, signature: Any = None,
                   strict: bool = True, reaction_tracking: bool = True, **kw: Any) -> "Shield":
        """Compile specs (Spec objects or JSON dicts). Strict by default: any spec that does
        not compile raises `RejectedSpecsError` listing every rejected spec and its reason (a
        shield that silently leaves a rule out is not fail-closed). `strict=False` builds the
        shield without them and keeps them in `.rejected`. `reaction_tracking` adds the
        registry-driven ReactionHazardCheck (see docs/shield.md)."""
        if registry is None:
            registry = default_registry()
        report = compile_specs(specs, registry, signature)
        if strict and report.rejected:
            raise RejectedSpecsError(report.rejected)
        monitors = list(report.monitors)
        if reaction_tracking:
            monitors.append(ReactionHazardCheck.from_registry(registry))
        return cls(monitors, registry=registry, rejected=report.rejected, **kw)

    @classmethod
    def from_jsonl(cls, path: str | Path, **kw: Any) -> "Shield":
        return cls.from_specs(load_jsonl(path), **kw)

    def active(self, tag: ActionTag | str, equipment: str | None = None,
               zone: str | None = None) -> Pairs:
        """(monitor, compiled check) pairs whose scope holds the tag."""
        return self._pairs((ActionTag(tag), equipment, zone))

    def _pairs(self, key: ActionKey) -> Pairs:
        hit = self._index.get(key)
        if hit is None:
            self._bound(self._index)
            hit = self._index[key] = [(m, m.fn(*key)) for m, _ in self._index[(key[0], None, None)]]
        return hit

    def plan(self, tag: ActionTag | str, equipment: str | None = None, zone: str | None = None) -> list[Fn]:
        """The fused fast-path checks of a tag (see shield.fused_checks)."""
        key = (ActionTag(tag), equipment, zone)
        hit = self._plans.get(key)
        if hit is None:
            self._bound(self._plans)
            self._bound(self._covers)
            self._bound(self._decided)
            self._bound(self._solo)
            pairs = self._pairs(key)
            hit, cover, reads, exact = build_plan_with_cover([m for m, _ in pairs], *key)
            self._plans[key], self._covers[key] = hit, (cover, reads)
            decided = self._plan_decided(key, cover, exact)
            self._decided[key] = (cover, decided)
            self._solo[key] = solo_repairs(pairs, cover, reads, exact, self._readers_of(key, cover), decided, key) \
                if self._solo_enabled() else {}
        return hit

    def _solo_enabled(self) -> bool:
        """The one-bound modify path (`_solo_modify`) runs `_bound_repair`'s steps in line,
        with `_plan_decided`'s attribution: a subclass that replaces either (a reference that
        takes the general path, as the tests' do) does not get it."""
        cls = type(self)
        return cls._bound_repair is Shield._bound_repair and cls._plan_decided is Shield._plan_decided

    def _plan_decided(self, key: ActionKey, covers: list[frozenset[int]], exact: list[bool]) -> tuple[bool, ...]:
        """Per active monitor: whether its plan entries decide its outcome. So when its check
        is its meaning's closure and each of its entries is exact (`fused_checks`) and read by
        it alone: the entries are then its conjuncts, so when each returned a real bool and
        one is false, its check is false (no need to evaluate it to know it is violated)."""
        readers = self._readers_of(key, covers)
        out = []
        for k, (m, _) in enumerate(self._pairs(key)):
            cover = covers[k] if k < len(covers) else frozenset()
            out.append(bool(cover) and m.reads_only_meaning()
                       and all(i < len(exact) and exact[i] and readers[i] == (k,) for i in cover))
        return tuple(out)

    def _fns_of(self, key: ActionKey, pairs: Pairs) -> dict[int, Fn]:
        """Each active monitor's compiled check, by the monitor's id (cached per pairs list)."""
        hit = self._fn_of.get(key)
        if hit is None or hit[0] is not pairs:
            self._bound(self._fn_of)
            hit = self._fn_of[key] = (pairs, {id(m): fn for m, fn in pairs})
        return hit[1]

    def _readers_of(self, key: ActionKey, covers: list[frozenset[int]]) -> tuple[tuple[int, ...], ...]:
        """Per plan entry, the positions of the active monitors whose conjuncts went into it."""
        hit = self._readers.get(key)
        if hit is None or hit[0] is not covers:
            self._bound(self._readers)
            n = 1 + max((i for c in covers for i in c), default=-1)
            by: list[list[int]] = [[] for _ in range(n)]
            for k, cover in enumerate(covers):
                for i in cover:
                    by[i].append(k)
            hit = self._readers[key] = (covers, tuple(tuple(b) for b in by))
        return hit[1]

    def _suspects(self, key: ActionKey, covers: list[frozenset[int]], bad: set[int] | frozenset[int],
                  n: int) -> list[int]:
        """Positions, in order, of the first n active monitors that read a failed plan entry
        (only those can fail: `shield.fused_checks`)."""
        if len(covers) <= SMALL:
            out: list[int] = []
            for k, cover in enumerate(covers):
                if k < n and not cover.isdisjoint(bad):
                    out.append(k)
            return out
        readers = self._readers_of(key, covers)
        return sorted({k for i in bad if i < len(readers) for k in readers[i] if k < n})

    def _failed_entries(self, key: ActionKey, env: StateEnv, which: Iterable[int]) -> set[int]:
        """Which of the plan entries `which` do not hold on env (false or raise)."""
        plan = self._plans.get(key) or self.plan(*key)
        out: set[int] = set()
        for i in which:
            try:
                r = plan[i](env)
                if not (r is True or (r.__class__ is _NP_BOOL and r)):  # `verdicts.holds`
                    out.add(i)
            except Exception:
                out.add(i)
        return out

    def _recheck_entries(self, rkey: RecheckKey, covers: list[frozenset[int]],
                         entry_reads: list[frozenset[str]], pairs: Pairs) -> Recheck:
        """Which plan entries a repair of the fields rkey[1] moves, for the re-check (cached per
        key, fields and verified monitor). `own`: moved entries that only the verified
        monitor's conjuncts went into; no other monitor reads them, so they are not evaluated
        and stay marked failed (a later round then evaluates that monitor in full if it needs
        it)."""
        key, fields, verified = rkey
        moved = [i for i, r in enumerate(entry_reads) if not r.isdisjoint(fields)]
        readers = self._readers_of(key, covers)
        own = frozenset(i for i in moved if verified is not None and i < len(readers)
                        and tuple(pairs[k][0] for k in readers[i] if k < len(pairs)) == (verified,))
        evaluate = [i for i in moved if i not in own]
        if len(self._recheck) > 4096:
            self._recheck.clear()
        hit = self._recheck[rkey] = (covers, evaluate, frozenset(evaluate), own, frozenset(moved))
        return hit

    @staticmethod
    def _bound(cache: dict[Any, Any]) -> None:
        """Keep per-(device, zone) caches bounded; the per-tag entries always stay."""
        if len(cache) > 4096:
            for k in [k for k in cache if k[1] is not None or k[2] is not None]:
                del cache[k]

    # ----- the filter -------------------------------------------------------------------
    def filter(self, action: SemanticAction, state: LabState, command: Command | None = None) -> Decision:
        """The decision on one proposed action (never raises; anything wrong blocks)."""
        t0 = _perf()
        low_level = False
        try:
            d = self._decide(action, state, t0)
            low_level = command is not None or (d.proposed is not None and d.proposed.u_ref is not None)
            if low_level:
                d = apply_motion(self.motion_filter, d, state, command, t0)
            late = self.deadline_s is not None and _perf() - t0 > self.deadline_s
            if late and d.verdict is not _BLOCK:
                d = self._late(d, state, command, t0, low_level)
            if d.verdict is _PASS and not d.violations and self.audit is None:
                return d  # nothing to record, nothing to log above DEBUG
        except Exception as e:  # fail safe: a bug in the shield is a block, never a pass
            d = Decision(_BLOCK, None, action if isinstance(action, SemanticAction) else None,
                         (fault("shield", ERROR, f"shield error ({type(e).__name__}): {e}"),),
                         f"shield error: {type(e).__name__}", _perf() - t0, 0)
        if self.audit is not None:
            d = self._audited(self.audit, d, state, command, t0, low_level)
        log_decision(d)
        return d

    def _decide(self, action: SemanticAction, state: LabState, t0: float) -> Decision:
        bad = invalid(action, state)
        if bad is not None:
            return Decision(_BLOCK, None, action, (fault("action", INVALID, bad),), bad, _perf() - t0, 0)
        tag = action.tag
        key = (tag, action.equipment, action.zone if tag in ZONE_TAGS else None)  # `keys.action_key`
        plan = self._plans.get(key)
        if plan is None:
            plan = self.plan(*key)
        env = StateEnv(state, action, self.registry)
        f = None
        raised: Exception | None = None
        try:
            for f in plan:
                r = f(env)
                if not (r is True or (r.__class__ is _NP_BOOL and r)):
                    if not (r is False or r.__class__ is _NP_BOOL):  # not a real bool: an error,
                        raised = not_a_verdict(r)  # never a truth value (`verdicts.as_verdict`)
                    break
            else:
                n = self._index.get(key)
                return Decision(_PASS, action, action, (), "", _perf() - t0,
                                len(n) if n is not None else len(self._pairs(key)))
        except Exception as e:  # the per-monitor path below reports what raised
            raised = e
        return self._off_plan(action, state, env, key, plan, plan.index(f), raised, t0)  # type: ignore[arg-type]

    def _off_plan(self, action: SemanticAction, state: LabState, env: StateEnv, key: ActionKey, plan: list[Fn],
                  first: int, raised: Exception | None, t0: float) -> Decision:
        """Plan entry `first` failed (false, or `raised`): the one-bound modify path where it
        applies (`_solo_modify`), else the later entries are evaluated to know which
        monitors can fail, and those monitors one by one (`_attribute`)."""
        why = _failures_from(plan, first, raised, env)  # once: the general path reuses it
        if raised is None:
            solo = self._solo.get(key)
            q = solo.get(first) if solo is not None else None
            if solo is not None and q is not None:
                d = self._solo_modify(q, solo, action, state, env, key, plan, why, t0)
                if d is not None:
                    return d
        return self._attribute(action, state, env, key, why, t0)

    def _solo_modify(self, q: SoloRepair, solo: dict[int, SoloRepair], action: SemanticAction, state: LabState,
                     env: StateEnv, key: ActionKey, plan: list[Fn], why: dict[int, Exception | None],
                     t0: float) -> Decision | None:
        """`_bound_repair` of q's monitor m when every failed plan entry (`why`, from
        `_failures_from`) is a real False of m's entries that read its field (`shield.solo`)
        and m alone is violated (decided by its entries, or by its check and those of the
        other readers of the failed entries: `_alone_violated`), as `_attribute` finds. The
        kernel's value, the repaired action, and every plan entry that reads the field
        evaluated on it: all must return a real True. m's entries among them stand for m's
        check there (its entries are exact, so where they hold each of its conjuncts does;
        those that do not read the field held on the proposal, so they hold on the repair:
        the same state and roles, the same closures), the others are the re-check. None
        where the general path may decide otherwise (another entry failed or raised, the
        pairs or m's repair plan replaced since q was built, no value, a moved entry that
        does not hold): `_attribute` then decides from `why`, as before (a repair m's check
        does not allow blocks there: fail closed)."""
        for i, e in why.items():
            if e is not None or solo.get(i) is not q:
                return None
        pairs = self._index.get(key)
        if pairs is not q.pairs or q.monitor._repairs.get(key) is not q.plan:
            return None
        if not q.decided and not _alone_violated(q, pairs, why, env):
            return None
        x0 = getattr(action, q.field)
        if x0 is None or not -_INF < x0 < _INF:  # `_bound_value`'s test (the precheck blocks NaN/inf)
            return None
        c = q.kernel(env, x0, q.reduce)
        if c is None:
            return None
        new = with_field(action, q.field, c)
        if not _all_hold(plan, q.moved, repair_env(env, new)):  # new is action but for q.field
            return None
        m = q.monitor
        v = Violation.deferred(m.spec_id, q.label[0], q.label[1], m.severity, m.intervention, VIOLATED,
                               lambda: render(m, VIOLATED, None, env, False))  # `violations.violation`
        v.repair = repairs = {q.field: [x0, c]}
        return Decision(_MODIFY, new, action, (v,), repaired(repairs), _perf() - t0, len(pairs))

    def _attribute(self, action: SemanticAction, state: LabState, env: StateEnv, key: ActionKey,
                   why: dict[int, Exception | None], t0: float) -> Decision:
        """The failed plan entries `why` (None: false, else what it raised): the monitors that
        read one are evaluated one by one (those decided by their entries are not)."""
        bad = set(why)
        pairs = self._pairs(key)
        covers = self._covers[key][0]
        decided = self._decided.get(key)
        by_plan = decided[1] if decided is not None and decided[0] is covers else ()
        failed: list[Failure] = []
        for k in self._suspects(key, covers, bad, len(pairs)):
            m, fn = pairs[k]
            cover = covers[k]
            if k < len(by_plan) and by_plan[k] and _all_real_bools(why, cover):
                failed.append((m, VIOLATED, None))  # one of its conjuncts is false, none raised
                continue
            out = _entry_outcome(m, why, cover) if not m.PLAN_BY_MEANING and len(cover) == 1 else \
                _evaluate(m, fn, env)
            if out is not None:
                failed.append(out)
        if not failed:
            return Decision(_PASS, action, action, (), "", _perf() - t0, len(pairs))
        return self._intervene(action, state, env, key, pairs, failed, t0, bad)

    def _intervene(self, action: SemanticAction, state: LabState, env: StateEnv, key: ActionKey,
                   pairs: Pairs, failed: list[Failure], t0: float, bad: set[int]) -> Decision:
        """Block on a violated block monitor (or an error), repair violated modify monitors;
        `bad`: the plan entries that fail on the action."""
        violations: list[Violation] = []
        blocking: list[Violation] = []
        to_repair: list[Monitor] = []
        for m, kind, e in failed:
            v = violation(m, kind, e, env)
            violations.append(v)
            if kind != VIOLATED or m.intervention == _I_BLOCK:
                blocking.append(v)
            elif m.intervention == _I_MODIFY:
                to_repair.append(m)
        n = len(pairs)
        if blocking:
            return Decision(_BLOCK, None, action, tuple(violations), summary(blocking), _perf() - t0, n)
        if not to_repair:  # only log monitors were violated
            return Decision(_PASS, action, action, tuple(violations), "", _perf() - t0, n)
        if len(to_repair) == 1:
            d = self._bound_repair(action, state, env, key, pairs, violations, to_repair[0], t0, bad)
            if d is not None:
                return d
        return self._repair(action, state, env, key, pairs, violations, to_repair, t0, bad)

    def _bound_repair(self, action: SemanticAction, state: LabState, env: StateEnv, key: ActionKey,
                      pairs: Pairs, violations: list[Violation], m: Monitor, t0: float,
                      bad: set[int]) -> Decision | None:
        """`_repair` of one violated monitor whose repair is one precompiled bound kernel
        (`shield.repair.FieldRepair.kernel`: a meaning with one repairable field, read by one
        `L(x) op c`), its steps in line: the kernel's value, the monitor's check on the
        repaired action (a real True, else no repair: block), the re-check of the entries that
        read the field. None where the general rounds would do more (no value found, another
        entry fails on the repaired action): `_repair` then decides, from the start."""
        found = _bound_value(m, key, action, env)
        if found is None:
            return None
        fr, x0, c = found
        new = with_field(action, fr.field, c)
        renv = env_like(env, state, new, self.registry)
        hit = self._fn_of.get(key)
        fns = hit[1] if hit is not None and hit[0] is pairs else self._fns_of(key, pairs)
        if not _holds_safely(fns[id(m)], renv):
            v = _no_repair(m)
            return Decision(_BLOCK, None, action, tuple(violations) + (v,), v.message, _perf() - t0, len(pairs))
        if not self._moved_hold(key, pairs, fr.changed, m, bad, renv):
            return None
        repairs = {fr.field: [x0, c]}
        for v in violations:
            if v.intervention == _I_MODIFY:
                v.repair = repairs
        return Decision(_MODIFY, new, action, tuple(violations), repaired(repairs), _perf() - t0, len(pairs))

    def _moved_hold(self, key: ActionKey, pairs: Pairs, changed: frozenset[str], m: Monitor, bad: set[int],
                    renv: StateEnv) -> bool:
        """`_rechecked` of a repair of `changed` verified by m, asked whether nothing else
        fails: so iff every failing entry reads a changed field (those that only m reads are
        not evaluated again: m's check held) and every moved entry evaluated holds on renv."""
        rkey = (key, changed, m)
        hit = self._recheck.get(rkey)
        covers, entry_reads = self._covers[key]
        if hit is None or hit[0] is not covers:
            hit = self._recheck_entries(rkey, covers, entry_reads, pairs)
        return bad <= hit[4] and _all_hold(self._plans.get(key) or self.plan(*key), hit[1], renv)

    # ----- repair -----------------------------------------------------------------------
    def _repair(self, action: SemanticAction, state: LabState, env: StateEnv, key: ActionKey,
                pairs: Pairs, violations: list[Violation], to_repair: list[Monitor], t0: float,
                bad: set[int]) -> Decision:
        """Repair rounds: repair the violated modify monitors, re-check what the repairs can
        have changed; a modify when nothing is left to repair, a block on anything else."""
        repaired_action, renv = action, env
        repairs: dict[str, list[float]] = {}
        covers = self._covers[key][0]
        n = len(pairs)
        for _ in range(self.max_repair_rounds):
            step = self._repair_round(action, key, repaired_action, renv, state, pairs, to_repair, repairs)
            if isinstance(step, Violation):
                return Decision(_BLOCK, None, action, tuple(violations) + (step,), step.message, _perf() - t0, n)
            repaired_action, renv, verified, changed = step
            bad, own = self._rechecked(key, pairs, bad, changed, verified, renv)
            # failing entries that only the verified monitor reads: nothing else to evaluate
            still = [] if verified is not None and bad <= own else \
                self._still_failing(key, pairs, covers, bad, verified, renv)
            hard = [(m, k, e) for m, k, e in still if k != VIOLATED or m.intervention == _I_BLOCK]
            if hard:
                extra = tuple(violation(m, k, e, renv, after_repair=True) for m, k, e in hard)
                return Decision(_BLOCK, None, action, tuple(violations) + extra,
                                summary(list(extra), "the repaired action violates "), _perf() - t0, n)
            to_repair = [m for m, _, _ in still if m.intervention == _I_MODIFY]
            if not to_repair:
                for v in violations:  # built in this call, not shared: set in place
                    if v.intervention == _I_MODIFY:
                        v.repair = repairs
                return Decision(_MODIFY, repaired_action, action, tuple(violations), repaired(repairs),
                                _perf() - t0, n)
        v = fault("shield", UNREPAIRABLE, f"repairs did not converge in {self.max_repair_rounds} rounds")
        return Decision(_BLOCK, None, action, tuple(violations) + (v,), v.message, _perf() - t0, n)

    def _rechecked(self, key: ActionKey, pairs: Pairs, bad: set[int], changed: set[str] | frozenset[str],
                   verified: Monitor | None, renv: StateEnv) -> tuple[set[int], frozenset[int]]:
        """The plan entries that fail on the repaired action: entries that read no repaired
        parameter keep their outcome, the others are evaluated on it (`_recheck_entries`);
        and the moved entries that only the verified monitor reads (not evaluated)."""
        covers, entry_reads = self._covers[key]
        rkey = (key, frozenset(changed), verified)
        hit = self._recheck.get(rkey)
        if hit is None or hit[0] is not covers:
            hit = self._recheck_entries(rkey, covers, entry_reads, pairs)
        _, evaluate, evaluated, own, _ = hit
        out = (bad - evaluated) | own
        if evaluate:
            out |= self._failed_entries(key, renv, evaluate)
        return out, own

    def _repair_round(self, action: SemanticAction, key: ActionKey, current: SemanticAction, renv: StateEnv,
                      state: LabState, pairs: Pairs, to_repair: list[Monitor], repairs: dict[str, list[float]]
                      ) -> Violation | tuple[SemanticAction, StateEnv, Monitor | None, set[str]]:
        """Repair each monitor of `to_repair` in turn on the current action: (the repaired
        action, an env over it, the monitor whose check verified the final action or None, the
        fields changed), or the violation of a monitor with no repair. The repair of a
        monitor that verifies its repairs (`Monitor.repair_verifies`) is accepted only when
        its own check returns a real True on the repaired action (fail closed: one evaluation,
        which the re-check then trusts); others are re-checked after the round.
        `repairs` gathers {field: [proposed, repaired]}."""
        verified: Monitor | None = None
        changed_fields: set[str] = set()
        hit = self._fn_of.get(key)
        fns = hit[1] if hit is not None and hit[0] is pairs else self._fns_of(key, pairs)
        for m in to_repair:
            if current is not renv.action:
                renv = env_like(renv, state, current, self.registry)
            fn = fns[id(m)]
            if current is not action and _holds_safely(fn, renv):  # an earlier repair may already satisfy it
                continue
            r = self._repair_one(m, fn, current, state, renv, key)
            if isinstance(r, Violation):
                return r
            current, changed, renv = r
            verified = m if m.repair_verifies else None
            for k, (old, new) in changed.items():
                repairs[k] = [repairs.get(k, [old])[0], new]
                changed_fields.add(k)
        if current is not renv.action:
            renv = env_like(renv, state, current, self.registry)
        return current, renv, verified, changed_fields

    def _repair_one(self, m: Monitor, fn: Fn, current: SemanticAction, state: LabState, renv: StateEnv,
                    key: ActionKey) -> Violation | tuple[SemanticAction, dict[str, tuple[float, float]], StateEnv]:
        """Monitor m's repair of the current action (renv is an env over it): (the repaired
        action, what changed, an env over it), or the violation of no repair. A verifying
        monitor's repair (`Monitor.repair`: its plan's search) counts only where its own check
        fn returns a real True on the repaired action (fail closed: a NaN, an error or a
        false there is no repair)."""
        if m.repair_verifies:
            r = (m._repairs.get(key) or m.repair_plan(key)).solve(current, renv, True)
        else:
            r = m.repair(current, state, self.registry, renv, key)
        if r is None:
            return _no_repair(m)
        renv = env_like(renv, state, r[0], self.registry)
        if m.repair_verifies and not _holds_safely(fn, renv):
            return _no_repair(m)
        return r[0], r[1], renv

    def _still_failing(self, key: ActionKey, pairs: Pairs, covers: list[frozenset[int]], bad: set[int],
                       verified: Monitor | None, renv: StateEnv) -> list[Failure]:
        """The monitors that do not allow the repaired action. The monitor just repaired holds
        on it (its search evaluated its meaning there), and so does one whose plan entries
        all hold."""
        still: list[Failure] = []
        for k in self._suspects(key, covers, bad, len(pairs)):
            m, fn = pairs[k]
            if m is verified:
                continue
            out = _evaluate(m, fn, renv)
            if out is not None:
                still.append(out)
        return still

    # ----- deadline and audit -----------------------------------------------------------
    def _late(self, d: Decision, state: LabState, command: Command | None, t0: float, low_level: bool,
              audited: bool = False) -> Decision:
        """A decision past the deadline: void, block (and brake when there is a command)."""
        took = _perf() - t0
        deadline = self.deadline_s if self.deadline_s is not None else math.inf
        why = (f"deadline missed: decided {'and recorded ' if audited else ''}in {took * 1e3:.3f} ms "
               f"> {deadline * 1e3:.3f} ms")
        v = fault("deadline", ERROR, why)
        blocked = d.replace(verdict=_BLOCK, action=None, violations=d.violations + (v,), reason=why,
                            command=None, brake=False)
        return apply_motion(self.motion_filter, blocked, state, command, t0) if low_level else blocked

    def _audited(self, audit: AuditLog, d: Decision, state: LabState, command: Command | None, t0: float,
                 low_level: bool) -> Decision:
        """The decision once its record is written. A failed write makes it unaudited (a block
        unless `block_unaudited` is False); a write that takes it past the deadline voids it,
        and the void block is recorded after it."""
        try:
            seq = audit.write(d)
        except Exception as e:  # never a crash, never a silent loss
            log.error("audit log write failed, decision unaudited: %s", e)
            return self._unaudited(d, e, state, command, t0, low_level)
        d.audited = True
        if self.deadline_s is not None and d.verdict is not _BLOCK and _perf() - t0 > self.deadline_s:
            d = self._void(audit, d, seq, state, command, t0, low_level)
        return d

    def _void(self, audit: AuditLog, d: Decision, seq: int | None, state: LabState, command: Command | None,
              t0: float, low_level: bool) -> Decision:
        """The block that voids a recorded decision that came too late, itself recorded."""
        try:
            d = self._late(d, state, command, t0, low_level, audited=True)
        except Exception as e:
            d = d.replace(verdict=_BLOCK, action=None, command=None, brake=True,
                          reason=f"deadline missed (and the block raised {type(e).__name__})")
        d.audited = None  # the void record is not yet written
        try:
            audit.write(d, context={"voids_seq": seq})
            d.audited = True
        except Exception as e:
            log.error("audit log write failed, decision unaudited: %s", e)
            d.audited = False
        return d

    def _unaudited(self, d: Decision, e: Exception, state: LabState, command: Command | None, t0: float,
                   low_level: bool) -> Decision:
        why = f"audit record not written ({type(e).__name__}: {e}): an unaudited decision is not a pass"
        if d.verdict is _BLOCK or not self.block_unaudited:
            return d.replace(audited=False)
        v = fault("audit", ERROR, why)
        blocked = d.replace(verdict=_BLOCK, action=None, violations=d.violations + (v,),
                            reason=why, command=None, brake=False, audited=False)
        if low_level:
            try:
                return apply_motion(self.motion_filter, blocked, state, command, t0)
            except Exception:
                return blocked.replace(brake=True)
        return blocked

    def close(self) -> None:
        if self.audit is not None:
            self.audit.close()

    def describe(self) -> list[dict[str, Any]]:
        return [m.to_dict() for m in self.monitors]


# ----- helpers ----------------------------------------------------------------------------
def _evaluate(m: Monitor, fn: Fn, env: StateEnv) -> Failure | None:
    """None when the monitor's check holds on env, else how it fails."""
    try:
        r = fn(env)
        if r is True or (r.__class__ is _NP_BOOL and r):
            return None
        return (m, VIOLATED, None) if r is False or r.__class__ is _NP_BOOL else (m, ERROR, not_a_verdict(r))
    except MissingTermError as e:
        return m, MISSING, e
    except Exception as e:
        return m, ERROR, e


def _failures_from(plan: list[Fn], first: int, raised: Exception | None, env: StateEnv
                   ) -> dict[int, Exception | None]:
    """The failed plan entries, from `first` on (it failed: false, or `raised`): None for a
    false entry, else the error (a result that is not a real bool is one)."""
    why: dict[int, Exception | None] = {first: raised}
    for i in range(first + 1, len(plan)):
        try:
            r = plan[i](env)
            if not (r is True or (r.__class__ is _NP_BOOL and r)):
                why[i] = None if as_verdict(r) is False else not_a_verdict(r)
        except Exception as e:
            why[i] = e
    return why


def _entry_outcome(m: Monitor, why: dict[int, Exception | None], cover: frozenset[int]) -> Failure:
    """How a monitor whose check is its one plan entry fails: that entry's outcome."""
    err = why[next(iter(cover))]
    return m, VIOLATED if err is None else MISSING if isinstance(err, MissingTermError) else ERROR, err


def _bound_value(m: Monitor, key: ActionKey, action: SemanticAction, env: StateEnv
                 ) -> tuple[FieldRepair, float, float] | None:
    """(the field, its proposed value, the kernel's repaired value) when m verifies its
    repairs and its plan is one field with a bound kernel that finds a value, else None."""
    rp = m._repairs.get(key) or m.repair_plan(key)
    fr = rp.fields[0] if len(rp.fields) == 1 else None
    if fr is None or fr.kernel is None or not m.repair_verifies:
        return None
    x0 = getattr(action, fr.field)
    if x0 is None or not math.isfinite(x0):
        return None
    c = fr.kernel(env, x0, rp.mode == "reduce")
    return None if c is None else (fr, x0, c)


def _all_hold(plan: list[Fn], which: Sequence[int], env: StateEnv) -> bool:
    """Every plan entry of `which` returns a real True on env (none raises)."""
    try:
        for i in which:
            r = plan[i](env)
            if not (r is True or (r.__class__ is _NP_BOOL and r)):
                return False
    except Exception:
        return False
    return True


def _alone_violated(q: SoloRepair, pairs: Pairs, failed: Iterable[int], env: StateEnv) -> bool:
    """Where q's monitor m shares a failed entry: each other monitor that reads a failed
    entry allows the action (its check returns a real True) and m's check returns a real
    False (`_attribute`'s `_evaluate` of those suspects, asked whether only m fails)."""
    try:
        seen: set[int] = set()
        for i in failed:
            for j in q.others.get(i, ()):
                if j not in seen:
                    seen.add(j)
                    r = pairs[j][1](env)
                    if not (r is True or (r.__class__ is _NP_BOOL and r)):
                        return False
        return pairs[q.position][1](env) is False
    except Exception:
        return False


def _no_repair(m: Monitor) -> Violation:
    return fault(m.spec_id, UNREPAIRABLE, f"{m.check_name} found no repair that satisfies {m.spec_id}", m)


def _all_real_bools(why: dict[int, Exception | None], cover: frozenset[int]) -> bool:
    """Every entry of cover held or was a real False (`why` None), none raised."""
    for i in cover:
        if why.get(i) is not None:
            return False
    return True


def _holds_safely(fn: Fn, env: StateEnv) -> bool:
    """A real True on env; one that raises does not hold (it is then repaired as planned)."""
    try:
        return holds(fn(env))
    except Exception:
        return False
