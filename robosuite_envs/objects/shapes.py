"""Geometry helpers shared by the lab objects (box-geom shells, geom-spec lists)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, cast


@dataclass
class GeomList:
    """Accumulates CompositeObject geom arguments (positions relative to the object center)."""

    types: list[str] = field(default_factory=list)
    sizes: list[list[float]] = field(default_factory=list)
    locations: list[tuple[float, float, float]] = field(default_factory=list)
    quats: list[Any] = field(default_factory=list)
    names: list[str] = field(default_factory=list)
    rgbas: list[Any] = field(default_factory=list)
    frictions: list[Any] = field(default_factory=list)
    obj_types: list[str] = field(default_factory=list)
    densities: list[float] = field(default_factory=list)

    def add(self, gtype: str, size: list[float], loc: tuple[float, float, float], name: str,
            rgba: Any, quat: Any = None, friction: Any = None, obj_type: str = "all",
            density: float = 1000.0) -> None:
        self.types.append(gtype)
        self.sizes.append(list(size))
        self.locations.append(cast(tuple[float, float, float], tuple(loc)))
        self.quats.append(quat)
        self.names.append(name)
        self.rgbas.append(rgba)
        self.frictions.append(friction)
        self.obj_types.append(obj_type)
        self.densities.append(density)

    def kwargs(self) -> dict[str, Any]:
        return {"geom_types": self.types, "geom_sizes": self.sizes, "geom_locations": self.locations,
                "geom_quats": self.quats, "geom_names": self.names, "geom_rgbas": self.rgbas,
                "geom_frictions": self.frictions, "obj_types": self.obj_types,
                "density": self.densities, "locations_relative_to_center": True}


def add_shell(g: GeomList, prefix: str, inner_r: float, outer_r: float, z_lo: float, z_hi: float,
              n: int, rgba: Any, friction: Any = (1.5, 0.005, 0.0001), density: float = 1000.0) -> None:
    """A hollow cylinder wall from z_lo to z_hi made of `n` boxes tangent to the inner radius."""
    half_w = outer_r * math.sin(math.pi / n) * 1.05
    half_t = (outer_r - inner_r) / 2.0
    rc = inner_r + half_t
    hz = (z_hi - z_lo) / 2.0
    zc = (z_hi + z_lo) / 2.0
    for i in range(n):
        a = 2.0 * math.pi * i / n
        g.add("box", [half_t, half_w, hz], (rc * math.cos(a), rc * math.sin(a), zc), f"{prefix}{i}",
              rgba, quat=(math.cos(a / 2), 0.0, 0.0, math.sin(a / 2)), friction=friction, density=density)


def site(name: str, pos: tuple[float, float, float], rgba: str = "0 0 0 0", size: float = 0.003) -> dict[str, str]:
    return {"name": name, "pos": " ".join(f"{p:.5f}" for p in pos), "size": f"{size}",
            "rgba": rgba, "type": "sphere"}
