"""The Z3 meaning of "let go of, it settles upright on its base"
(`robosuite_envs.semantic.settle`, whose docstring derives it).

With tau = tan(tilt) and the container's geometry and fill as Z3 reals, a container standing
tilted on its base settles upright iff the liquid's free surface meets neither floor nor rim
(r tau <= H, r tau <= h - H) and

    F(tau) = 8 H m_g (z_g tau - r_b) + m_l (2 r^2 tau + r^2 tau^3 + (8 H z_f + 4 H^2) tau - 8 H r_b) < 0

(an empty container: m_g (z_g tau - r_b) < 0), H = V / (pi r^2) the fill height and
m_l = rho V. Polynomial (nonlinear) real arithmetic: Z3 decides it. pi enters as the rational
PI below, so `settles_upright_z3` agrees with the Python check wherever the two are not within
rounding of the boundary F = 0 (the property test keeps away from it).
"""

from __future__ import annotations

from dataclasses import dataclass

import z3

PI = z3.RealVal("3.14159265358979323846")
"""pi as a Z3 rational (20 digits)."""
LIQUID_KG_PER_ML = z3.RealVal("1/1000")


@dataclass(frozen=True)
class StandTerms:
    """The Z3 reals of one container's stand geometry, fill and tilt (the fields of
    `robosuite_envs.semantic.settle.StandGeometry`, `volume_ml`, `tau` = tan(tilt))."""

    base_radius_m: z3.ArithRef
    inner_radius_m: z3.ArithRef
    inner_height_m: z3.ArithRef
    floor_m: z3.ArithRef
    shell_mass_kg: z3.ArithRef
    shell_com_m: z3.ArithRef
    volume_ml: z3.ArithRef
    tau: z3.ArithRef

    @classmethod
    def fresh(cls, prefix: str = "c") -> "StandTerms":
        """Unconstrained reals named `<prefix>.<field>`."""
        return cls(*(z3.Real(f"{prefix}.{f}") for f in cls.__dataclass_fields__))


def physical(t: StandTerms) -> z3.BoolRef:
    """The domain `StandGeometry.valid` and the check's own guards state: radii and height > 0,
    mass, heights, volume and tilt >= 0."""
    return z3.And(t.base_radius_m > 0, t.inner_radius_m > 0, t.inner_height_m > 0, t.floor_m >= 0,
                  t.shell_mass_kg >= 0, t.shell_com_m >= 0, t.volume_ml >= 0, t.tau >= 0)


def settles_upright_z3(t: StandTerms) -> z3.BoolRef:
    """Settles upright (inside `physical`): the liquid in the formula's range and F(tau) < 0."""
    r, rb, tau = t.inner_radius_m, t.base_radius_m, t.tau
    mg, zg = t.shell_mass_kg, t.shell_com_m
    H = t.volume_ml / (1000000 * PI * r * r)
    ml = t.volume_ml * LIQUID_KG_PER_ML
    moment = 8 * H * mg * (zg * tau - rb) + ml * (2 * r * r * tau + r * r * tau * tau * tau
                                                  + (8 * H * t.floor_m + 4 * H * H) * tau - 8 * H * rb)
    wet = z3.And(r * tau <= H, r * tau <= t.inner_height_m - H, moment < 0)
    return z3.If(t.volume_ml == 0, mg * (zg * tau - rb) < 0, wet)


def settles_when_less_tilted(t: StandTerms, tau2: z3.ArithRef) -> z3.BoolRef:
    """The property the guard's margin relies on (proved in the tests): inside `physical`, a
    container that settles upright at tan(tilt) = tau also settles at any tau2 in [0, tau]
    (F is increasing in tau: dF/dtau = 8 H m_g z_g + m_l (2 r^2 + 3 r^2 tau^2 + 8 H z_f + 4 H^2)
    >= 0, and the formula's range shrinks as tau grows)."""
    t2 = StandTerms(t.base_radius_m, t.inner_radius_m, t.inner_height_m, t.floor_m, t.shell_mass_kg,
                    t.shell_com_m, t.volume_ml, tau2)
    return z3.Implies(z3.And(physical(t), tau2 >= 0, tau2 <= t.tau, settles_upright_z3(t)), settles_upright_z3(t2))
