"""Read the experiment's files: people's placements, model run files and the guessing baseline.

The counting conventions are those of PAPER-METRICS §3 (rule ids in the comments). Anomalies that
are handled rather than refused (malformed rows, duplicated rows, spliced runs) are reported as
``notes`` on the result; anything that makes a file unusable raises :class:`DataError` naming
the file and the problem.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import VirtualToolsError
from .outcomes import MODEL_CAP, PAPER_CONVENTIONS, Conventions, GuessingOutcomes, LevelOutcomes, SampleOutcomes

PEOPLE_COLUMNS = ("ID", "Trial", "AttemptNum", "Tool", "PosX", "PosY", "Time", "SuccessPlace")
RUN_COLUMNS = ("Trial", "Idx", "TotalAttempts")
PLACEMENT_COLUMNS = ("level", "unit", "attempt", "tool", "x", "y", "first", "solving")


class DataError(VirtualToolsError, ValueError):
    """A data file is malformed or does not fit the others. The message names the file."""

    def __init__(self, message: str, *, path: str | Path | None = None):
        self.path = None if path is None else str(path)
        super().__init__(f"{path}: {message}" if path is not None else message)


@dataclass
class Dataset:
    """Per-level outcomes of one source (people, a model or guessing), with its placements.

    ``placements`` has one row per counted placement (columns :data:`PLACEMENT_COLUMNS`; ``first``
    marks a participant's or run's first placement, ``solving`` the one that solved the level);
    it is ``None`` for guessing.
    """

    name: str
    source: str
    outcomes: dict[str, LevelOutcomes]
    placements: pd.DataFrame | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def levels(self) -> list[str]:
        return sorted(self.outcomes)


def read_people(path: str | Path, conventions: Conventions = PAPER_CONVENTIONS, name: str = "people") -> Dataset:
    """People's placements (``FullGameSuccessData.csv`` format)."""
    notes: list[str] = []
    df = _read_csv(path, notes)
    _require(df, PEOPLE_COLUMNS, path, "a people file")
    df = df.assign(
        AttemptNum=_numbers(df, "AttemptNum", path),
        Time=_numbers(df, "Time", path),
        PosX=_numbers(df, "PosX", path),
        PosY=_numbers(df, "PosY", path),
        SuccessPlace=_booleans(df, "SuccessPlace", path),
    )
    dup = df.duplicated(["ID", "Trial", "AttemptNum"], keep="first")  # H2
    if dup.any():
        notes.append(f"note: {path}: {int(dup.sum())} duplicated row(s) (same ID, Trial, AttemptNum) removed")
        df = df[~dup]
    df = df.sort_values(["ID", "Trial", "AttemptNum", "Time"], kind="stable")
    first = ~df.duplicated(["ID", "Trial"], keep="first")
    in_time = df["Time"] <= conventions.time_limit_ms  # H3
    counted = in_time if conventions.strict_time_limit else in_time | first
    late_first = first & ~in_time
    if late_first.any():
        verb = "dropped (strict time limit)" if conventions.strict_time_limit else "kept (first placements count)"
        notes.append(
            f"note: {path}: {int(late_first.sum())} first placement(s) after "
            f"{conventions.time_limit_ms / 1000:g} s {verb}"
        )
    units = df[["ID", "Trial"]].drop_duplicates()
    kept = df[counted].copy()
    kept["attempt"] = kept.groupby(["ID", "Trial"]).cumcount() + 1
    per = kept.groupby(["ID", "Trial"]).agg(attempts=("attempt", "size"), solved=("SuccessPlace", "any"))
    per = units.merge(per.reset_index(), on=["ID", "Trial"], how="left")
    per["attempts"] = per["attempts"].fillna(0)  # every placement after the limit: 0 counted, unsolved
    per["solved"] = per["solved"].fillna(False).astype(bool)
    outcomes = {
        lvl: SampleOutcomes.from_people(g["attempts"].to_numpy(), g["solved"].to_numpy())
        for lvl, g in per.groupby("Trial")
    }
    solving = kept["SuccessPlace"] & ~kept.duplicated(["ID", "Trial", "SuccessPlace"], keep="first")
    placements = pd.DataFrame(
        {
            "level": kept["Trial"],
            "unit": kept["ID"],
            "attempt": kept["attempt"],
            "tool": kept["Tool"],
            "x": kept["PosX"],
            "y": kept["PosY"],
            "first": kept["attempt"] == 1,
            "solving": solving,
        }
    ).reset_index(drop=True)
    if not outcomes:
        raise DataError("no placements", path=path)
    return Dataset(name, str(path), outcomes, placements, notes)


