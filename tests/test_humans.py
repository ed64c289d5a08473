"""Reading human data: positions are parsed to the exact doubles of the file, and bad files are
named in the error."""

from __future__ import annotations

import pytest

from virtualtools.experiment.humans import HumanDataError, read_humans

# Positions from FullGameSuccessData.csv that pandas 2's default float parser reads one ulp off.
POSITIONS = ["90.60000038146971", "95.60000038146971", "98.60000038146971", "26.600000381469695"]


def test_positions_are_the_exact_doubles(tmp_path):
    p = tmp_path / "h.csv"
    rows = "".join(f"S1,Basic,obj1,{x},{x},True\n" for x in POSITIONS)
    p.write_text("ID,Trial,Tool,PosX,PosY,SuccessPlace\n" + rows)
    df = read_humans(p)
    assert list(df["PosX"]) == [float(x) for x in POSITIONS] == list(df["PosY"])
    assert df["SuccessPlace"].tolist() == [True] * len(POSITIONS)


def test_a_missing_column_or_file_is_named(tmp_path):
    p = tmp_path / "h.csv"
    p.write_text("ID,Trial\nS1,Basic\n")
    with pytest.raises(HumanDataError, match=r"h\.csv: missing column"):
        read_humans(p)
    with pytest.raises(HumanDataError, match="absent.csv"):
        read_humans(tmp_path / "absent.csv")
