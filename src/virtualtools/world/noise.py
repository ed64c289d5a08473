"""The noise model of the simulator (ORIGINAL-SEMANTICS §9, paper S2.2)."""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass, fields

from ..errors import PlacementError


@dataclass(frozen=True)
class NoiseModel:
    """Standard deviations of each noise source; all 0 means the deterministic engine.

    Collision noise is applied once per contact episode, at its first step (the JS semantics
    the paper's model used): each contact normal is rotated by a wrapped-normal angle and the
    pair's restitution e becomes N(e, sd) truncated at 0. Gravity, density, friction and
    elasticity are scaled by N(1, sd) factors (truncated at 0, resp. 1e-4); position noise
    moves objects by N(0, sd^2 I) px, contact-preserving.
    """

    collision_direction: float = 0.0  # sigma_phi, radians (S2.2)
    collision_elasticity: float = 0.0  # sigma_e, restitution units (S2.2)
    position_static: float = 0.0  # px, static objects with what touches them
    position_moving: float = 0.0  # px, each dynamic object (the placed tool too)
    gravity: float = 0.0  # relative sd of the gravity factor
    object_density: float = 0.0  # relative sd of each dynamic object's mass
    object_friction: float = 0.0
    object_elasticity: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (math.isfinite(v) and v >= 0):
                raise PlacementError(f"NoiseModel.{f.name} must be a finite number >= 0, got {v!r}")
            object.__setattr__(self, f.name, float(v))

    @classmethod
    def paper(cls) -> NoiseModel:
        """SSUP's simulator: collision noise only (§3.1.2). The paper gives no values; 0.2 and
        0.2 are the original code's default magnitudes (ORIGINAL-SEMANTICS §9)."""
        return cls(collision_direction=0.2, collision_elasticity=0.2)

    @property
    def is_zero(self) -> bool:
        return all(getattr(self, f.name) == 0 for f in fields(self))

    def to_core(self) -> dict[str, float]:
        return {k: float(v) for k, v in asdict(self).items() if v}
