"""Finding level files: the one search every command and report uses, and the one definition of
the published release's Launch_A/Launch_B swap."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

from ..errors import LevelError

# The published release's Launch_A.json and Launch_B.json are swapped relative to its data
# (ENGINE-FIDELITY §3.2, the tool-games README): rows labelled Launch_A were played on
# Launch_B.json, and vice versa. On by default wherever trials are matched to files, because the
# published files are the ones people use; turn it off for files whose names match the data.
LAUNCH_SWAP = {"Launch_A": "Launch_B", "Launch_B": "Launch_A"}
LAUNCH_SWAP_DEFAULT = True


def release_trial(stem: str, launch_swap: bool = LAUNCH_SWAP_DEFAULT) -> str:
    """The trial name, in people's data, of the release's level file ``stem`` (and the file
    stem of a trial: the swap is its own inverse). The one rule every command applies where a
    release file meets people's data (run, demo, report, replay-humans, the replay viewer)."""
    return LAUNCH_SWAP.get(stem, stem) if launch_swap else stem


def find_level_files(paths: Iterable[str | Path], *, recursive: bool = True) -> dict[str, Path]:
    """Level files by stem from ``paths`` (files or folders, searched in order; the first file
    of a stem wins). Folders are searched recursively unless ``recursive`` is false.

    Raises :class:`LevelError` for a path that is neither a ``.json`` file nor a folder.
    """
    found: dict[str, Path] = {}
    for p in paths:
        p = Path(p)
        if p.is_file() and p.suffix == ".json":
            found.setdefault(p.stem, p)
        elif p.is_dir():
            for f in sorted(p.rglob("*.json") if recursive else p.glob("*.json")):
                if f.is_file():
                    found.setdefault(f.stem, f)
        else:
            what = "no such file or folder" if not p.exists() else "not a .json level file or a folder"
            raise LevelError(what, path=str(p))
    return found


def trial_level_files(
    paths: Iterable[str | Path],
    *,
    launch_swap: bool = LAUNCH_SWAP_DEFAULT,
    aliases: Mapping[str, str] | None = None,
    overrides: Mapping[str, str | Path] | None = None,
) -> dict[str, Path]:
    """Trial name -> the level file it was played on.

    Files are found by stem (:func:`find_level_files`); ``launch_swap`` applies
    :data:`LAUNCH_SWAP`; ``aliases`` maps more trial names to file stems; ``overrides`` maps trial
    names to explicit paths and wins over both.
    """
    by_stem = find_level_files(paths)
    files = dict(by_stem)
    for trial, stem in {**(LAUNCH_SWAP if launch_swap else {}), **(aliases or {})}.items():
        if stem in by_stem:
            files[trial] = by_stem[stem]
    for trial, path in (overrides or {}).items():
        files[trial] = Path(path)
    return files
