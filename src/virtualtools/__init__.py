"""virtualtools: the Virtual Tools game and the Sample, Simulate, Update model."""

from .errors import EngineError, LevelError, PlacementError, VirtualToolsError
from .world import IllegalReason, Level, NoiseModel, Outcome, is_legal, load_level, simulate, simulate_many

__version__ = "0.1.0"


def engine_version() -> str:
    """The physics core these results come from: chipmunk-js and the bundle's SHA-256."""
    from .world.bridge import bundle_sha256

    return f"chipmunk-js 6.1.1; vtcore {bundle_sha256()[:16]}"


__all__ = [
    "EngineError",
    "IllegalReason",
    "Level",
    "LevelError",
    "NoiseModel",
    "Outcome",
    "PlacementError",
    "VirtualToolsError",
    "__version__",
    "engine_version",
    "is_legal",
    "load_level",
    "simulate",
    "simulate_many",
]
