"""The committed setups manifest: loaded with its hash checked, folds that are what they claim,
reproducible by its script, and levels checked against their recorded hashes."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from virtualtools.benchmark import FOLDS, SETUP_NAMES, SetupError, load_setups
from virtualtools.benchmark import write_setups as ws
from virtualtools.benchmark.setups import MANIFEST, manifest_hash
from virtualtools.levels import generators


def test_every_setup_has_ten_folds_with_disjoint_train_and_test():
    s = load_setups()
    assert set(s.folds) == set(SETUP_NAMES)
    for name in SETUP_NAMES:
        folds = s.setup(name)
        assert [f.index for f in folds] == list(range(FOLDS))
        for f in folds:
            assert f.test and f.train and not set(f.train) & set(f.test)
            assert len(set(f.test)) == len(f.test)
            assert set(f.train) <= set(s.generated)


def test_the_splits_are_what_their_names_say():
    s = load_setups()
    templates = list(generators.registry())
    tpl = {n: g["template"] for n, g in s.generated.items()}
    for f in s.setup("within_template"):
        assert sorted(tpl[n] for n in f.test) == sorted(templates * ws.WITHIN_TEST)
    for f in s.setup("cross_template"):
        held = {tpl[n] for n in f.test}
        assert len(held) == ws.CROSS_TEST and not held & {tpl[n] for n in f.train}
        assert len(f.train) + len(f.test) == len(s.generated)
    for f in s.setup("generated_to_people"):
        assert sorted(f.test) == sorted(ws.PEOPLE_FILES) and len(f.test) == 20
        assert len(f.train) == ws.PEOPLE_TRAIN
    # Folds differ (they are not one split repeated).
    assert len({f.test for f in s.setup("within_template")}) == FOLDS


def test_the_manifest_is_what_its_script_writes_from_its_pool():
    committed = json.loads(MANIFEST.read_text())
    rebuilt = ws.build(committed["generated"], committed["people_levels"])
    rebuilt["hash"] = manifest_hash(rebuilt)
    assert rebuilt == committed
    assert [(g["template"], g["seed"]) for g in committed["generated"]] == [
        (t, k) for t in generators.registry() for k in range(ws.SEEDS_PER_TEMPLATE)
    ]
    assert {g["template"]: g["version"] for g in committed["generated"]} == {
        n: t.version for n, t in generators.registry().items()
    }


def test_the_manifest_names_no_machine_path():
    text = MANIFEST.read_text()
    assert not re.search(r'"/|[A-Za-z]:\\\\|\.\./', text)


def test_an_edited_manifest_is_refused(tmp_path):
    m = json.loads(MANIFEST.read_text())
    m["setups"]["within_template"]["folds"][0]["test"][0] = "Basic_9"
    bad = tmp_path / "setups.json"
    bad.write_text(json.dumps(m))
    with pytest.raises(SetupError, match="content hash .* edited"):
        load_setups(bad)
    bad.write_text("{not json")
    with pytest.raises(SetupError, match="not valid JSON"):
        load_setups(bad)
    with pytest.raises(SetupError, match="cannot read"):
        load_setups(tmp_path / "absent.json")


def test_unknown_names_are_refused_with_the_known_ones():
    s = load_setups()
    with pytest.raises(SetupError, match="the setups are within_template"):
        s.setup("within")
    with pytest.raises(SetupError, match="folds 0..9, not 10"):
        s.fold("cross_template", 10)
    with pytest.raises(SetupError, match="no level 'Nope'"):
        s.level("Nope")


def test_importing_the_benchmark_neither_generates_nor_imports_gymnasium():
    code = "import virtualtools.benchmark, sys; print(' '.join(sys.modules))"
    mods = set(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split())
    assert "virtualtools.levels.generators" not in mods and "gymnasium" not in mods
    assert "virtualtools.benchmark.write_setups" not in mods


def test_a_generated_level_is_checked_against_its_content_hash(monkeypatch):
    s = load_setups()
    level = s.level("Basic_3")
    assert level.content_hash() == s.generated["Basic_3"]["content_hash"]
    monkeypatch.setitem(s.generated, "Basic_3", {**s.generated["Basic_3"], "content_hash": "0" * 64})
    with pytest.raises(SetupError, match="no longer what the manifest froze"):
        s.level("Basic_3")


def test_people_levels_are_read_by_relative_file_and_checked(shared_levels, tmp_path):
    s = load_setups()
    launch = s.level("Launch_A", shared_levels)
    assert launch.name == "Launch_A" and launch.source.endswith("Launch_B.json")  # the release's swap
    for name in s.people:
        assert s.level(name, shared_levels).tool_order
    with pytest.raises(SetupError, match="give the folder"):
        s.level("Basic")
    (tmp_path / "Original").mkdir()
    (tmp_path / "Original" / "Basic.json").write_text((shared_levels / "Original" / "Basic.json").read_text() + " ")
    with pytest.raises(SetupError, match="SHA-256 .* differs"):
        s.level("Basic", tmp_path)
