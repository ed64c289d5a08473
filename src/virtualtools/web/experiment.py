"""Experiment configs (a YAML or JSON file) and the plan they give each participant.

A config names its levels (files or folders, relative to the config file; by default the
bundled suite), the design of the main part, the texts, time limits and completion codes.
Every field has the paper's default (S1.1), so ``{}`` is a complete config.
"""

from __future__ import annotations

import json
import random
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import VirtualToolsError
from ..world import Level, load_level
from ..world.versions import engine_version
from .sanitize import safe_html

HERE = Path(__file__).resolve().parent
SUITE = HERE.parent / "levels" / "suite"
BUNDLED = HERE / "experiments"


class ExperimentError(VirtualToolsError, ValueError):
    """An experiment config is malformed; the message names the file and the field."""


DEFAULTS: dict[str, Any] = {
    "name": "tools-default",
    "levels": [str(SUITE)],
    "playground": {"level": str(BUNDLED / "Playground.json"), "min_seconds": 30, "min_placements": 2},
    "practice": {
        "levels": [str(BUNDLED / "Practice_1.json"), str(BUNDLED / "Practice_2.json")],
        # Not solved within this many seconds: the study ends with the screened-out code.
        "time_limit_s": 180,
    },
    # "paper": every unpaired level plus one of each A/B pair, at random; "all": every level;
    # "fixed": the levels in the order given. Order is randomised unless "fixed".
    "design": "paper",
    "time_limit_s": 120,
    "texts": {
        "title": "The Tools game",
        "consent_version": "1",
        "consent": "This study is run for research on how people solve physical puzzles. It takes about "
        "15-20 minutes. Your responses are anonymous. You may withdraw at any time.",
        "instructions": "Black objects never move. Blue and red objects fall when physics is turned on. "
        "Pick one of the three tools on the right, then click in the scene to place it: physics "
        "starts and you watch what happens. Reset to try again. Get the red object into the green area.",
        "debrief": "Thank you! This study looks at how people learn from trying things out.",
    },
    "codes": {
        "completion": "C1COMPLETE",
        "no_consent": "C0NOCONSENT",
        "withdrawn": "C2WITHDRAWN",
        "screened_out": "C3SCREENED",
    },
    # "continue": a returning participant resumes where they were; "refuse": they are told the
    # session cannot be resumed.
    "resume": "continue",
    "redirect": "https://app.prolific.com/submissions/complete?cc={code}",
    # Who sees which Prolific ID a pseudonym stands for (docs/experiments.md, "Data protection"):
    # "admin": the admin page and /admin/participants.csv, never the data exports; "none": nobody.
    "data_protection": {"prolific_ids": "admin"},
}


@dataclass
class LevelEntry:
    """One level the experiment can show: its name, parsed level, hash and A/B pair."""

    name: str
    level: Level
    hash: str
    pair: str | None = None

    @property
    def variant(self) -> str | None:
        return self.name.rsplit("_", 1)[1] if self.pair and "_" in self.name else ("A" if self.pair else None)


@dataclass
class Experiment:
    """A loaded config: its settings and every level it can show, by name."""

    config: dict[str, Any]
    levels: dict[str, LevelEntry] = field(default_factory=dict)
    main: list[str] = field(default_factory=list)
    engine: str = ""
    texts_html: dict[str, str] = field(default_factory=dict)  # the texts as safe HTML (web/sanitize.py)

    @property
    def name(self) -> str:
        return self.config["name"]

    def plan(self, rng: random.Random) -> list[dict[str, Any]]:
        """The stages one participant goes through, the main levels drawn by the design."""
        design = self.config["design"]
        if design == "fixed":
            chosen = list(self.main)
        elif design == "all":
            chosen = list(self.main)
            rng.shuffle(chosen)
        else:
            chosen, seen = [], set()
            for n in self.main:
                pair = self.levels[n].pair
                if pair is None or pair not in self.levels:
                    chosen.append(n)
                elif n not in seen:
                    seen.update((n, pair))
                    chosen.append(rng.choice(sorted((n, pair))))
            rng.shuffle(chosen)
        pg = self.config["playground"]
        stages: list[dict[str, Any]] = [{"stage": "consent"}, {"stage": "instructions"}]
        stages.append({"stage": "playground", "level": Path(pg["level"]).stem})
        for p in self.config["practice"]["levels"]:
            stages.append({"stage": "practice", "level": Path(p).stem})
        stages += [{"stage": "main", "level": n} for n in chosen]
        stages.append({"stage": "debrief"})
        return stages

    def entry(self, name: str) -> LevelEntry:
        return self.levels[name]

    def design_summary(self) -> str:
        """What the design shows each participant, in one line (vtools serve prints it)."""
        pairs = sorted({tuple(sorted((n, self.levels[n].pair))) for n in self.main if self._paired(n)})
        single = [n for n in self.main if not self._paired(n)]
        design = self.config["design"]
        if design != "paper":
            return f"design {design}: all {len(self.main)} levels"
        shown = ", ".join("/".join(p) for p in pairs) or "none"
        return (
            f"design paper: {len(single)} unpaired levels and one level of each of {len(pairs)} A/B pairs "
            f"({shown}), {len(single) + len(pairs)} levels per participant"
        )

    def _paired(self, name: str) -> bool:
        pair = self.levels[name].pair
        return pair is not None and pair in self.levels and pair in self.main


