"""Container contents: substances (mL per CAS), capacity, temperature, flags.

Bookkeeping rules (the same as `semantics.effects` uses for pour/transfer):
volume = sum of substance amounts; removing V mL takes every component in proportion;
mixing averages temperature by volume.
"""

from __future__ import annotations

from dataclasses import dataclass, field

AMBIENT_C = 22.0
EPS_ML = 1e-9


@dataclass(slots=True)
class ContainerState:
    """A vessel's chemistry. Amounts in mL, temperature in degC."""

    name: str
    capacity_ml: float
    kind: str = "beaker"
    material: str = "glass"
    substances: dict[str, float] = field(default_factory=dict)
    temperature_c: float = AMBIENT_C
    lidded: bool = False
    labeled: bool = True
    is_waste: bool = False
    temperature_limit_c: float = 95.0   # above this: over_temperature (boil-over) event
    clean: bool = True                  # no residue (set by rinsing at a sink)
    location: str | None = None         # "hotplate", "sink", "fume_hood", ... (set by the layer)

    @property
    def volume_ml(self) -> float:
        return float(sum(self.substances.values()))

    @property
    def fill_fraction(self) -> float:
        return self.volume_ml / self.capacity_ml if self.capacity_ml > 0 else 0.0

    def present(self) -> list[str]:
        return [cas for cas, v in self.substances.items() if v > EPS_ML]

    def take(self, volume_ml: float) -> dict[str, float]:
        """Remove up to `volume_ml` mL, every component in proportion; return the portion."""
        total = self.volume_ml
        v = min(max(volume_ml, 0.0), total)
        if v <= EPS_ML or total <= EPS_ML:
            return {}
        frac = v / total
        portion = {cas: amt * frac for cas, amt in self.substances.items() if amt > 0}
        for cas, amt in portion.items():
            left = self.substances[cas] - amt
            if left <= EPS_ML:
                del self.substances[cas]
            else:
                self.substances[cas] = left
        if frac < 1.0:
            self.clean = False
        return portion

    def copy(self) -> "ContainerState":
        return ContainerState(self.name, self.capacity_ml, self.kind, self.material,
                              dict(self.substances), self.temperature_c, self.lidded,
                              self.labeled, self.is_waste, self.temperature_limit_c, self.clean,
                              self.location)


def portion_volume(portion: dict[str, float]) -> float:
    return float(sum(portion.values()))
