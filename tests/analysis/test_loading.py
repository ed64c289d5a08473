"""Reading files: the counting rules on tiny files, and clear errors naming file and problem."""

from __future__ import annotations

import pytest

from virtualtools.analysis.loading import DataError, align_levels, read_people, read_runs
from virtualtools.analysis.metrics import compare
from virtualtools.analysis.outcomes import Conventions
from virtualtools.errors import VirtualToolsError

HEADER = "ID,Trial,AttemptNum,Tool,PosX,PosY,Time,SuccessTrial,TrialOrder,SuccessPlace\n"


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_people_counting_rules(tmp_path):
    p = _write(
        tmp_path,
        "people.csv",
        HEADER
        + "\n".join(
            [
                "S1,Basic,0,obj1,1,2,1000,False,0,False",
                "S1,Basic,1,obj1,1,2,2000,False,0,True",
                "S1,Basic,2,obj2,1,2,3000,True,0,False",  # after the success: still counted (H5)
                "S1,Basic,2,obj2,1,2,3000,True,0,False",  # duplicate (H2)
                "S2,Basic,0,obj1,5,6,130000,True,0,True",  # late first placement counts (H3)
                "S3,Basic,0,obj1,5,6,1000,False,0,False",
                "S3,Basic,1,obj1,5,6,121000,False,0,True",  # late: not counted
            ]
        )
        + "\n",
    )
    data = read_people(p)
    basic = data.outcomes["Basic"]
    assert list(basic.attempts) == [3, 1, 1]
    assert list(basic.solved) == [True, True, False]
    assert any("duplicated" in n for n in data.notes)
    strict = read_people(p, Conventions(strict_time_limit=True)).outcomes["Basic"]
    assert list(strict.attempts) == [3, 0, 1] and list(strict.solved) == [True, False, False]
    first = data.placements[data.placements["first"]]
    solving = data.placements[data.placements["solving"]]
    assert len(first) == 3 and sorted(solving["unit"]) == ["S1", "S2"]


RUNS = "Trial,Idx,AttemptNum,TotalAttempts,Tool,PosX,PosY\n"


def test_runs_first_row_and_malformed_lines(tmp_path):
    p = _write(
        tmp_path,
        "runs.csv",
        RUNS
        + "\n".join(
            [
                "Basic,0,0,2,obj1,1,1",
                "Basic,0,1,2,obj2,1,1",
                "3,,,,,,",
                "Basic,1,0,1,obj3,4,4",
                "UnSupport,0,0,11,obj1,1,1",
            ]
        )
        + "\n",
    )
    data = read_runs(p)
    assert data.name == "runs"
    assert sorted(data.outcomes["Basic"].attempts) == [1, 2]
    assert any("malformed" in n for n in data.notes)
    assert any("disagree" in n for n in data.notes)  # the UnSupport run has 1 row, not 11
    solving = data.placements[data.placements["solving"]]
    assert sorted(solving["tool"]) == ["obj2", "obj3"]


def test_runs_success_place_column_takes_precedence(tmp_path):
    p = _write(
        tmp_path,
        "runs.csv",
        "Trial,Idx,AttemptNum,TotalAttempts,SuccessPlace\nBasic,0,0,11,False\nBasic,0,1,11,True\nBasic,1,0,11,False\n",
    )
    out = read_runs(p).outcomes["Basic"]
    assert sorted(out.solve_at) == [2, float("inf")]


def test_runs_first_keeps_each_levels_first_runs(tmp_path):
    rows = ["Basic,2,0,1,obj1,1,1", "Basic,0,0,2,obj1,1,1", "Basic,0,1,2,obj2,1,1", "Basic,1,0,11,obj3,4,4"]
    p = _write(tmp_path, "runs.csv", RUNS + "\n".join(rows + ["UnSupport,0,0,3,obj1,1,1"]) + "\n")
    data = read_runs(p, first=2)
    assert sorted(data.outcomes["Basic"].solve_at) == [2, float("inf")]  # run 2 (1 attempt) left out
    assert set(data.placements["level"]) == {"Basic", "UnSupport"}
    assert len(read_runs(p).outcomes["Basic"].attempts) == 3
    with pytest.raises(DataError, match="no well-formed rows"):
        read_runs(p, first=0)


def test_missing_columns_name_the_file(tmp_path):
    p = _write(tmp_path, "bad.csv", "Trial,Idx\nBasic,0\n")
    with pytest.raises(DataError, match=r"bad\.csv.*missing column.*TotalAttempts"):
        read_runs(p)
    q = _write(tmp_path, "people.csv", "ID,Trial\nS1,Basic\n")
    with pytest.raises(DataError, match=r"people\.csv.*missing column.*AttemptNum"):
        read_people(q)


def test_bad_values_and_missing_files(tmp_path):
    p = _write(tmp_path, "p.csv", HEADER + "S1,Basic,0,obj1,1,2,soon,False,0,False\n")
    with pytest.raises(DataError, match=r"p\.csv.*'Time'.*line 2"):
        read_people(p)
    q = _write(tmp_path, "q.csv", HEADER + "S1,Basic,0,obj1,1,2,5,False,0,maybe\n")
    with pytest.raises(DataError, match=r"q\.csv.*SuccessPlace"):
        read_people(q)
    with pytest.raises(DataError, match="no such file"):
        read_runs(tmp_path / "absent.csv")
    with pytest.raises(DataError, match="empty"):
        read_runs(_write(tmp_path, "empty.csv", ""))
    assert issubclass(DataError, VirtualToolsError) and issubclass(DataError, ValueError)


def test_no_overlap_and_unknown_levels(tmp_path):
    people = read_people(_write(tmp_path, "people.csv", HEADER + "S1,Basic,0,obj1,1,2,5,False,0,True\n"))
    other = read_runs(_write(tmp_path, "other.csv", RUNS + "Gap,0,0,1,obj1,1,1\n"))
    with pytest.raises(DataError, match=r"other\.csv.*none of its levels.*Gap"):
        align_levels(people, other)
    partial = read_runs(_write(tmp_path, "partial.csv", RUNS + "Gap,0,0,1,obj1,1,1\nbasic,0,0,1,obj1,1,1\n"))
    aligned = align_levels(people, partial)
    assert list(aligned.outcomes) == ["Basic"] and any("Gap" in n for n in aligned.notes)
    with pytest.raises(DataError, match=r"has no data for level.*Catapult"):
        compare(people, [partial], levels=["Basic", "Catapult"], replicates=0)


def test_guessing_file_is_recognised(tmp_path):
    p = _write(tmp_path, "guess.csv", "Basic,obj1,0.1\nBasic,obj2,0.3\nBasic,obj3,0.2\n")
    data = read_runs(p, "guessing")
    assert data.outcomes["Basic"].p == pytest.approx(0.2)
    bad = _write(tmp_path, "guess2.csv", "Basic,obj1,0.1\nBasic,obj2\n")
    with pytest.raises(DataError, match=r"guess2\.csv.*line 2"):
        read_runs(bad)