def read_runs(path: str | Path, name: str | None = None, *, cap: int = MODEL_CAP, first: int | None = None) -> Dataset:
    """A model run file: one row per placement, a run is (Trial, Idx) (M1-M4).

    ``first``: keep only each level's runs with Idx < ``first`` (a longer sweep's first runs,
    which are the runs a shorter sweep with the same seed plays).

    A run's outcome is the ``TotalAttempts`` of its first row (11 = unsolved). When the file has
    a ``SuccessPlace`` column, a run is solved at its first successful placement instead.
    """
    name = name or Path(path).stem
    notes: list[str] = []
    df = _read_csv(path, notes)
    if _looks_like_guessing(df):
        return read_guessing(path, name)
    _require(df, RUN_COLUMNS, path, "a model run file")
    num = {
        c: pd.to_numeric(df[c], errors="coerce")
        for c in ("Idx", "TotalAttempts", "AttemptNum", "PosX", "PosY")
        if c in df.columns
    }
    bad = df["Trial"].isna() | num["Idx"].isna() | num["TotalAttempts"].isna()
    if bad.any():  # M4: truncated lines of the published files
        notes.append(f"note: {path}: {int(bad.sum())} malformed row(s) dropped")
    df = df.assign(**num)[~bad]
    if first is not None:
        df = df[df["Idx"] < first]
    if df.empty:
        raise DataError("no well-formed rows (need Trial, Idx and TotalAttempts on each row)", path=path)
    df = df.assign(order=np.arange(len(df)))
    if "SuccessPlace" in df.columns:
        df = df.assign(SuccessPlace=_booleans(df, "SuccessPlace", path))
        df["pos"] = df.groupby(["Trial", "Idx"]).cumcount() + 1
        hit = df[df["SuccessPlace"]].groupby(["Trial", "Idx"])["pos"].min()
        df["TotalAttempts"] = df.set_index(["Trial", "Idx"]).index.map(hit).fillna(cap + 1).to_numpy()
    runs = df.groupby(["Trial", "Idx"], sort=False).agg(total=("TotalAttempts", "first"), rows=("order", "size"))
    expected = np.minimum(runs["total"], cap + 1)
    spliced = runs["rows"] != expected
    if spliced.any():
        notes.append(
            f"note: {path}: {int(spliced.sum())} run(s) whose rows disagree with their TotalAttempts "
            "(kept, scored by their first row)"
        )
    outcomes = {lvl: SampleOutcomes.from_runs(g["total"].to_numpy(), cap) for lvl, g in runs.groupby(level=0)}
    return Dataset(name, str(path), outcomes, _run_placements(df, runs, cap), notes)


def _run_placements(df: pd.DataFrame, runs: pd.DataFrame, cap: int) -> pd.DataFrame | None:
    if not {"Tool", "PosX", "PosY"} <= set(df.columns):
        return None
    attempt = df.groupby(["Trial", "Idx"]).cumcount() + 1
    total = df.set_index(["Trial", "Idx"]).index.map(runs["total"]).to_numpy()
    return pd.DataFrame(
        {
            "level": df["Trial"].to_numpy(),
            "unit": df["Idx"].to_numpy(),
            "attempt": attempt.to_numpy(),
            "tool": df["Tool"].to_numpy(),
            "x": df["PosX"].to_numpy(),
            "y": df["PosY"].to_numpy(),
            "first": (attempt == 1).to_numpy(),
            "solving": ((attempt == total) & (total <= cap)).to_numpy(),
        }
    )


def read_guessing(path: str | Path, name: str = "guessing", *, capped: bool = False) -> Dataset:
    """``guessing_stats.csv``: rows ``level, tool, p`` (no header); p(level) = mean over tools (G1)."""
    rows = []
    try:
        with open(path, newline="") as f:
            for i, row in enumerate(csv.reader(f), start=1):
                if not row or (i == 1 and not _is_number(row[-1])):
                    continue  # blank line, or a header
                if len(row) != 3 or not _is_number(row[2]):
                    raise DataError(f"line {i}: expected 'level,tool,p', got {','.join(row)!r}", path=path)
                rows.append((row[0], row[1], float(row[2])))
    except OSError as e:
        raise DataError(f"cannot read: {e.strerror}", path=path) from None
    if not rows:
        raise DataError("no guessing rows (expected 'level,tool,p' lines)", path=path)
    df = pd.DataFrame(rows, columns=["level", "tool", "p"])
    if ((df["p"] < 0) | (df["p"] > 1)).any():
        raise DataError("p must lie in [0, 1]", path=path)
    outcomes = {lvl: GuessingOutcomes(float(g["p"].mean()), capped) for lvl, g in df.groupby("level")}
    return Dataset(name, str(path), outcomes, None, [])


