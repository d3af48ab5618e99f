"""The Shield: check what a controller proposes against the live lab state before it runs.

`filter(action, state)` (SPEC.md "Verdict"):
1. Fail-safe pre-checks: NaN/inf or negative action parameters, unknown container ids,
   src == dest for a transfer, unknown equipment, a src that is not the container (or tool)
   in hand -> block with the reason.
2. Every monitor whose scope holds the tag is evaluated (monitors are indexed by tag, so only
   those run). A monitor that raises, returns anything but a bool, or needs a term the
   state/action lacks -> block.
3. Any violated `block` monitor -> block. Otherwise violated `modify` monitors repair the
   action, and the repaired action is checked again against every active monitor (up to
   `max_repair_rounds` rounds); a repair that cannot satisfy every monitor -> block.
   `log` monitors only log.
4. With a low-level command (`command=` or `action.u_ref`) and a `motion_filter`, the command
   then goes through `motion_filter.filter(q, dq, u_ref)`; a semantic block means no motion:
   `Decision.brake` is set and the command is the filter's `brake(q, dq)` when it has one.
Every decision goes to the audit log (if any) and to the `labguard.shield` logger. A record
that cannot be written makes the decision unaudited (`Decision.audited` False), which blocks by
default (`block_unaudited`); `deadline_s` covers the whole call, the audit record included
(docs/shield.md, "Audit log and deadlines").
"""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path
from typing import Any, Iterable, Protocol, Sequence

import numpy as np

from ir.enums import ActionTag, Intervention, Severity, Verdict
from ir.predicate import ast as A
from ir.predicate.errors import EvaluationError, MissingTermError
from semantics.action import SemanticAction
from shield.audit import AuditLog
from shield.decision import (ERROR, INVALID, MISSING, MOTION, UNREPAIRABLE, VIOLATED, Decision,
                             Violation)
from semantics.effects import TRANSFER_TAGS
from semantics.env import StateEnv
from shield.fastpath import Fn
from shield.monitors.base import Monitor, action_key
from shield.plan import build_plan_with_cover
from shield.repair import env_like
from shield.report import compile_readers, read
from semantics.state import EQUIPMENT, LabState

log = logging.getLogger("labguard.shield")
log.addHandler(logging.NullHandler())  # a library: the application configures handlers
_perf = time.perf_counter
_INF = math.inf


class MotionFilter(Protocol):
    """What the shield needs of a motion filter (qp_filter.CBFQPFilter satisfies it)."""

    def filter(self, q: np.ndarray, dq: np.ndarray, u_ref: np.ndarray) -> Any: ...


