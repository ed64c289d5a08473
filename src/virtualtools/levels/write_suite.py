"""Certify the designs and write the bundled suite.

``python -m virtualtools.levels.write_suite [NAME ...]`` certifies the named designs (all if none)
from scratch; ``--noise-only`` keeps each bundled file's stored guessing grid and redoes only the
choice of noise-certified solutions (``certify.recertify_noise``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..world import Level
from .build import DegenerateLevel
from .certify import certify, easiest_rate, recertify_noise
from .concept_designs import CONCEPT_DESIGNS, subconcepts
from .designs import DESIGNS

SUITE_DIR = Path(__file__).parent / "suite"
ALL_DESIGNS = [*DESIGNS, *CONCEPT_DESIGNS]


def _write(level: Level, name: str) -> None:
    level = level.with_meta({**level.meta, "subconcepts": subconcepts(name)})
    (SUITE_DIR / f"{name}.json").write_text(json.dumps(level.to_dict(), indent=1) + "\n")


def noise_only(names: list[str]) -> int:
    bad = 0
    for path in sorted(SUITE_DIR.glob("*.json")):
        if names and path.stem not in names:
            continue
        level = Level.from_dict(json.loads(path.read_text()), name=path.stem)
        try:
            level = level.with_meta(recertify_noise(level, level.meta, executor=2))
        except DegenerateLevel as e:
            print(f"{path.stem}: REJECTED {e}", flush=True)
            bad += 1
            continue
        _write(level, path.stem)
        m = level.meta
        print(f"{path.stem}: noisy {m['noisy_success']} fragile {m['fragile_solutions']}", flush=True)
    return 1 if bad else 0


def main(names: list[str]) -> int:
    if "--noise-only" in names:
        return noise_only([n for n in names if n != "--noise-only"])
    bad = 0
    for d in ALL_DESIGNS:
        if names and d.name not in names:
            continue
        level = d.level()
        try:
            meta = certify(level, concept=d.concept, category=d.category, pair=d.pair, executor=2)
        except DegenerateLevel as e:
            print(f"{d.name}: REJECTED {e}", flush=True)
            bad += 1
            continue
        level = level.with_meta(meta)
        _write(level, d.name)
        print(
            f"{d.name}: easiest {easiest_rate(meta):.3f} rates {meta['guessing_rate']} noisy {meta['noisy_success']}",
            flush=True,
        )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
