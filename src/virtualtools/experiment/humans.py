"""Reading the published human data (``FullGameSuccessData.csv`` and files of its format).

This is the only place that reads people's placements for the engine checks; ``world/`` needs
neither pandas nor CSV.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..errors import VirtualToolsError

HUMAN_COLUMNS = ("ID", "Trial", "Tool", "PosX", "PosY", "SuccessPlace")

# Every position parsed to the double Python's float() gives: pandas 2's default parser is off by
# an ulp on some (114 in FullGameSuccessData.csv; a placement at contact can turn on that ulp).
# pandas 3 parses exactly by default and deprecates the option.
EXACT_FLOATS = {"float_precision": "round_trip"} if int(pd.__version__.split(".")[0]) < 3 else {}


class HumanDataError(VirtualToolsError, ValueError):
    """A human data file cannot be read or lacks a column; the message names the file."""


def read_humans(path: str | Path) -> pd.DataFrame:
    """The placements of a human data CSV, with ``SuccessPlace`` as booleans.

    Raises :class:`HumanDataError` for a file that cannot be read or lacks one of
    :data:`HUMAN_COLUMNS`.
    """
    p = Path(path)
    try:
        df = pd.read_csv(p, **EXACT_FLOATS)
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as e:
        raise HumanDataError(f"{p}: cannot read the human data: {e}") from None
    missing = [c for c in HUMAN_COLUMNS if c not in df.columns]
    if missing:
        raise HumanDataError(f"{p}: missing column(s) {missing}; expected at least {list(HUMAN_COLUMNS)}")
    df["SuccessPlace"] = df["SuccessPlace"].map(lambda v: str(v).strip().lower() == "true")
    return df