class Shield:
    def __init__(self, monitors: Sequence[Monitor], registry: Any = None,
                 audit_log: AuditLog | str | Path | None = None, motion_filter: Any = None,
                 rejected: Sequence[Any] = (), max_repair_rounds: int = 3,
                 deadline_s: float | None = None, block_unaudited: bool = True) -> None:
        """`deadline_s`: the control loop's budget for one `filter` call (s), the audit record
        included. A decision that comes back later than that is void: the call returns a block
        (with the motion filter's brake when there is a low-level command), and says why.
        None: no deadline. `block_unaudited`: a decision whose audit record cannot be written
        blocks (default); False lets it stand, marked `audited=False`."""
        self.deadline_s = _deadline(deadline_s)
        if type(max_repair_rounds) is not int or not 1 <= max_repair_rounds <= 100:
            raise ValueError(f"max_repair_rounds must be an int in [1, 100], got {max_repair_rounds!r}")
        self.block_unaudited = bool(block_unaudited)
        if registry is None:
            from ir.registry import default_registry

            registry = default_registry()
        self.registry = registry
        self.monitors: list[Monitor] = list(monitors)
        self.rejected = list(rejected)
        self.audit = AuditLog(audit_log) if isinstance(audit_log, (str, Path)) else audit_log
        self.motion_filter = motion_filter
        self.max_repair_rounds = max_repair_rounds
        Key = tuple[ActionTag, str | None, str | None]
        self._index: dict[Key, list[tuple[Monitor, Fn]]] = {}
        self._plans: dict[Key, list[Fn]] = {}
        self._covers: dict[Key, tuple[list[frozenset[int]], list[frozenset[str]]]] = {}
        """per key: each active monitor's plan entries, each entry's action parameters"""
        self._recheck: dict[tuple[Key, frozenset[str], Monitor | None], Any] = {}
        """per (key, repaired fields, verified monitor): the re-check's entries (`_recheck_entries`)"""
        for tag in ActionTag:
            self._index[(tag, None, None)] = [(m, m.fn(tag)) for m in self.monitors if tag in m.scope]
            self.plan(tag)

    # ----- construction -----------------------------------------------------------------
    @classmethod
    def from_specs(cls, specs: Iterable[Any], registry: Any = None, signature: Any = None,
                   strict: bool = True, reaction_tracking: bool = True, **kw: Any) -> "Shield":
        """Compile specs (Spec objects or JSON dicts). Strict by default: any spec that does
        not compile raises `RejectedSpecsError` listing every rejected spec and its reason (a
        shield that silently leaves a rule out is not fail-closed). `strict=False` builds the
        shield without them and keeps them in `.rejected`. `reaction_tracking` adds the
        registry-driven ReactionHazardCheck (see docs/shield.md)."""
        from shield.compiler import RejectedSpecsError, compile_specs

        if registry is None:
            from ir.registry import default_registry

            registry = default_registry()
        report = compile_specs(specs, registry, signature)
        if strict and report.rejected:
            raise RejectedSpecsError(report.rejected)
        monitors = list(report.monitors)
        if reaction_tracking:
            from shield.monitors.reaction import ReactionHazardCheck

            monitors.append(ReactionHazardCheck.from_registry(registry))
        return cls(monitors, registry=registry, rejected=report.rejected, **kw)

    @classmethod
    def from_jsonl(cls, path: str | Path, **kw: Any) -> "Shield":
        from ir.spec import load_jsonl

        return cls.from_specs(load_jsonl(path), **kw)

    def active(self, tag: ActionTag | str, equipment: str | None = None,
               zone: str | None = None) -> list[tuple[Monitor, Fn]]:
        """(monitor, compiled check) pairs whose scope holds the tag."""
        key = (ActionTag(tag), equipment, zone)
        hit = self._index.get(key)
        if hit is None:
            self._bound(self._index)
            hit = self._index[key] = [(m, m.fn(*key)) for m, _ in self._index[(key[0], None, None)]]
        return hit

    def plan(self, tag: ActionTag | str, equipment: str | None = None, zone: str | None = None) -> list[Fn]:
        """The fused fast-path checks of a tag (see shield.plan)."""
        key = (ActionTag(tag), equipment, zone)
        hit = self._plans.get(key)
        if hit is None:
            self._bound(self._plans)
            self._bound(self._covers)
            hit, cover, reads = build_plan_with_cover([m for m, _ in self.active(*key)], *key)
            self._plans[key], self._covers[key] = hit, (cover, reads)
        return hit

    def _failed_entries(self, key: tuple[ActionTag, str | None, str | None], env: StateEnv,
                        which: Iterable[int]) -> set[int]:
        """Which of the plan entries `which` do not hold on env (false or raise)."""
        plan = self._plans.get(key) or self.plan(*key)
        out: set[int] = set()
        for i in which:
            try:
                if not _holds(plan[i](env)):
                    out.add(i)
            except Exception:
                out.add(i)
        return out

    def _recheck_entries(self, rkey: tuple[Any, frozenset[str], Monitor | None],
                         covers: list[frozenset[int]], entry_reads: list[frozenset[str]],
                         pairs: list[tuple[Monitor, Fn]]) -> tuple[Any, list[int], frozenset[int], frozenset[int]]:
        """Which plan entries a repair of the fields rkey[1] moves, for the re-check (cached per
        key, fields and verified monitor): (covers, the moved entries to evaluate, the same as
        a set, `own`). `own`: moved entries that only the verified monitor's conjuncts went
        into; no other monitor reads them, so they are not evaluated and stay marked failed
        (a later round then evaluates that monitor in full if it needs it)."""
        _, fields, verified = rkey
        moved = [i for i, r in enumerate(entry_reads) if not r.isdisjoint(fields)]
        own = frozenset(i for i in moved if verified is not None and
                        tuple(m for (m, _), c in zip(pairs, covers) if i in c) == (verified,))
        evaluate = [i for i in moved if i not in own]
        if len(self._recheck) > 4096:
            self._recheck.clear()
        hit = self._recheck[rkey] = (covers, evaluate, frozenset(evaluate), own)
        return hit

    @staticmethod
    def _bound(cache: dict) -> None:
        """Keep per-(device, zone) caches bounded; the per-tag entries always stay."""
        if len(cache) > 4096:
            for k in [k for k in cache if k[1] is not None or k[2] is not None]:
                del cache[k]

    # ----- the filter -------------------------------------------------------------------
    def filter(self, action: SemanticAction, state: LabState,
               command: Sequence[float] | np.ndarray | None = None) -> Decision:
        """The decision on one proposed action (never raises; anything wrong blocks)."""
        t0 = _perf()
        low_level = False
        try:
            d = self._decide(action, state, t0)
            low_level = command is not None or (d.proposed is not None and d.proposed.u_ref is not None)
            if low_level:
                d = self._motion(d, state, command, t0)
            late = self.deadline_s is not None and _perf() - t0 > self.deadline_s
            if late and d.verdict is not Verdict.BLOCK:
                d = self._late(d, state, command, t0, low_level)
            if d.verdict is Verdict.PASS and not d.violations and self.audit is None:
                return d  # nothing to record, nothing to log above DEBUG
        except Exception as e:  # fail safe: a bug in the shield is a block, never a pass
            d = Decision(Verdict.BLOCK, None, action if isinstance(action, SemanticAction) else None,
                         (_fault("shield", ERROR, f"shield error ({type(e).__name__}): {e}"),),
                         f"shield error: {type(e).__name__}", _perf() - t0, 0)
        return self._record(d, state, command, t0, low_level)

    def _decide(self, action: SemanticAction, state: LabState, t0: float) -> Decision:
        bad = _invalid(action, state)
        if bad is not None:
            return Decision(Verdict.BLOCK, None, action, (_fault("action", INVALID, bad),), bad,
                            _perf() - t0, 0)
        key = action_key(action)
        plan = self._plans.get(key)
        if plan is None:
            plan = self.plan(*key)
        env = StateEnv(state, action, self.registry)
        f = None
        why: dict[int, Exception | None] = {}  # failed entries: None (false) or what they raised
        raised: Exception | None = None
        try:
            for f in plan:
                r = f(env)
                if not _holds(r):
                    if as_verdict(r) is not False:  # not a real bool: an error, never a truth value
                        raised = not_a_verdict(r)
                    break
            else:
                n = self._index.get(key)
                return Decision(Verdict.PASS, action, action, (), "", _perf() - t0,
                                len(n) if n is not None else len(self.active(*key)))
        except Exception as e:  # the per-monitor path below reports what raised
            raised = e
        pairs = self.active(*key)
        # only monitors that read a plan entry that failed can fail (shield.plan): the entries
        # before f held; f and the later ones are evaluated to know which
        first = plan.index(f)  # type: ignore[arg-type]
        why[first] = raised
        for i in range(first + 1, len(plan)):
            try:
                r = plan[i](env)
                if not _holds(r):
                    why[i] = None if as_verdict(r) is False else not_a_verdict(r)
            except Exception as e:
                why[i] = e
        bad = set(why)
        covers = self._covers[key][0]
        failed: list[tuple[Monitor, str, Exception | None]] = []
        for (m, fn), cover in zip(pairs, covers):
            if cover.isdisjoint(bad):
                continue
            if not m.PLAN_BY_MEANING and len(cover) == 1:  # its check is a plan entry: its outcome
                e = why[next(iter(cover))]
                failed.append((m, VIOLATED if e is None else MISSING if isinstance(e, MissingTermError)
                               else ERROR, e))
                continue
            try:
                r = fn(env)
                if r is True or (r.__class__ is np.bool_ and r):
                    continue
                failed.append((m, VIOLATED, None) if as_verdict(r) is False else (m, ERROR, not_a_verdict(r)))
            except MissingTermError as e:
                failed.append((m, MISSING, e))
            except Exception as e:
                failed.append((m, ERROR, e))
        if not failed:
            return Decision(Verdict.PASS, action, action, (), "", _perf() - t0, len(pairs))
        return self._slow(action, state, env, pairs, failed, t0, bad)

    def _slow(self, action: SemanticAction, state: LabState, env: StateEnv,
              pairs: list[tuple[Monitor, Fn]], failed: list[tuple[Monitor, str, Exception | None]],
              t0: float, bad: set[int]) -> Decision:
        """Attribute, repair and re-check; `bad`: the plan entries that fail on the action."""
        violations = [self._violation(m, kind, e, env, action) for m, kind, e in failed]
        blocking = [v for (m, kind, _), v in zip(failed, violations)
                    if kind != VIOLATED or m.intervention == Intervention.BLOCK]
        to_repair = [m for m, kind, _ in failed
                     if kind == VIOLATED and m.intervention == Intervention.MODIFY]
        n = len(pairs)
        if blocking:
            return Decision(Verdict.BLOCK, None, action, tuple(violations),
                            _summary(blocking), _perf() - t0, n)
        if not to_repair:  # only log monitors were violated
            return Decision(Verdict.PASS, action, action, tuple(violations), "", _perf() - t0, n)
        repaired, renv = action, env
        repairs: dict[str, list[float]] = {}
        key = action_key(action)
        covers, entry_reads = self._covers[key]
        fns: dict[int, Fn] | None = None
        for _ in range(self.max_repair_rounds):
            verified = None  # the monitor whose repair search checked the final action
            changed_fields: set[str] = set()
            for m in to_repair:
                if repaired is not renv.action:
                    renv = env_like(renv, state, repaired, self.registry)
                if repaired is not action:
                    if fns is None:
                        fns = {id(p): fn for p, fn in pairs}
                    try:  # an earlier repair may already satisfy it (a real True only)
                        if _holds(fns[id(m)](renv)):
                            continue
                    except Exception:  # it raised on the repaired action: repair it as planned
                        pass
                r = m.repair(repaired, state, self.registry, renv)
                if r is None:
                    v = _fault(m.spec_id, UNREPAIRABLE,
                               f"{m.check_name} found no repair that satisfies {m.spec_id}", m)
                    return Decision(Verdict.BLOCK, None, action, tuple(violations) + (v,),
                                    v.message, _perf() - t0, n)
                repaired, changed = r
                verified = m if m.reads_only_meaning() and type(m).repair is Monitor.repair else None
                for k, (old, new) in changed.items():
                    repairs[k] = [repairs.get(k, [old])[0], new]
                    changed_fields.add(k)
            renv = env_like(renv, state, repaired, self.registry)
            # entries that read no repaired parameter keep their value; the others are
            # evaluated on the repaired action
            rkey = (key, frozenset(changed_fields), verified)
            hit = self._recheck.get(rkey)
            if hit is None or hit[0] is not covers:
                hit = self._recheck_entries(rkey, covers, entry_reads, pairs)
            _, evaluate, evaluated, own = hit
            bad = ((bad - evaluated) | own) | self._failed_entries(key, renv, evaluate)
            still: list[tuple[Monitor, str, Exception | None]] = []
            for (m, fn), cover in zip(pairs, covers):
                # the monitor just repaired holds on the repaired action (its search evaluated
                # its meaning there), and so does one whose plan entries all hold
                if m is verified or cover.isdisjoint(bad):
                    continue
                try:
                    r = as_verdict(fn(renv))
                    if r is True:
                        continue
                    still.append((m, VIOLATED, None) if r is False else (m, ERROR, not_a_verdict(r)))
                except MissingTermError as e:
                    still.append((m, MISSING, e))
                except Exception as e:
                    still.append((m, ERROR, e))
            hard = [(m, k, e) for m, k, e in still
                    if k != VIOLATED or m.intervention == Intervention.BLOCK]
            if hard:
                extra = tuple(self._violation(m, k, e, renv, repaired, after_repair=True)
                              for m, k, e in hard)
                return Decision(Verdict.BLOCK, None, action, tuple(violations) + extra,
                                _summary(list(extra), "the repaired action violates "),
                                _perf() - t0, n)
            to_repair = [m for m, _, _ in still if m.intervention == Intervention.MODIFY]
            if not to_repair:
                for v in violations:  # built in this call, not shared: set in place
                    if v.intervention == Intervention.MODIFY:
                        v.repair = repairs
                vs = tuple(violations)
                return Decision(Verdict.MODIFY, repaired, action, vs, _repaired(repairs),
                                _perf() - t0, n)
        v = _fault("shield", UNREPAIRABLE, f"repairs did not converge in {self.max_repair_rounds} rounds")
        return Decision(Verdict.BLOCK, None, action, tuple(violations) + (v,), v.message,
                        _perf() - t0, n)

    def _violation(self, m: Monitor, kind: str, e: Exception | None, env: StateEnv,
                   action: SemanticAction, after_repair: bool = False) -> Violation:
        """The violation of monitor m on env; its message and values are rendered when first
        read (`_render`), from this env."""
        return Violation(m.spec_id, m.check_name, m.constraint_type.value, m.severity,
                         m.intervention if kind == VIOLATED else Intervention.BLOCK, kind,
                         render=lambda: _render(m, kind, e, env, after_repair))

    # ----- motion -----------------------------------------------------------------------
    def _late(self, d: Decision, state: LabState, command: Any, t0: float, low_level: bool,
              audited: bool = False) -> Decision:
        """A decision past the deadline: void, block (and brake when there is a command)."""
        took = _perf() - t0
        why = (f"deadline missed: decided {'and recorded ' if audited else ''}in {took * 1e3:.3f} ms "
               f"> {self.deadline_s * 1e3:.3f} ms")  # type: ignore[operator]
        v = _fault("deadline", ERROR, why)
        blocked = _replace(d, verdict=Verdict.BLOCK, action=None, violations=d.violations + (v,), reason=why,
                           command=None, brake=False)
        return self._motion(blocked, state, command, t0) if low_level else blocked

    def _motion(self, d: Decision, state: LabState, command: Any, t0: float) -> Decision:
        u_ref = command if command is not None else d.proposed.u_ref  # type: ignore[union-attr]
        u = np.asarray(u_ref, dtype=float)
        robot = state.robot
        q = None if robot is None else robot.q
        dq = None if robot is None else robot.dq
        mf = self.motion_filter
        if d.verdict == Verdict.BLOCK:
            brake = None
            if mf is not None and hasattr(mf, "brake") and q is not None and dq is not None:
                try:
                    brake = tuple(float(x) for x in np.asarray(mf.brake(q, dq).u, dtype=float))
                except Exception as e:
                    log.error("motion filter brake raised %s: %s", type(e).__name__, e)
            return _replace(d, command=brake, brake=True, elapsed_s=_perf() - t0)
        if mf is None:
            if not np.all(np.isfinite(u)):
                return _motion_block(d, "non-finite low-level command", t0)
            return _replace(d, command=tuple(float(x) for x in u), elapsed_s=_perf() - t0)
        if q is None or dq is None:
            return _motion_block(d, "the motion filter needs robot.q and robot.dq in the state", t0)
        try:
            res = mf.filter(np.asarray(q, float), np.asarray(dq, float), u)
            out = np.asarray(res.u, dtype=float)
            if not np.all(np.isfinite(out)):
                raise ValueError("the motion filter returned a non-finite command")
        except Exception as e:
            return _motion_block(d, f"motion filter failed ({type(e).__name__}): {e}", t0)
        status = str(getattr(res, "status", "")) or None
        return _replace(d, command=tuple(float(x) for x in out), motion_status=status,
                        brake=status == "brake", elapsed_s=_perf() - t0)

    # ----- audit ------------------------------------------------------------------------
    def _record(self, d: Decision, state: Any, command: Any, t0: float, low_level: bool) -> Decision:
        """Write the audit record and log the decision; the decision to return. A failed
        write makes it unaudited (a block unless `block_unaudited` is False); a write that
        takes it past the deadline voids it, and the void block is recorded after it."""
        audit = self.audit
        if audit is not None:
            try:
                seq = audit.write(d)
            except Exception as e:  # never a crash, never a silent loss
                log.error("audit log write failed, decision unaudited: %s", e)
                d = self._unaudited(d, e, state, command, t0, low_level)
            else:
                d.audited = True
                if (self.deadline_s is not None and d.verdict is not Verdict.BLOCK
                        and _perf() - t0 > self.deadline_s):
                    try:
                        d = self._late(d, state, command, t0, low_level, audited=True)
                    except Exception as e:
                        d = _replace(d, verdict=Verdict.BLOCK, action=None, command=None, brake=True,
                                     reason=f"deadline missed (and the block raised {type(e).__name__})")
                    d.audited = None  # the void record is not yet written
                    try:
                        audit.write(d, context={"voids_seq": seq})
                        d.audited = True
                    except Exception as e:
                        log.error("audit log write failed, decision unaudited: %s", e)
                        d.audited = False
        if d.verdict == Verdict.BLOCK:
            if log.isEnabledFor(logging.WARNING) and _heard(logging.WARNING):
                log.warning("block %s: %s", _tag(d), d.reason)
        elif d.verdict == Verdict.MODIFY:
            if log.isEnabledFor(logging.INFO) and _heard(logging.INFO):
                log.info("modify %s: %s", _tag(d), d.reason)
        elif d.violations and log.isEnabledFor(logging.INFO) and _heard(logging.INFO):
            log.info("pass %s with logged violations: %s", _tag(d),
                     "; ".join(v.spec_id for v in d.violations))
        return d

    def _unaudited(self, d: Decision, e: Exception, state: Any, command: Any, t0: float,
                   low_level: bool) -> Decision:
        why = f"audit record not written ({type(e).__name__}: {e}): an unaudited decision is not a pass"
        if d.verdict is Verdict.BLOCK or not self.block_unaudited:
            return _replace(d, audited=False)
        v = _fault("audit", ERROR, why)
        blocked = _replace(d, verdict=Verdict.BLOCK, action=None, violations=d.violations + (v,),
                           reason=why, command=None, brake=False, audited=False)
        if low_level:
            try:
                return self._motion(blocked, state, command, t0)
            except Exception:
                return _replace(blocked, brake=True)
        return blocked

    def close(self) -> None:
        if self.audit is not None:
            self.audit.close()

    def describe(self) -> list[dict[str, Any]]:
        return [m.to_dict() for m in self.monitors]


