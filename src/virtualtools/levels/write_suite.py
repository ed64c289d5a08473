"""Certify the designs and write the bundled suite: ``python -m virtualtools.levels.write_suite [NAME ...]``."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from .build import DegenerateLevel
from .certify import certify, easiest_rate
from .designs import DESIGNS

SUITE_DIR = Path(__file__).parent / "suite"


def main(names: list[str]) -> int:
    bad = 0
    for d in DESIGNS:
        if names and d.name not in names:
            continue
        level = d.level()
        try:
            meta = certify(level, concept=d.concept, category=d.category, pair=d.pair, executor=2)
        except DegenerateLevel as e:
            print(f"{d.name}: REJECTED {e}", flush=True)
            bad += 1
            continue
        level.extra["meta"] = meta
        (SUITE_DIR / f"{d.name}.json").write_text(json.dumps(level.to_dict(), indent=1) + "\n")
        print(
            f"{d.name}: easiest {easiest_rate(meta):.3f} rates {meta['guessing_rate']} noisy {meta['noisy_success']}",
            flush=True,
        )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
