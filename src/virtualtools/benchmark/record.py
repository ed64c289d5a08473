"""Score files: a scored row as JSON, with everything needed to make it again.

A score file holds the row's scores (summary over folds and each fold's values) and what made
them: the agent, its resolved configuration, seed and runs, whether the outcomes were verified
with the engine, the command that wrote the file (with ``$L`` for the folder of the levels with
people's data and ``$H`` for people's ``FullGameSuccessData.csv``) and, under ``provenance``,
the package, engine, numpy, Python (and torch) versions and the git commit. Running the command
again gives the same file except ``provenance`` (``benchmarks/leaderboard.py`` does that for
every row of the leaderboard).
"""

from __future__ import annotations

import json
import math
import shlex
import subprocess
from pathlib import Path
from typing import Any

from .scoring import Result

PLACEHOLDERS = {"levels": "$L", "humans": "$H"}  # options whose paths differ between machines


def _clean(v: Any) -> Any:
    return None if isinstance(v, float) and not math.isfinite(v) else v


def git_commit() -> str | None:
    """The checkout's commit (``+dirty`` with uncommitted changes to tracked files), or None
    outside a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=30).stdout.strip()  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if dirty else "")


def provenance(torch: bool = False) -> dict[str, Any]:
    """The versions and commit that made a score (not part of what a rerun must reproduce)."""
    from ..experiment.runner import versions

    out: dict[str, Any] = dict(versions())
    if torch:
        try:
            import torch as t

            out["torch"] = t.__version__
            import stable_baselines3 as sb3

            out["stable_baselines3"] = sb3.__version__
        except ImportError:
            pass
    out["git_commit"] = git_commit()
    return out


def shown_path(path: str | Path) -> str:
    """A path as a command records it: relative to the working folder where it is inside it,
    else its file name (no machine's path goes into a file one may commit)."""
    p = Path(path)
    if not p.is_absolute():
        return p.as_posix()
    here, there = Path.cwd().resolve(), p.resolve()
    return there.relative_to(here).as_posix() if there.is_relative_to(here) else p.name


def command_line(words: list[str]) -> str:
    """Words joined as a shell command; ``$L`` and ``$H`` stay expandable."""
    return " ".join(w if w in PLACEHOLDERS.values() else shlex.quote(w) for w in words)


def score_record(
    result: Result,
    *,
    row: str,
    agent: str,
    config: dict[str, Any] | None,
    seed: int | None,
    runs: int | None,
    command: str,
    torch: bool = False,
    paths: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The score file's content for ``result``; ``paths`` (placeholder -> path, e.g. ``{"$H":
    humans}``) are written as their placeholders wherever the notes name them."""
    from ..world.versions import engine_version
    from .setups import load_setups

    setups = load_setups()
    source = Path(result.source).name if Path(result.source).suffix == ".csv" else result.source
    verification = result.verification
    return {
        "row": row,
        "setup": result.setup,
        "source": source,  # a log by its file name: no machine path in a file one may commit
        "agent": agent,
        "config": config or {},
        "seed": seed,
        "runs": runs,
        "verified": result.verified,
        "verified_placements": verification.placements if verification is not None else None,
        "command": command,
        "setups_version": setups.version,
        "setups_hash": setups.hash,
        "engine": engine_version(),
        "summary": {k: {"mean": _clean(m), "sd": _clean(s)} for k, (m, s) in result.summary().items()},
        "folds": {int(f): {k: _clean(float(v)) for k, v in r.items()} for f, r in result.per_fold.iterrows()},
        "notes": [_placeholders(n.replace(str(result.source), source), paths) for n in result.notes],
        "provenance": provenance(torch),
    }


def _placeholders(text: str, paths: dict[str, Any] | None) -> str:
    for mark, path in (paths or {}).items():
        if path is not None:
            text = text.replace(str(path), mark)
    return text


def write_score(path: str | Path, record: dict[str, Any]) -> Path:
    """Write a score file (JSON, one key per line as the committed files have it)."""
    path = Path(path)
    path.write_text(json.dumps(record, indent=1) + "\n")
    return path


def reproducible(record: dict[str, Any]) -> dict[str, Any]:
    """What a rerun of a score file's command must give exactly: all but its provenance."""
    return {k: v for k, v in record.items() if k != "provenance"}