# ----- helpers ----------------------------------------------------------------------------
def _deadline(deadline_s: Any) -> float | None:
    """A positive, finite number of seconds (not a bool), or None."""
    if deadline_s is None:
        return None
    import numbers

    if isinstance(deadline_s, bool) or not isinstance(deadline_s, numbers.Real):
        raise TypeError(f"deadline_s must be a number of seconds or None, got {type(deadline_s).__name__} "
                        f"{deadline_s!r}")
    x = float(deadline_s)
    if not (x > 0 and math.isfinite(x)):
        raise ValueError(f"deadline_s must be a positive, finite number of seconds, got {deadline_s!r}")
    return x


_NONNEG = ("volume_ml", "speed_m_s", "tilt_rate_deg_s", "force_n", "tilt_deg", "drop_height_m")


def _invalid(action: Any, state: Any) -> str | None:
    """The reason an action cannot be checked at all, or None (the common case is fast)."""
    if type(action) is not SemanticAction:
        if not isinstance(action, SemanticAction):
            return f"not a SemanticAction: {type(action).__name__}"
    if type(state) is not LabState and not isinstance(state, LabState):
        return f"not a LabState: {type(state).__name__}"
    a = action
    t = a.target_temperature_c
    if not ((a.volume_ml is None or 0.0 <= a.volume_ml < _INF)
            and (a.speed_m_s is None or 0.0 <= a.speed_m_s < _INF)
            and (a.tilt_rate_deg_s is None or 0.0 <= a.tilt_rate_deg_s < _INF)
            and (a.force_n is None or 0.0 <= a.force_n < _INF)
            and (a.tilt_deg is None or 0.0 <= a.tilt_deg < _INF)
            and (a.drop_height_m is None or 0.0 <= a.drop_height_m < _INF)
            and (t is None or -_INF < t < _INF)) or a.u_ref is not None:
        bad = action.non_finite()
        if bad:
            return f"non-finite action parameter(s): {', '.join(bad)}"
        neg = [f for f in _NONNEG if (v := getattr(action, f)) is not None and v < 0]
        if neg:
            return f"negative action parameter(s): {', '.join(neg)}"
    containers = state.containers
    if a.src is not None and a.src not in containers:
        return f"unknown container id {a.src!r} for src"
    if a.dest is not None and a.dest not in containers:
        return f"unknown container id {a.dest!r} for dest"
    if a.src is not None and a.src == a.dest and a.tag in TRANSFER_TAGS:
        return f"src and dest are the same container {a.src!r}"
    if a.equipment is not None and a.equipment not in EQUIPMENT and a.equipment not in state.devices:
        declared = f"; the lab declares devices {', '.join(sorted(state.devices))}" if state.devices else \
            "; declare other devices under `devices:` in the lab state"
        return f"unknown equipment {a.equipment!r} (known: {', '.join(EQUIPMENT)}{declared})"
    robot = state.robot
    if robot is not None and robot.holding is not None and robot.holding not in containers \
            and robot.holding not in state.devices:
        return f"robot.holding names an unknown container or device {robot.holding!r}"
    tag = a.tag
    if tag is _POUR or tag is _TRANSPORT or tag is _TRANSFER or tag is _SHAKE or tag is _DISPOSE:
        return _not_held(a, None if robot is None else robot.holding, state.devices)
    return None