def with_guessing_capped(data: Dataset, capped: bool) -> Dataset:
    """The same guessing baseline scored with or without the model cap (G2, G3)."""
    outcomes = {
        k: GuessingOutcomes(v.p, capped) if isinstance(v, GuessingOutcomes) else v for k, v in data.outcomes.items()
    }
    return Dataset(data.name, data.source, outcomes, data.placements, list(data.notes))


def align_levels(people: Dataset, model: Dataset) -> Dataset:
    """Rename the model's levels to the people's spelling (``UnSupport`` -> ``Unsupport``) and drop
    levels people did not play, with a note; refuse a model with no level in common."""
    canon = {lvl.lower(): lvl for lvl in people.outcomes}
    renamed: dict[str, LevelOutcomes] = {}
    unknown = []
    for lvl, out in model.outcomes.items():
        target = canon.get(str(lvl).lower())
        if target is None:
            unknown.append(str(lvl))
        else:
            renamed[target] = out
    if not renamed:
        raise DataError(
            f"none of its levels {sorted(map(str, model.outcomes))[:8]} were played by people "
            f"(people's file {people.source} has {people.levels[:8]}...)",
            path=model.source,
        )
    notes = list(model.notes)
    if unknown:
        notes.append(f"note: {model.source}: level(s) not in the people's file, not scored: {sorted(unknown)}")
    placements = model.placements
    if placements is not None:
        placements = placements.assign(level=placements["level"].map(lambda s: canon.get(str(s).lower(), s)))
    return Dataset(model.name, model.source, renamed, placements, notes)


# ----- helpers ---------------------------------------------------------------------------------
def _read_csv(path: str | Path, notes: list[str]) -> pd.DataFrame:
    """All cells as text; lines with too many fields are dropped and counted in ``notes``."""
    p = Path(path)
    if not p.is_file():
        raise DataError("no such file", path=p)
    too_long: list[list[str]] = []

    def skip(line: list[str]) -> None:
        too_long.append(line)
        return None

    try:
        df = pd.read_csv(p, dtype=str, skipinitialspace=True, on_bad_lines=skip, engine="python")
    except pd.errors.EmptyDataError:
        raise DataError("the file is empty", path=p) from None
    except (pd.errors.ParserError, UnicodeDecodeError) as e:
        raise DataError(f"not a readable CSV file ({e})", path=p) from None
    if too_long:
        notes.append(f"note: {p}: {len(too_long)} line(s) with too many fields dropped")
    return df


def _require(df: pd.DataFrame, columns: tuple[str, ...], path, what: str) -> None:
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise DataError(f"missing column(s) {missing} for {what}; it has {list(df.columns)}", path=path)


def _numbers(df: pd.DataFrame, column: str, path) -> pd.Series:
    values = pd.to_numeric(df[column], errors="coerce")
    if values.isna().any():
        row = int(np.flatnonzero(values.isna().to_numpy())[0]) + 2  # +1 header, +1 one-based
        raise DataError(
            f"column {column!r}: expected a number on line {row}, got {df[column].iloc[row - 2]!r}", path=path
        )
    return values


def _booleans(df: pd.DataFrame, column: str, path) -> pd.Series:
    text = df[column].astype(str).str.strip().str.lower()
    mapping = {"true": True, "1": True, "1.0": True, "false": False, "0": False, "0.0": False}
    values = text.map(mapping)
    if values.isna().any():
        row = int(np.flatnonzero(values.isna().to_numpy())[0])
        raise DataError(
            f"column {column!r}: expected True/False on line {row + 2}, got {df[column].iloc[row]!r}", path=path
        )
    return values.astype(bool)


def _looks_like_guessing(df: pd.DataFrame) -> bool:
    """The published guessing file has no header: pandas reads its first row as column names."""
    return len(df.columns) == 3 and "TotalAttempts" not in df.columns and _is_number(df.columns[2])


def _is_number(s: str) -> bool:
    try:
        float(s)
    except (TypeError, ValueError):
        return False
    return True
