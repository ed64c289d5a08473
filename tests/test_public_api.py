"""The top-level API is small and explicit; this pins it."""

import virtualtools


def test_public_names():
    assert sorted(virtualtools.__all__) == sorted(
        [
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
    )
    for name in virtualtools.__all__:
        assert hasattr(virtualtools, name), name


def test_engine_version_names_the_engine_and_the_bundle():
    v = virtualtools.engine_version()
    assert v.startswith("chipmunk-js 6.1.1; vtcore ") and len(v.split()[-1]) == 16