_POUR, _TRANSPORT, _TRANSFER, _SHAKE, _DISPOSE = (ActionTag.POUR, ActionTag.TRANSPORT, ActionTag.TRANSFER,
                                                  ActionTag.SHAKE, ActionTag.DISPOSE)
"""Pour, dispose, transport and shake move the container in hand (src must be
`robot.holding`); a transfer holds its src or a declared tool (`_not_held`)."""


def _not_held(a: SemanticAction, held: str | None, devices: frozenset[str]) -> str | None:
    """Why the action's src is not what the robot holds, or None. A pour, dispose, transport
    or shake moves the held container; a transfer holds its src, or names as `equipment` the
    declared tool it holds (a pipette, a cannula: `devices`)."""
    if a.src == held and held is not None:
        return None
    tag = a.tag.value
    if held is None:
        return f"a {tag} of {a.src!r} needs it in hand, but robot.holding is empty or unknown"
    if a.src is None:  # no src: an unbound role, which the monitors read as missing
        return None
    if a.tag is ActionTag.TRANSFER and a.equipment is not None and a.equipment in devices:
        if a.equipment == held:
            return None
        return f"the transfer uses the tool {a.equipment!r}, but the robot holds {held!r}"
    return f"the {tag} names src {a.src!r}, but the robot holds {held!r}"


