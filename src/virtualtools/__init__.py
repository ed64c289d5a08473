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
from .world.versions import CHIPMUNK_JS_VERSION as CHIPMUNK_JS_VERSION  # kept as an attribute, not in __all__
from .world.versions import PACKAGE_VERSION as __version__
from .world.versions import engine_info, engine_version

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
    "engine_info",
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
