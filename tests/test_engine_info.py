"""The engine stamp (``virtualtools.engine_info``) and the outputs that carry it."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import virtualtools
from virtualtools.levels import certify as certify_mod
from virtualtools.levels.generators import get
from virtualtools.levels.grid_rate import GridRate
from virtualtools.levels.write_suite import ALL_DESIGNS
from virtualtools.world.bridge import bundle_path

ROOT = Path(__file__).parents[1]


def test_engine_info_names_package_chipmunk_and_bundle():
    info = virtualtools.engine_info()
    assert set(info) == {"package", "chipmunk_js", "bundle_sha256"}
    assert info["package"] == virtualtools.__version__
    declared = re.search(r'^version = "([^"]+)"', (ROOT / "pyproject.toml").read_text(), re.M).group(1)
    assert virtualtools.__version__ == declared  # world/versions.py keeps pyproject's version
    pinned = json.loads((ROOT / "package.json").read_text())["dependencies"]["chipmunk"]
    assert info["chipmunk_js"] == pinned
    assert info["bundle_sha256"] == hashlib.sha256(bundle_path().read_bytes()).hexdigest()
    assert virtualtools.engine_version() == f"chipmunk-js {pinned}; vtcore {info['bundle_sha256'][:16]}"


def test_generated_levels_carry_the_engine():
    level = get("Basic").generate(0)
    assert level.meta["engine"] == virtualtools.engine_info()


def test_certified_meta_carries_the_engine(monkeypatch):
    # The grid and noise runs are what certify spends its time on, and they are tested in
    # tests/levels; here only the record it assembles matters.
    (design,) = [d for d in ALL_DESIGNS if d.name == "Nudge_A"]
    level = design.level()
    rates = {t: GridRate(t, 100, 10, ((10.0, 10.0),) * 10) for t in level.tool_order}
    monkeypatch.setattr(certify_mod, "guessing_rates", lambda *a, **k: rates)
    monkeypatch.setattr(certify_mod, "noisy_solutions", lambda *a, **k: {"solutions": []})
    monkeypatch.setattr(certify_mod, "certified_failures", lambda *a, **k: [])
    meta = certify_mod.certify(level, concept="c", category="direct launching")
    assert meta["engine"] == virtualtools.engine_info()
    again = certify_mod.recertify_noise(level, {**meta, "guessing_counts": {}, "guessing_hits": {}})
    assert again["engine"] == virtualtools.engine_info()
