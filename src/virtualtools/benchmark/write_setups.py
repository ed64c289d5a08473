"""Write the frozen evaluation setups, once: ``python -m virtualtools.benchmark.write_setups
--levels ../shared/tool-games/levels``.

The manifest (``benchmark/setups.json``) is committed; nothing recomputes it at import. This
script is how it was made, kept so that a reviewer can re-derive it (it is deterministic: the
same generators, engine and level files write the same bytes) and so that a new version can be
written when a split must change (then bump ``SETUPS_VERSION`` and the ids' ``-vN``).

* The pool of generated levels: seeds ``0..SEEDS_PER_TEMPLATE-1`` of every generator template,
  identified by (template, template version, seed), with the content hash of the instance.
* ``within_template``: per fold and template, a seeded permutation of the template's seeds puts
  ``WITHIN_TEST`` of them in test, the rest in train.
* ``cross_template``: per fold, ``CROSS_TEST`` templates (a seeded choice) are held out; train on
  every instance of the others, test on every instance of those.
* ``generated_to_people``: test on the paper's 20 levels, which have people's data (file given
  relative to the ``--levels`` folder, with its SHA-256); train on a seeded ``PEOPLE_TRAIN`` of
  the pool per fold.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

from .setups import FOLDS, FORMAT, MANIFEST, SETUPS_VERSION, manifest_hash

SEEDS_PER_TEMPLATE = 10
WITHIN_TEST = 2
CROSS_TEST = 3
PEOPLE_TRAIN = 80
# The paper's 20 levels: trial name -> file relative to the tool-games levels folder. The
# release swaps Launch_A.json and Launch_B.json relative to its data (ENGINE-FIDELITY §3.2).
PEOPLE_FILES = {
    **{
        n: f"Original/{n}.json"
        for n in (
            "Basic Bridge Catapult Chaining Falling_A Falling_B Gap Prevention_A Prevention_B SeeSaw "
            "Shafts_A Shafts_B Table_A Table_B Unbox Unsupport"
        ).split()
    },
    "Launch_A": "Original/Launch_B.json",
    "Launch_B": "Original/Launch_A.json",
    "Towers_A": "Fork/Towers_A.json",
    "Towers_B": "Fork/Towers_B.json",
}


def _pool(log) -> list[dict]:
    from ..envs.levels import generated
    from ..levels import generators

    pool = []
    for name, tpl in generators.registry().items():
        for seed in range(SEEDS_PER_TEMPLATE):
            level = generated(name, seed)
            pool.append({"name": level.name, "template": name, "version": tpl.version, "seed": seed,
                         "content_hash": level.content_hash()})  # fmt: skip
            log(f"{level.name}: {level.content_hash()[:12]}")
    return pool


def _people(root: Path) -> list[dict]:
    rows = []
    for name, rel in sorted(PEOPLE_FILES.items()):
        data = (root / rel).read_bytes()
        rows.append({"name": name, "file": rel, "sha256": hashlib.sha256(data).hexdigest()})
    return rows


def build(pool: list[dict], people: list[dict]) -> dict:
    """The manifest for this pool and these people's levels (no hash yet)."""
    templates = sorted({p["template"] for p in pool}, key=[p["template"] for p in pool].index)
    by_tpl = {t: [p["name"] for p in pool if p["template"] == t] for t in templates}
    names = [p["name"] for p in pool]
    within, cross, to_people = [], [], []
    for f in range(FOLDS):
        test: list[str] = []
        for ti, t in enumerate(templates):
            perm = np.random.default_rng([f, ti, 1]).permutation(len(by_tpl[t]))
            test += [by_tpl[t][i] for i in sorted(perm[:WITHIN_TEST])]
        within.append({"fold": f, "train": [n for n in names if n not in test], "test": test})
        held = set(np.random.default_rng([f, 2]).choice(templates, CROSS_TEST, replace=False).tolist())
        cross.append({"fold": f, "test_templates": [t for t in templates if t in held],
                      "train": [n for t in templates if t not in held for n in by_tpl[t]],
                      "test": [n for t in templates if t in held for n in by_tpl[t]]})  # fmt: skip
        keep = set(np.random.default_rng([f, 3]).choice(len(names), PEOPLE_TRAIN, replace=False).tolist())
        to_people.append({"fold": f, "train": [n for i, n in enumerate(names) if i in keep],
                          "test": [p["name"] for p in people]})  # fmt: skip
    return {
        "format": FORMAT,
        "version": SETUPS_VERSION,
        "generated": pool,
        "people_levels": people,
        "setups": {
            "within_template": {
                "description": "train and test on disjoint instances of every template",
                "folds": within,
            },
            "cross_template": {
                "description": f"train on 7 templates, test on the {CROSS_TEST} held out",
                "folds": cross,
            },
            "generated_to_people": {
                "description": "train on generated instances, test on the paper's 20 levels with people's data",
                "folds": to_people,
            },
        },  # fmt: skip
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", required=True, type=Path, help="the tool-games levels folder (Original/, Fork/)")
    ap.add_argument("--out", type=Path, default=MANIFEST)
    args = ap.parse_args(argv)
    manifest = build(_pool(lambda s: print(s, file=sys.stderr, flush=True)), _people(args.levels))
    manifest["hash"] = manifest_hash(manifest)
    args.out.write_text(json.dumps(manifest, indent=1) + "\n")
    print(f"wrote {args.out} (hash {manifest['hash'][:16]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