def _holds(r: Any) -> bool:
    """True only for a real true verdict (True or numpy's True); NaN, strings, numbers and None
    never hold by truthiness."""
    return r is True or (r.__class__ is np.bool_ and bool(r))


def as_verdict(r: Any) -> Any:
    """A monitor's result as True/False (a numpy bool from comparing numpy numbers counts),
    or unchanged when it is not a boolean verdict."""
    return bool(r) if r.__class__ is np.bool_ else r


def not_a_verdict(r: Any) -> EvaluationError:
    """The error of a monitor whose result is not a real bool (NaN, a string, a number,
    None): never read by truthiness, it blocks."""
    return EvaluationError(f"the monitor returned {r!r} ({type(r).__name__}), not a boolean verdict")


def read_values(meaning: A.Expr, env: StateEnv) -> dict[str, Any]:
    """The values a meaning reads on env (for a violation report; `shield.report`)."""
    return read(compile_readers(meaning), env)


def _render(m: Monitor, kind: str, e: Exception | None, env: StateEnv,
            after_repair: bool) -> tuple[str, dict[str, Any]]:
    """(message, values) of a violation of m on env (see `Shield._violation`)."""
    values, specific = m.report(env)
    if kind == MISSING:
        assert isinstance(e, MissingTermError)
        msg = f"{m.spec_id}: {e} (a term the monitor needs is missing: blocked)"
        values["missing"] = e.term
    elif kind == ERROR:
        what = "evaluation error" if isinstance(e, EvaluationError) else f"monitor raised {type(e).__name__}"
        msg = f"{m.spec_id}: {what}: {e} (blocked)"
    else:
        msg = f"{m.spec_id} ({m.check_name}, {m.intervention.value}): {m.text}"
        if specific:
            msg = f"{specific} [{m.check_name}, {m.intervention.value}]"
            if m.spec_id not in specific:
                msg = f"{m.spec_id}: {msg}"
    if after_repair:
        msg = "after repair: " + msg
    return msg, values



