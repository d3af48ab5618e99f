"""The inline bound kernels (`shield.kernels`) against the residual kernel they stand in for and
against the candidate loop as it was written before (`_loop_reference`): the same repaired value
bit for bit, or the same "no repair", on random shapes, states (zero, negative, tiny, integer
and missing capacities and volumes) and proposals (integers, huge and negative values), in both
repair modes."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shieldkit import make_state

from ir.predicate.parser import parse
from semantics.action import SemanticAction as Act
from semantics.env import StateEnv
from shield import kernels as K
from shield.repair import _field_repair

SHAPES = [  # (predicate with {a}, the kernel `kernel_of` must pick)
    ("(dest.volume_ml + action.volume_ml) / dest.capacity_ml <= {a}", "sum_ratio"),
    ("(dest.volume_ml + action.volume_ml) / dest.capacity_ml > {a}", "sum_ratio"),
    ("(action.volume_ml + dest.volume_ml) / dest.capacity_ml < {a}", "two_steps"),
    ("dest.capacity_ml / (dest.volume_ml + action.volume_ml) >= {a}", "two_steps"),
    ("(dest.volume_ml - action.volume_ml) * 2 <= {a}", "two_steps"),
    ("(action.volume_ml + 5) / 2 <= {a}", "two_steps"),
    ("action.volume_ml * 3 <= {a}", "short"),
    ("100 - action.volume_ml >= {a}", "short"),
    ("action.volume_ml <= {a}", "short"),
    ("action.volume_ml + dest.volume_ml <= {a}", "short"),
]
NUMBERS = st.one_of(st.floats(-1e3, 1e3), st.integers(-500, 500), st.sampled_from([0.0, -0.0, 1e-300, 1e308, 250]))


def _loop_reference(cmp: Any, lv: Any, cl: list[Any], b: Any, x0: float, reduce: bool) -> float | None:
    """The candidate loop of `_fixed_right` as first written: the set sorted, each candidate
    filtered in the loop, the residual called per value."""
    gs = None
    x2 = x0 + 2.0
    if -math.inf < x2 < math.inf:
        try:
            a0, a1, a2 = lv(cl, x0), lv(cl, x0 + 1.0), lv(cl, x2)
            gs = K._num_g(a0, b), K._num_g(a1, b), K._num_g(a2, b)
        except Exception:
            pass
    cands = {0.0} if gs is None else {0.0, *K._bounds(x0, *gs)}
    for c in (sorted(cands, reverse=True) if reduce else sorted(cands, key=lambda c: (abs(c - x0), c))):
        if (reduce and not 0.0 <= c <= x0) or not -math.inf < c < math.inf:
            continue
        try:
            if cmp(lv(cl, c), b):
                return c
        except Exception:
            pass
    return None


def _same(a: float | None, b: float | None) -> bool:
    """Bit for bit (0.0 and -0.0 differ), None only with None."""
    return (a is None and b is None) or (a is not None and b is not None and type(a) is type(b)
                                         and math.copysign(1.0, a) == math.copysign(1.0, b) and a == b)


@settings(max_examples=600, deadline=None)
@given(shape=st.sampled_from(SHAPES), a=st.floats(0.01, 2.0), vol=st.one_of(st.none(), NUMBERS),
       cap=st.one_of(st.none(), NUMBERS), x0=NUMBERS, reduce=st.booleans())
@example(shape=SHAPES[0], a=0.9, vol=150.0, cap=250.0, x0=100, reduce=True)  # the two-spec benchmark's repair
@example(shape=SHAPES[0], a=0.9, vol=137.3, cap=250.0, x0=100.0, reduce=True)  # bound not a short decimal
@example(shape=SHAPES[0], a=0.9, vol=150.0, cap=0.0, x0=100.0, reduce=True)  # division by zero
@example(shape=SHAPES[0], a=0.9, vol=1e308, cap=250.0, x0=1e308, reduce=True)  # the sum overflows
@example(shape=SHAPES[0], a=0.9, vol=-1e3, cap=1e-300, x0=1e3, reduce=False)  # the ratio overflows
def test_inline_kernels_are_the_residual_kernel(registry: Any, shape: tuple[str, str], a: float, vol: Any,
                                                cap: Any, x0: Any, reduce: bool) -> None:
    pred, kind = shape
    fr = _field_repair(parse(pred.format(a=round(a, 3))), "volume_ml")
    assert fr.single is not None
    cmp, i, j = fr.single
    left, b = fr.stagings[i], fr.stagings[j].literals[0]  # type: ignore[index]
    inline = K.kernel_of(fr.single, fr.stagings)
    assert inline is not None and inline.__name__ == kind
    generic = K._bound_kernel(cmp, left, b)
    state = make_state()
    water = state.containers["water"]
    water.volume_ml, water.capacity_ml = vol, cap
    env = StateEnv(state, Act("pour", src="acid", dest="water", volume_ml=x0), registry)
    cl = left.consts(env)

    def run(k: Any) -> Any:
        try:
            return ("value", k(env, x0, reduce))
        except Exception as e:  # the same error class where the bounds themselves overflow
            return ("raised", type(e))

    got, want = run(inline), run(generic)
    ref = ("value", None) if cl is None else run(lambda env, x, r: _loop_reference(cmp, left.value, cl, b, x, r))
    assert got[0] == want[0] == ref[0]
    if got[0] == "value":
        assert _same(got[1], want[1]) and _same(got[1], ref[1]), (got, want, ref)
    else:
        assert got == want == ref


@pytest.mark.parametrize("pred", ["(dest.volume_ml + action.volume_ml) / dest.capacity_ml <= 0.9",
                                  "action.volume_ml * 3 <= 300"])
def test_a_constant_part_that_raises_is_no_repair(registry: Any, pred: str) -> None:
    """A missing dest volume (or capacity): every x raises, so nothing is feasible."""
    fr = _field_repair(parse(pred), "volume_ml")
    kernel = K.kernel_of(fr.single, fr.stagings)
    assert kernel is not None
    state = make_state()
    state.containers["water"].volume_ml = None
    env = StateEnv(state, Act("pour", src="acid", dest="water", volume_ml=400.0), registry)
    want = None if "dest" in pred else 100.0
    assert kernel(env, 400.0, True) == want


def test_chains_the_inline_kernels_do_not_cover_run_the_residual() -> None:
    """`-x` and chains of three steps keep the residual kernel."""
    for pred in ("-(action.volume_ml - 5) >= -90", "((dest.volume_ml + action.volume_ml) * 2) / dest.capacity_ml <= 1.8"):
        fr = _field_repair(parse(pred), "volume_ml")
        kernel = K.kernel_of(fr.single, fr.stagings)
        assert kernel is not None and kernel.__name__ in ("from_parts", "from_literals")
