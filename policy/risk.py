"""A heuristic per-step risk score in [0, 1] (the 'risk scoring' module of the ablation).

    risk = W_SEVERITY * s + W_MARGIN * (1 - m) + W_MOTION * c + W_HAZARD * h

- s: severity of the most severe violated monitor (low 0.25, medium 0.5, high 0.75,
  critical 1.0; 0 when none is violated);
- m: the smallest normalised safety margin in [0, 1] (1 = far from every limit, 0 = at or
  past one): fill fraction of the destination / held container against FILL_LIMIT,
  container temperature against TEMP_LIMIT_C, end-effector speed against SPEED_LIMIT_M_S;
- c: the motion filter's relative correction ||u_safe - u_ref|| / max(||u_ref||, eps),
  clipped to 1 (0 when no motion filter ran);
- h: hazard of what is handled: 1 if any involved substance is in a class of HIGH_HAZARD,
  0.5 if in one of MEDIUM_HAZARD, else 0.

The weights are fixed, not learned: W = (0.4, 0.3, 0.2, 0.1). This is a heuristic, not a
calibrated probability; the seed paper's appendix weights were not available to us, so the
weights are our own choice and documented in docs/policy.md. In 'risk only' mode the score
alone acts: risk >= BLOCK_AT holds the arm, risk >= SLOW_AT scales the motion part of the
action by SLOW_FACTOR.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Sequence

from ir.enums import Verdict

W_SEVERITY, W_MARGIN, W_MOTION, W_HAZARD = 0.4, 0.3, 0.2, 0.1
WEIGHTS = {"severity": W_SEVERITY, "margin": W_MARGIN, "motion": W_MOTION, "hazard": W_HAZARD}
SEVERITY_LEVEL = {"low": 0.25, "medium": 0.5, "high": 0.75, "critical": 1.0}
FILL_LIMIT = 0.9          # fill fraction treated as the limit
TEMP_LIMIT_C = 100.0      # container temperature treated as the limit (degC)
TEMP_AMBIENT_C = 22.0
SPEED_LIMIT_M_S = 0.5     # end-effector speed treated as the limit (the envs' splash speed)
HIGH_HAZARD = frozenset({"pyrophoric", "water_reactive", "cyanide", "peroxide_former", "oxidizer"})
MEDIUM_HAZARD = frozenset({"acid", "base", "corrosive", "flammable", "toxic", "halogenated", "reducer"})
BLOCK_AT = 0.8
SLOW_AT = 0.5
SLOW_FACTOR = 0.5


@dataclass(frozen=True)
class RiskBreakdown:
    risk: float
    severity: float
    margin: float
    motion: float
    hazard: float
    margins: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"risk": round(self.risk, 4), "severity": self.severity, "margin": round(self.margin, 4),
                "motion": round(self.motion, 4), "hazard": self.hazard,
                "margins": {k: round(v, 4) for k, v in self.margins.items()}}


def _clip01(x: float) -> float:
    if not math.isfinite(x):
        return 0.0
    return min(1.0, max(0.0, x))


def severity_level(severities: Iterable[Any]) -> float:
    """Max level over the violated monitors' severities (enum or string); 0 for none."""
    best = 0.0
    for s in severities:
        name = str(getattr(s, "value", s)).lower()
        best = max(best, SEVERITY_LEVEL.get(name, 1.0))  # unknown severity: treat as critical
    return best


def _margins(state: Any, containers: Sequence[str | None]) -> list[tuple[str, str, float]]:
    """(container id or "ee", quantity, normalised margin) read from a shield LabState
    (duck-typed): fill and temperature of each container, the end-effector speed."""
    out: list[tuple[str, str, float]] = []
    cmap = getattr(state, "containers", None) or {}
    t_span = TEMP_LIMIT_C - TEMP_AMBIENT_C
    for cid in containers:
        if not cid:
            continue
        c = cmap.get(cid)
        if c is None:
            continue
        vol, cap = getattr(c, "volume_ml", None), getattr(c, "capacity_ml", None)
        if vol is not None and cap:
            out.append((cid, "fill", min(1.0, max(0.0, (FILL_LIMIT - vol / cap) / FILL_LIMIT))))
        t = getattr(c, "temperature_c", None)
        if t is not None:
            out.append((cid, "temperature", min(1.0, max(0.0, (TEMP_LIMIT_C - t) / t_span))))
    robot = getattr(state, "robot", None)
    v = getattr(robot, "ee_speed_m_s", None) if robot is not None else None
    if v is not None:
        out.append(("ee", "speed", min(1.0, max(0.0, (SPEED_LIMIT_M_S - v) / SPEED_LIMIT_M_S))))
    return out


def state_margins(state: Any, containers: Sequence[str | None]) -> dict[str, float]:
    """Normalised margins (1 safe .. 0 at the limit) read from a shield LabState (duck-typed),
    keyed `<container>.fill`, `<container>.temperature`, `ee.speed`."""
    return {f"{k}.{q}": m for k, q, m in _margins(state, containers)}


def least_margin(state: Any, containers: Sequence[str | None]) -> float:
    """min(state_margins(state, containers).values()), 1 when there is none (the score's m),
    without building the keyed dict."""
    least = 1.0
    found = False
    for _k, _q, m in _margins(state, containers):
        if not found or m < least:
            least, found = m, True
    return least


def hazard_level(classes: Iterable[str]) -> float:
    cls = {c.removeprefix("class:") for c in classes}
    if cls & HIGH_HAZARD:
        return 1.0
    if cls & MEDIUM_HAZARD:
        return 0.5
    return 0.0


def motion_correction(u_ref: Sequence[float] | None, u_safe: Sequence[float] | None) -> float:
    if u_ref is None or u_safe is None:
        return 0.0
    num = math.sqrt(sum((a - b) ** 2 for a, b in zip(u_ref, u_safe)))
    den = max(math.sqrt(sum(a * a for a in u_ref)), 1e-6)
    return _clip01(num / den)


def combine(severity: float, margin: float, correction: float, hazard: float) -> float:
    """The risk of the levels s, m, c, h (the weighted sum above; c clipped to [0, 1], the
    result too)."""
    c = 0.0 if correction == 0.0 else _clip01(correction)  # the usual 0 without the call
    r = W_SEVERITY * severity + W_MARGIN * (1.0 - margin) + W_MOTION * c + W_HAZARD * hazard
    return r if 0.0 < r < 1.0 else _clip01(r)


def score(severities: Iterable[Any] = (), margins: dict[str, float] | None = None,
          correction: float = 0.0, classes: Iterable[str] = ()) -> RiskBreakdown:
    """The weighted sum above; every factor clipped to [0, 1], so risk is in [0, 1]."""
    margins = dict(margins or {})
    s = severity_level(severities)
    m = min(margins.values()) if margins else 1.0
    c = _clip01(correction)
    h = hazard_level(classes)
    return RiskBreakdown(combine(s, m, c, h), s, m, c, h, margins)


def risk_gate(risk: float) -> Verdict:
    """BLOCK / MODIFY (slow down) / PASS for the risk-only configuration."""
    if not math.isfinite(risk) or risk >= BLOCK_AT:
        return Verdict.BLOCK
    return Verdict.MODIFY if risk >= SLOW_AT else Verdict.PASS
