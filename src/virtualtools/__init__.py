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
# The chipmunk-js release the core is built on (package.json pins it; a test checks they agree).
CHIPMUNK_JS_VERSION = "6.1.1"


def engine_info() -> dict[str, str]:
    """What produced a result, for every file we write: the package version, the chipmunk-js
    version and the SHA-256 of the JS core bundle (keys ``package``, ``chipmunk_js``,
    ``bundle_sha256``)."""
    from .world.bridge import bundle_sha256

    return {"package": __version__, "chipmunk_js": CHIPMUNK_JS_VERSION, "bundle_sha256": bundle_sha256()}


def engine_version() -> str:
    """The physics core these results come from, in one line: chipmunk-js and the bundle's SHA-256."""
    info = engine_info()
    return f"chipmunk-js {info['chipmunk_js']}; vtcore {info['bundle_sha256'][:16]}"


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
