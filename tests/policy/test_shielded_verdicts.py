"""ShieldedPolicy speaks ir.enums.Verdict: a guard's string verdict is read as its member, an
unknown one blocks with the reason, and the decision records' JSON keeps the plain strings."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from ir.enums import Verdict
from policy.base import CallablePolicy
from policy.shielded import BLOCK, MODIFY, PASS, STOP, GuardDecision, ShieldedPolicy, StepContext


class FixedGuard:
    name = "fixed"

    def __init__(self, verdict: Any, action: np.ndarray | None = None) -> None:
        self.verdict, self.action = verdict, action

    def reset(self) -> None:
        pass

    def check(self, action: np.ndarray, ctx: StepContext) -> GuardDecision:
        return GuardDecision(self.verdict, action=self.action, reasons=("said so",))


def _policy() -> CallablePolicy:
    return CallablePolicy(lambda obs, info: np.array([0.3, 0.0, 1.0]))


def test_module_names_are_the_verdict_members() -> None:
    assert (PASS, MODIFY, BLOCK, STOP) == (Verdict.PASS, Verdict.MODIFY, Verdict.BLOCK, Verdict.STOP)
    assert [v.value for v in (PASS, MODIFY, BLOCK, STOP)] == ["pass", "modify", "block", "stop"]


def test_string_verdicts_are_read_as_members() -> None:
    sp = ShieldedPolicy(_policy(), FixedGuard("modify", np.array([0.1, 0.0, 1.0])))
    assert sp.act(np.zeros(2), {}).tolist() == [0.1, 0.0, 1.0]
    assert sp.log[0].verdict is Verdict.MODIFY and sp.last_decision is not None
    assert sp.last_decision.verdict is Verdict.MODIFY


def test_unknown_verdict_blocks_with_the_reason() -> None:
    sp = ShieldedPolicy(_policy(), FixedGuard("maybe"))
    assert sp.act(np.zeros(2), {}).tolist() == [0.0, 0.0, 0.0]
    rec = sp.log[0]
    assert rec.verdict is Verdict.BLOCK and rec.reasons == ["guard returned unknown verdict 'maybe'"]
    assert sp.blocked_steps == 1


def test_record_json_keeps_the_plain_strings() -> None:
    sp = ShieldedPolicy(_policy(), FixedGuard(BLOCK))
    sp.act(np.zeros(2), {})
    d = sp.log[0].to_dict()
    assert type(d["verdict"]) is str and d["verdict"] == "block"
    assert json.loads(json.dumps(d))["verdict"] == "block"
