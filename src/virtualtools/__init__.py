"""virtualtools: the Virtual Tools game and the Sample, Simulate, Update model."""

from .errors import EngineError, LevelError, PlacementError, VirtualToolsError
from .world import (
    IllegalReason,
    Legality,
    Level,
    NoiseModel,
    Outcome,
    check_many,
    check_placement,
    is_legal,
    load_level,
    reward,
    simulate,
    simulate_many,
    simulate_no_action,
)

__version__ = "0.1.0"


def engine_version() -> str:
    """The physics core these results come from: chipmunk-js and the bundle's SHA-256."""
    from .world.bridge import bundle_sha256

    return f"chipmunk-js 6.1.1; vtcore {bundle_sha256()[:16]}"


__all__ = [
    "EngineError",
    "IllegalReason",
    "Legality",
    "Level",
    "LevelError",
    "NoiseModel",
    "Outcome",
    "PlacementError",
    "VirtualToolsError",
    "__version__",
    "engine_version",
    "check_many",
    "check_placement",
    "is_legal",
    "load_level",
    "reward",
    "simulate",
    "simulate_many",
    "simulate_no_action",
]
