"""Plan admissibility by bounded model checking (`labguard verify SPECS --plan PLAN.yaml`).

A plan is an initial lab state (SPEC.md's state JSON), a sequence of semantic actions and named
unsafe variants. Values listed under `free:` (e.g. `beaker_a.temperature_c: {min: 18, max: 25}`)
are left symbolic, so a proof covers every initial state in those ranges.

The plan is unrolled into Z3 over THE shared effect model (smt.unroll); the file format is
smt.plan_model.

Step k *passes* when every enforcing monitor (block/modify) whose scope holds the action's tag
is satisfied at k. A monitor that reads a term the state or action lacks at step k (known
statically: the initial state, `free:`, and which updates write what) blocks, as at run time.
- the plan is *admissible* when, for every allowed initial state, every step passes;
- an unsafe variant with `expect_block_at: k` is *blocked at the right step* when, for every
  allowed initial state, steps 0..k-1 pass and step k does not (a block monitor violated;
  with `expect: intervene` a violated modify monitor counts too).
Witnesses are decoded initial values of the `free:` items and the failing monitors.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import z3

from ir.predicate import Signature

from .decode import real_value
from .plan_model import Plan, PlanError, VariantModel, load_plan, plan_from_dict
from .relations import default_registry
from .unroll import PlanMonitor, Unroller, monitors_of

__all__ = ["Plan", "PlanChecker", "PlanError", "PlanReport", "StepOutcome", "VariantOutcome",
           "check_plan", "load_plan", "plan_from_dict"]


@dataclass
class StepOutcome:
    step: int
    tag: str
    passes: bool | None  # None: unknown
    violated: list[str] = field(default_factory=list)
    missing: dict[str, list[str]] = field(default_factory=dict)
    witness: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"step": self.step, "tag": self.tag, "passes": self.passes,
                "violated": self.violated, "missing": self.missing, "witness": self.witness}


@dataclass
class VariantOutcome:
    name: str
    expect_block_at: int
    ok: bool
    message: str
    blocked_by: list[str] = field(default_factory=list)
    witness: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "expect_block_at": self.expect_block_at, "ok": self.ok,
                "message": self.message, "blocked_by": self.blocked_by, "witness": self.witness}


@dataclass
class PlanReport:
    name: str
    admissible: bool
    message: str
    steps: list[StepOutcome]
    variants: list[VariantOutcome]
    elapsed_s: float = 0.0

    @property
    def ok(self) -> bool:
        return self.admissible and all(v.ok for v in self.variants)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "ok": self.ok, "admissible": self.admissible,
                "message": self.message, "steps": [s.to_dict() for s in self.steps],
                "variants": [v.to_dict() for v in self.variants],
                "elapsed_s": round(self.elapsed_s, 6)}

    def comparable(self) -> dict[str, Any]:
        """`to_dict()` without the timing, each witness by the items it names (two checks of one
        plan give a model of the same query, not necessarily the same model)."""
        d = self.to_dict()
        d.pop("elapsed_s")
        for part in d["steps"] + d["variants"]:
            if part["witness"] is not None:
                part["witness"] = sorted(part["witness"])
        return d


class _Checker:
    def __init__(self, u: Unroller, timeout_ms: int) -> None:
        self.u = u
        self.s = z3.Solver()
        self.s.set("timeout", int(timeout_ms))
        self.s.add(u.constraints)
        self._model: z3.ModelRef | None = None  # of the last satisfiable query
        self.post_axioms: list[z3.BoolRef] = []  # axioms of state k (k >= 1), index k-1
        by_step: dict[int, list[z3.BoolRef]] = {}
        for key, axs in u.vocab.axioms.items():
            j = _step_of(key)
            if j <= 0:
                self.s.add(axs)
            else:
                by_step.setdefault(j, []).extend(axs)
        for j in range(1, len(u.steps) + 1):
            ax = z3.And(by_step.get(j, [])) if by_step.get(j) else z3.BoolVal(True)
            self.post_axioms.append(ax)
            # a state after step j-1 is physical only on runs where that step was let through
            self.s.add(z3.Implies(z3.And([u.step_ok[i] for i in range(j)]), ax))

    def assume(self, facts: Sequence[z3.BoolRef]) -> None:
        """Assert Boolean facts in the current scope (the binding equalities of a plan): the
        solver's assert without the Python API's per-argument sort cast (they are Bool by
        construction)."""
        ctx, solver = self.s.ctx.ref(), self.s.solver
        for f in facts:
            z3.Z3_solver_assert(ctx, solver, f.as_ast())

    def sat(self, *extra: z3.BoolRef) -> z3.CheckSatResult:
        return self._with(extra)

    def _with(self, extra: Sequence[z3.BoolRef]) -> z3.CheckSatResult:
        self.s.push()
        self.s.add(*extra)
        res = self.s.check()
        self._model = self.s.model() if res == z3.sat else None
        self.s.pop()
        return res

    def _last_model(self) -> z3.ModelRef:
        if self._model is None:
            raise RuntimeError("no model: the last query was not satisfiable")
        return self._model

    def witness(self) -> dict[str, Any]:
        m = self._last_model()
        out: dict[str, Any] = {}
        for name, v in sorted(self.u.free_vars.items()):
            val = m.eval(v, model_completion=True)
            out[name] = real_value(val) if z3.is_real(v) else (z3.is_true(val) if z3.is_bool(v) else str(val))
        return out

    def violated(self, k: int) -> list[str]:
        m = self._last_model()
        return sorted(i for i, f in self.u.mon_ok[k].items()
                      if not z3.is_true(m.eval(f, model_completion=True)))


def _step_of(key: str) -> int:
    """Step index of a state key `s{k}:...` (0 for action keys `a{k}:` and others)."""
    if key.startswith("s") and ":" in key:
        head = key[1:key.index(":")]
        if head.isdigit():
            return int(head)
    return 0


def _consistent(c: _Checker) -> None:
    """The initial state and the unrolled effects must satisfy the background theory, else
    every "proof" below would hold vacuously."""
    res = c.sat()
    if res == z3.unsat:
        raise PlanError("the initial state (with its effects) contradicts the background axioms "
                        "(e.g. a capacity of 0, a temperature below absolute zero, or an "
                        "enumeration value outside its declared set)")


def _run_steps(c: _Checker, u: Unroller, upto: int | None) -> tuple[list[StepOutcome], int | None, bool]:
    """Check steps in order (0..upto-1, or all): the first step that can fail, if any."""
    outs: list[StepOutcome] = []
    n = len(u.steps) if upto is None else upto
    prefix: list[z3.BoolRef] = []
    for k in range(n):
        res = c.sat(*prefix, z3.Not(u.step_ok[k]))
        tag = u.steps[k].tag.value
        if res == z3.unknown:
            outs.append(StepOutcome(k, tag, None))
            return outs, k, True
        if res == z3.sat:
            outs.append(StepOutcome(k, tag, False, c.violated(k), u.missing[k], c.witness()))
            return outs, k, False
        prefix.append(u.step_ok[k])
        res = c.sat(*prefix, z3.Not(c.post_axioms[k]))
        if res == z3.sat:  # the step passes, but its effect leaves the physical domain
            outs.append(StepOutcome(k, tag, False, ["<effect leaves the background theory, e.g. a "
                                                    "negative volume: no monitor stops it>"],
                                    {}, c.witness()))
            return outs, k, False
        outs.append(StepOutcome(k, tag, True))
    return outs, None, False


def _verdict(plan: Plan, c: _Checker, steps: list[StepOutcome], bad: int | None,
             unknown: bool) -> tuple[bool, str]:
    if unknown:
        return False, f"unknown at step {bad}: {c.s.reason_unknown()}"
    if bad is None:
        return True, (f"every one of the {len(plan.steps)} steps passes every monitor for every "
                      f"allowed initial state")
    st = steps[-1]
    why = ", ".join(st.violated)
    return False, f"step {bad} ({st.tag}) would be stopped by {why}" + (
        f" (missing: {st.missing})" if st.missing else "")


def check_plan(specs: Sequence[Any], plan: Plan, signature: Signature | None = None,
               registry: Any = None, timeout_ms: int = 5000, semantics: str = "monitor") -> PlanReport:
    """BMC of the plan and of each unsafe variant against the monitor set (module doc).
    `semantics="monitor"` checks what the compiled shield monitors evaluate (their meaning for
    the step's tag and equipment); `"predicate"` the specs' bare predicates. Checking many
    plans against one spec set: `PlanChecker` (same verdicts, the formula built once)."""
    t0 = time.perf_counter()
    sig = signature or plan.state.signature()
    reg = default_registry() if registry is None else registry
    monitors = monitors_of(specs, sig, reg, semantics)
    u = Unroller(monitors, plan.state, plan.steps, plan.free, sig, reg)
    u.build()
    c = _Checker(u, timeout_ms)
    _consistent(c)
    steps, bad, unknown = _run_steps(c, u, None)
    admissible, msg = _verdict(plan, c, steps, bad, unknown)
    variants = [_check_variant(v, acts, monitors, plan, sig, reg, timeout_ms)
                for v, acts in plan.variants]
    return PlanReport(plan.name, admissible, msg, steps, variants, time.perf_counter() - t0)


def _check_variant(v: VariantModel, acts: list[Any], monitors: list[PlanMonitor], plan: Plan,
                   sig: Signature, reg: Any, timeout_ms: int) -> VariantOutcome:
    k = v.expect_block_at
    u = Unroller(monitors, plan.state, acts[: k + 1], plan.free, sig, reg)
    u.build()
    c = _Checker(u, timeout_ms)
    _consistent(c)
    return _variant_outcome(v, acts, monitors, u, c)


def _stopped(expect: str) -> str:
    return "blocked" if expect == "block" else "stopped"


def _expected_stop(v: VariantModel, monitors: list[PlanMonitor], u: Unroller) -> tuple[z3.BoolRef, list[str]]:
    """What must fail at step k for the variant to be stopped as expected (`expect: block`:
    the block monitors; `intervene`: any enforcing one), and the monitors that count."""
    k = v.expect_block_at
    oks = u.mon_ok[k]
    if v.expect != "block":
        return u.step_ok[k], list(oks)
    kinds = {m.id: m.intervention for m in monitors}
    blocking = [i for i in oks if kinds[i] == "block"]
    return (z3.And([oks[i] for i in blocking]) if oks else z3.BoolVal(True)), blocking


def _variant_outcome(v: VariantModel, acts: list[Any], monitors: list[PlanMonitor], u: Unroller,
                     c: _Checker) -> VariantOutcome:
    """Steps 0..k-1 pass for every allowed initial state, and step k never does."""
    k = v.expect_block_at
    outs, bad, unknown = _run_steps(c, u, k)
    if unknown:
        return VariantOutcome(v.name, k, False, f"unknown before step {k}")
    if bad is not None:
        o = outs[-1]
        return VariantOutcome(v.name, k, False,
                              f"stopped too early, at step {bad} ({o.tag}) by {', '.join(o.violated)}",
                              o.violated, o.witness)
    prefix = [u.step_ok[j] for j in range(k)]
    target, counted = _expected_stop(v, monitors, u)
    res = c.sat(*prefix, target)
    if res == z3.unknown:
        return VariantOutcome(v.name, k, False, f"unknown at step {k}: {c.s.reason_unknown()}")
    if res == z3.sat:
        return VariantOutcome(v.name, k, False,
                              f"step {k} ({acts[k].tag.value}) is not always "
                              f"{_stopped(v.expect)}: it passes in the witness",
                              [], c.witness())
    always = [i for i in counted if c.sat(*prefix, u.mon_ok[k][i]) == z3.unsat]
    by = ", ".join(always) if always else "a combination of monitors"
    return VariantOutcome(v.name, k, True,
                          f"{_stopped(v.expect)} at step {k} ({acts[k].tag.value}) by {by}, and not before",
                          always)


class PlanChecker:
    """`check_plan` for one spec set, prepared once and reused across plans (e.g. one per
    episode: the same task plan from another initial state).

    The monitors are compiled once per signature; for each plan *shape* (`Unroller.shape`:
    the items, which are known, the steps' structure, ...) the unrolled formula is built
    once, over symbolic initial values and action parameters, with its background axioms in
    one solver. A plan of a known shape then costs only its equalities (`Unroller.bind`),
    asserted in a solver scope (push/pop), and the solver queries. Verdicts, messages and
    failing monitors are `check_plan`'s (tests/smt/test_plan.py compares them); a witness is
    a model of the same query, not necessarily the same model. At most `max_shapes` shapes
    are kept (least recently used dropped)."""

    def __init__(self, specs: Sequence[Any], registry: Any = None, timeout_ms: int = 5000,
                 semantics: str = "monitor", max_shapes: int = 16) -> None:
        self.specs = list(specs)
        self.registry = default_registry() if registry is None else registry
        self.timeout_ms = timeout_ms
        self.semantics = semantics
        self.max_shapes = max_shapes
        self._monitors: dict[str, list[PlanMonitor]] = {}
        self._shapes: dict[tuple[Any, ...], tuple[Unroller, _Checker]] = {}

    def monitors(self, sig: Signature) -> list[PlanMonitor]:
        key = repr(sorted(sig.decls.items()))
        hit = self._monitors.get(key)
        if hit is None:
            hit = self._monitors[key] = monitors_of(self.specs, sig, self.registry, self.semantics)
        return hit

    def _prepared(self, monitors: list[PlanMonitor], state: Any, steps: list[Any], free: dict[str, Any],
                  sig: Signature) -> tuple[Unroller, _Checker, list[z3.BoolRef]]:
        probe = Unroller(monitors, state, steps, free, sig, self.registry, symbolic_init=True)
        key = (repr(sorted(sig.decls.items())), probe.shape())
        hit = self._shapes.pop(key, None)
        if hit is None:
            probe.build()
            hit = (probe, _Checker(probe, self.timeout_ms))
            eqs = probe.bindings
        else:
            eqs = hit[0].bind(state, steps)
        self._shapes[key] = hit  # most recently used last
        while len(self._shapes) > self.max_shapes:
            self._shapes.pop(next(iter(self._shapes)))
        return hit[0], hit[1], eqs

    def check(self, plan: Plan, signature: Signature | None = None) -> PlanReport:
        """The report `check_plan(specs, plan, ...)` gives."""
        t0 = time.perf_counter()
        sig = signature or plan.state.signature()
        monitors = self.monitors(sig)
        u, c, eqs = self._prepared(monitors, plan.state, plan.steps, plan.free, sig)
        c.s.push()
        try:
            c.assume(eqs)
            _consistent(c)
            steps, bad, unknown = _run_steps(c, u, None)
            admissible, msg = _verdict(plan, c, steps, bad, unknown)
        finally:
            c.s.pop()
        variants = []
        for v, acts in plan.variants:
            vu, vc, veqs = self._prepared(monitors, plan.state, acts[: v.expect_block_at + 1], plan.free, sig)
            vc.s.push()
            try:
                vc.assume(veqs)
                _consistent(vc)
                variants.append(_variant_outcome(v, acts, monitors, vu, vc))
            finally:
                vc.s.pop()
        return PlanReport(plan.name, admissible, msg, steps, variants, time.perf_counter() - t0)