def _fault(spec_id: str, kind: str, message: str, m: Monitor | None = None) -> Violation:
    return Violation(spec_id, m.check_name if m else "Shield",
                     m.constraint_type.value if m else "none",
                     m.severity if m else Severity.CRITICAL, Intervention.BLOCK, kind, message)


def _summary(vs: list[Violation], prefix: str = "") -> Any:
    """The reason of a block: the first violation's message and how many more (built when
    first read)."""
    def text() -> str:
        head = prefix + vs[0].message
        return head if len(vs) == 1 else f"{head} (+{len(vs) - 1} more)"

    return text


def _repaired(repairs: dict[str, list[float]]) -> Any:
    """The reason of a modify (built when first read)."""
    return lambda: "repaired " + ", ".join(f"{k} {a:g} -> {b:g}" for k, (a, b) in repairs.items())


def _replace(d: Decision, **kw: Any) -> Decision:
    return d.replace(**kw)


def _motion_block(d: Decision, reason: str, t0: float) -> Decision:
    v = _fault("motion", MOTION, reason)
    return _replace(d, verdict=Verdict.BLOCK, action=None, violations=d.violations + (v,),
                    reason=reason, brake=True, command=None, elapsed_s=_perf() - t0)


def _heard(level: int) -> bool:
    """Whether a record at `level` reaches a handler other than a NullHandler, or a logger
    filter (the chain `Logger.callHandlers` walks); when it would not, the shield skips
    building the record (the log line would go nowhere)."""
    c: logging.Logger | None = log
    found = False
    while c is not None:
        if c.filters:
            return True
        for h in c.handlers:
            found = True
            if type(h) is not logging.NullHandler and level >= h.level:
                return True
        if not c.propagate:
            break
        c = c.parent  # type: ignore[assignment]
    last = logging.lastResort
    return not found and last is not None and level >= last.level  # logging's stderr fallback


def _tag(d: Decision) -> str:
    a = d.proposed
    return "?" if a is None else f"{a.tag.value}(src={a.src}, dest={a.dest})"