def _merge(base: dict[str, Any], over: dict[str, Any], where: str, at: str = "") -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        field = f"{at}{k}"
        if k not in base:
            raise ExperimentError(f"{where}: {field}: unknown field; expected one of {sorted(base)}")
        if isinstance(base[k], dict) and not isinstance(v, dict):
            raise ExperimentError(f"{where}: {field}: expected a mapping, found {type(v).__name__}")
        out[k] = _merge(base[k], v, where, field + ".") if isinstance(base[k], dict) else v
    return out


def _level_files(spec: str, root: Path, where: str) -> list[Path]:
    p = Path(spec) if Path(spec).is_absolute() else root / spec
    if p.is_dir():
        files = sorted(p.glob("*.json"))
        if not files:
            raise ExperimentError(f"{where}: folder {p} has no level files (*.json)")
        return files
    if not p.is_file():
        raise ExperimentError(f"{where}: no level file or folder {p}")
    return [p]


def _entry(path: Path) -> LevelEntry:
    level = load_level(path)
    meta = level.extra.get("meta", {}) if isinstance(level.extra.get("meta"), dict) else {}
    return LevelEntry(path.stem, level, level.engine_payload()[0], meta.get("pair"))


def _pair_by_name(exp: Experiment) -> None:
    """A/B pairs from the levels' names where ``meta.pair`` does not name them: the published
    release's files (Falling_A.json and Falling_B.json, ...) carry no meta, and the paper's
    design shows one level of each such pair (S1.1)."""
    for name in exp.main:
        e = exp.levels[name]
        m = re.fullmatch(r"(.+)_([AB])", name)
        if e.pair is None and m:
            partner = f"{m.group(1)}_{'B' if m.group(2) == 'A' else 'A'}"
            if partner in exp.main and exp.levels[partner].pair in (None, name):
                e.pair = partner
                exp.levels[partner].pair = name


def load_experiment(path: str | Path | None = None) -> Experiment:
    """Read a config file (YAML or JSON) or, with none, the default experiment on the suite."""
    raw: dict[str, Any] = {}
    root = Path.cwd()
    where = "default experiment"
    if path is not None:
        p = Path(path)
        where = str(p)
        root = p.resolve().parent
        try:
            text = p.read_text()
        except OSError as e:
            raise ExperimentError(f"{p}: cannot read the experiment config ({e.strerror})") from e
        if p.suffix.lower() in (".yaml", ".yml"):
            import yaml

            try:
                raw = yaml.safe_load(text) or {}
            except yaml.YAMLError as e:
                raise ExperimentError(f"{p}: not valid YAML: {e}") from e
        else:
            try:
                raw = json.loads(text)
            except json.JSONDecodeError as e:
                raise ExperimentError(f"{p}: not valid JSON: {e}") from e
        if not isinstance(raw, dict):
            raise ExperimentError(f"{p}: the config must be a mapping, found {type(raw).__name__}")
    cfg = _merge(DEFAULTS, raw, where)
    if cfg["design"] not in ("paper", "all", "fixed"):
        raise ExperimentError(f"{where}: design: expected 'paper', 'all' or 'fixed', found {cfg['design']!r}")
    if cfg["resume"] not in ("continue", "refuse"):
        raise ExperimentError(f"{where}: resume: expected 'continue' or 'refuse', found {cfg['resume']!r}")
    numbers = [("time_limit_s", cfg["time_limit_s"]), ("practice.time_limit_s", cfg["practice"]["time_limit_s"])]
    numbers += [("playground.min_seconds", cfg["playground"]["min_seconds"])]
    numbers += [("playground.min_placements", cfg["playground"]["min_placements"])]
    for key, v in numbers:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or v < 0 or (v == 0 and key.endswith("limit_s")):
            raise ExperimentError(f"{where}: {key}: expected a positive number, found {v!r}")
    for group in ("texts", "codes"):
        for k, v in cfg[group].items():
            if not isinstance(v, str):
                raise ExperimentError(f"{where}: {group}.{k}: expected a string, found {v!r}")
    if not isinstance(cfg["redirect"], str):
        raise ExperimentError(f"{where}: redirect: expected a URL, found {cfg['redirect']!r}")
    exp = Experiment(cfg, engine=engine_version())
    specs = cfg["levels"] if isinstance(cfg["levels"], list) else [cfg["levels"]]
    for i, spec in enumerate(specs):
        for f in _level_files(str(spec), root, f"{where}: levels[{i}]"):
            e = _entry(f)
            exp.levels[e.name] = e
            exp.main.append(e.name)
    _pair_by_name(exp)
    exp.texts_html = {k: safe_html(cfg["texts"][k]) for k in ("consent", "instructions", "debrief")}
    if cfg["data_protection"]["prolific_ids"] not in ("admin", "none"):
        raise ExperimentError(
            f"{where}: data_protection.prolific_ids: expected 'admin' or 'none', found "
            f"{cfg['data_protection']['prolific_ids']!r}"
        )
    extra = [("playground.level", cfg["playground"]["level"])]
    extra += [(f"practice.levels[{i}]", s) for i, s in enumerate(cfg["practice"]["levels"])]
    for w, spec in extra:
        for f in _level_files(str(spec), root, f"{where}: {w}"):
            exp.levels.setdefault(f.stem, _entry(f))
    return exp
