"""What produced a result: the package version, the chipmunk-js release and the JS core bundle's
hash. Kept in ``world/`` (the bottom layer) so every layer can record them without importing
the package face."""

from __future__ import annotations

PACKAGE_VERSION = "0.1.0"  # pyproject.toml's version (a test checks they agree)
# The chipmunk-js release the core is built on (package.json pins it; a test checks they agree).
CHIPMUNK_JS_VERSION = "6.1.1"


def engine_info() -> dict[str, str]:
    """What produced a result, for every file we write: the package version, the chipmunk-js
    version and the SHA-256 of the JS core bundle (keys ``package``, ``chipmunk_js``,
    ``bundle_sha256``)."""
    from .bridge import bundle_sha256

    return {"package": PACKAGE_VERSION, "chipmunk_js": CHIPMUNK_JS_VERSION, "bundle_sha256": bundle_sha256()}


def engine_version() -> str:
    """The physics core these results come from, in one line: chipmunk-js and the bundle's SHA-256."""
    info = engine_info()
    return f"chipmunk-js {info['chipmunk_js']}; vtcore {info['bundle_sha256'][:16]}"
