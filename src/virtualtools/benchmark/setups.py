"""The frozen evaluation setups: ``within_template``, ``cross_template`` and
``generated_to_people``, 10 folds each, read from the committed manifest ``setups.json``.

The manifest was written once by :mod:`virtualtools.benchmark.write_setups` and is never
recomputed here. Its ``hash`` (SHA-256 of the canonical JSON of everything else) is checked at
load, so an edited split is refused. A generated level is identified by (template, template
version, seed) and checked against its recorded content hash when it is built; a level with
people's data by its file, relative to a levels folder the user gives (e.g.
``../shared/tool-games/levels``), and that file's SHA-256.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from ..errors import VirtualToolsError

MANIFEST = Path(__file__).resolve().parent / "setups.json"
FORMAT = 1
SETUPS_VERSION = 0  # bump with every change of a split (and the env ids' -vN with it)
FOLDS = 10
SETUP_NAMES = ("within_template", "cross_template", "generated_to_people")


class SetupError(VirtualToolsError, ValueError):
    """The setups manifest, a setup or fold name, or a level file it names is wrong."""


def manifest_hash(manifest: dict) -> str:
    """SHA-256 of the canonical JSON (sorted keys, no spaces) of the manifest without ``hash``."""
    body = {k: v for k, v in manifest.items() if k != "hash"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


@dataclass(frozen=True)
class Fold:
    """One fold of a setup: the names of its training and test levels."""

    setup: str
    index: int
    train: tuple[str, ...]
    test: tuple[str, ...]


@dataclass(frozen=True)
class Setups:
    """The manifest, checked: setups by name, the generated pool and the people's levels."""

    path: Path
    hash: str
    version: int
    generated: dict[str, dict]  # level name -> {template, version, seed, content_hash}
    people: dict[str, dict]  # level name -> {file, sha256}
    folds: dict[str, tuple[Fold, ...]]
    descriptions: dict[str, str]

    def setup(self, name: str) -> tuple[Fold, ...]:
        """The folds of setup ``name``."""
        if name not in self.folds:
            raise SetupError(f"no setup {name!r}; the setups are {', '.join(self.folds)}")
        return self.folds[name]

    def fold(self, name: str, index: int) -> Fold:
        folds = self.setup(name)
        if not 0 <= index < len(folds):
            raise SetupError(f"setup {name!r} has folds 0..{len(folds) - 1}, not {index}")
        return folds[index]

    def test_levels(self, name: str) -> list[str]:
        """Every level that is a test level of some fold of ``name``, in manifest order."""
        seen: dict[str, None] = {}
        for f in self.setup(name):
            seen.update(dict.fromkeys(f.test))
        return list(seen)

    def needs_people(self, name: str) -> bool:
        return any(lv in self.people for f in self.setup(name) for lv in f.test)

    def level(self, name: str, people_levels: str | Path | None = None) -> Any:
        """The Level called ``name``: a generated instance (built, or read from the cache, and
        checked against its recorded content hash) or a people's level read from
        ``people_levels`` (checked against its recorded SHA-256)."""
        from ..world.level import Level

        if name in self.generated:
            from ..envs.levels import generated

            g = self.generated[name]
            level: Level = generated(g["template"], int(g["seed"]))
            from ..levels import generators

            version = generators.get(g["template"]).version
            if version != g["version"] or level.content_hash() != g["content_hash"]:
                raise SetupError(
                    f"{self.path}: generated level {name!r} ({g['template']} v{g['version']}, seed {g['seed']}) "
                    f"is no longer what the manifest froze (template v{version}, content hash "
                    f"{level.content_hash()[:12]} vs {g['content_hash'][:12]}); the setups need a new version"
                )
            return level
        if name in self.people:
            return _people_level(name, self.people[name], people_levels)
        raise SetupError(f"{self.path}: no level {name!r} in the setups manifest")


def _people_level(name: str, entry: dict, root: str | Path | None) -> Any:
    from ..world.level import Level

    if root is None:
        raise SetupError(
            f"level {name!r} is a level with people's data: give the folder that holds {entry['file']} "
            "(e.g. --levels ../shared/tool-games/levels)"
        )
    path = Path(root) / entry["file"]
    try:
        data = path.read_bytes()
    except OSError as e:
        raise SetupError(f"{path}: cannot read the level file for {name!r} ({e.strerror})") from None
    digest = hashlib.sha256(data).hexdigest()
    if digest != entry["sha256"]:
        raise SetupError(
            f"{path}: SHA-256 {digest[:16]}… differs from the manifest's {entry['sha256'][:16]}… for {name!r}"
        )
    return Level.from_dict(json.loads(data), source=str(path), name=name)


def _check(manifest: Any, path: Path) -> None:
    if not isinstance(manifest, dict):
        raise SetupError(f"{path}: not a setups manifest (expected a JSON object)")
    for key in ("format", "version", "generated", "people_levels", "setups", "hash"):
        if key not in manifest:
            raise SetupError(f"{path}: missing field {key!r}")
    if manifest["format"] != FORMAT:
        raise SetupError(f"{path}: format {manifest['format']!r}, expected {FORMAT}")
    found = manifest_hash(manifest)
    if found != manifest["hash"]:
        raise SetupError(
            f"{path}: the manifest's content hash is {found[:16]}…, but it records {str(manifest['hash'])[:16]}…; "
            "the frozen setups were edited (write a new version with write_setups instead)"
        )


@lru_cache(maxsize=4)
def _load(path: str) -> Setups:
    p = Path(path)
    try:
        manifest = json.loads(p.read_text())
    except OSError as e:
        raise SetupError(f"{p}: cannot read the setups manifest ({e.strerror})") from None
    except ValueError as e:
        raise SetupError(f"{p}: not valid JSON ({e})") from None
    _check(manifest, p)
    folds = {
        name: tuple(
            Fold(name, int(f["fold"]), tuple(f["train"]), tuple(f["test"])) for f in manifest["setups"][name]["folds"]
        )
        for name in manifest["setups"]
    }
    return Setups(
        path=p,
        hash=manifest["hash"],
        version=int(manifest["version"]),
        generated={g["name"]: g for g in manifest["generated"]},
        people={e["name"]: e for e in manifest["people_levels"]},
        folds=folds,
        descriptions={n: s.get("description", "") for n, s in manifest["setups"].items()},
    )


def load_setups(path: str | Path | None = None) -> Setups:
    """The setups manifest (the committed one by default), with its hash checked."""
    return _load(str(Path(path) if path is not None else MANIFEST))
