"""``vtools reproduce``, reduced: every model of Table 1 on three paper levels, two runs each
(the DQN briefly trained), and its report checked complete (seven rows, the paper's printed
values beside) and consistent (each row equals what ``vtools report`` gives on the same files).

The levels are ones on which the committed sweeps' first two runs are short (no parameter
tuning refit), so the whole command takes about a minute here."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from virtualtools.analysis import paper
from virtualtools.cli import app
from virtualtools.experiment.reproduce import MODELS, TIERS, ReproduceError, make_plan, published_files

TOOL_GAMES = Path(__file__).resolve().parents[2] / ".." / "shared" / "tool-games"
LEVELS = ("Original/Basic.json", "Original/Falling_A.json", "Fork/Towers_A.json")
ROWS = ("people", *MODELS, "guessing_runs")


def run(*args) -> object:
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def data() -> Path:
    if not TOOL_GAMES.is_dir():
        pytest.skip("needs the published tool-games data at ../shared/tool-games (absent here)")
    return TOOL_GAMES.resolve()


def _args(data: Path, out: Path, *extra: str) -> list[str]:
    args = []
    for f in LEVELS:
        args += ["--levels", str(data / "levels" / f)]
    humans = data / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"
    return ["reproduce", *args, "--humans", str(humans), "--out", str(out), *extra]


REDUCED = ("--runs", "2", "--dqn-steps", "20", "--dqn-levels", "1", "--dqn-templates", "Basic")
REDUCED += ("--guessing-step", "40", "--replicates", "40")


@pytest.fixture(scope="module")
def reduced(data: Path, tmp_path_factory) -> Path:
    pytest.importorskip("torch", reason="the DQN row needs PyTorch (the ml extra)")
    out = tmp_path_factory.mktemp("reproduce")
    r = run(*_args(data, out, *REDUCED, "--published", data / "data" / "original_levels" / "models"))
    assert r.exit_code == 0, r.output
    return out


def _table(md: str, title: str) -> list[list[str]]:
    """The rows of the Markdown table under ``## title``."""
    lines = md.split(f"## {title}\n", 1)[1].split("\n## ", 1)[0].splitlines()
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in lines if ln.startswith("|")][2:]


def test_every_model_is_played_and_resumable(reduced: Path):
    for m in (*[m for m in MODELS if m != "guessing"], "guessing"):
        f = reduced / "runs" / (f"{m}.csv" if m != "guessing" else "guessing_stats.csv")
        assert f.is_file() and f.stat().st_size > 0, m
    for m in (m for m in MODELS if m != "guessing"):
        trials = {ln.split(",")[:2][0] for ln in (reduced / "runs" / f"{m}.csv").read_text().splitlines()[1:]}
        assert trials == {"Basic", "Falling_A", "Towers_A"}, m
    assert (reduced / "dqn" / "model.pt").is_file() and (reduced / "dqn" / "model.png").is_file()
    record = json.loads((reduced / "reproduce.json").read_text())
    assert record["plan"]["runs"] == dict.fromkeys([m for m in MODELS if m != "guessing"], 2)
    assert set(record["seconds"]) >= {*MODELS, "dqn_training", "report"}
    # The DQN's sweep names its model relative to the working folder or as given, never hashed away.
    meta = json.loads((reduced / "runs" / "dqn.csv.meta.json").read_text())
    assert meta["resolved"]["model_sha256"] and meta["config"]["model"].endswith("model.pt")


def test_the_summary_has_seven_rows_beside_the_paper(reduced: Path):
    md = (reduced / "REPRODUCE.md").read_text()
    rows = _table(md, "Table 1 beside the paper's printed values")
    ours = [r for r in rows if not r[0].endswith("_published")]
    assert [r[0] for r in ours] == list(ROWS)
    for r in ours:
        printed = paper.table1(r[1])["total_abcs"][0] if r[0] != "people" else None
        assert r[1] == ("Human" if r[0] == "people" else paper.paper_model(r[0]))
        if printed is not None:
            assert r[-1].endswith(f"/ {printed:.2f}"), r
    # The authors' files stand beside ours, one per model.
    assert sorted(r[0] for r in rows if r[0].endswith("_published")) == sorted(
        f"{stem}_published" for stem in ("ssup_full", "ablations_pri_phys", "ablations_pri_mem",
                                         "ablations_phys_mem", "altmod_param_learn", "altmod_dqn", "guessing_stats")
    )  # fmt: skip
    checks = md.split("## Section 5's ordering\n", 1)[1]
    assert checks.count("\n- ") == 3 and "not checked" not in checks


def test_each_row_equals_vtools_report_on_the_same_files(reduced: Path, data: Path, tmp_path: Path):
    humans = data / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"
    files = {m: reduced / "runs" / f"{m}.csv" for m in MODELS if m != "guessing"}
    files["guessing"] = reduced / "runs" / "guessing_stats.csv"
    files["guessing_runs"] = reduced / "runs" / "guessing.csv"
    args = ["report", "--humans", humans, "--out", tmp_path, "--replicates", "40"]
    for name in (m for m in ROWS if m != "people"):
        args += ["--model", f"{name}={files[name]}"]
    r = run(*args)
    assert r.exit_code == 0, r.output
    theirs = {row["name"]: row for row in json.loads((tmp_path / "metrics.json").read_text())["rows"]}
    ours = {row["name"]: row for row in json.loads((reduced / "report" / "metrics.json").read_text())["rows"]}
    for name in ROWS:
        for key in ("avg_attempts", "accuracy", "attempt_rmse", "accuracy_rmse", "total_abcs"):
            assert ours[name][key] == theirs[name][key], (name, key)
    md = (reduced / "REPRODUCE.md").read_text()
    table1 = {r[0]: r for r in _table(md, "Table 1")}
    for name in ROWS[1:]:
        assert table1[name][5].split(" ")[0] == f"{theirs[name]['total_abcs']:.2f}", name


def test_a_finished_reproduction_resumes_without_playing_again(reduced: Path, data: Path):
    before = {p: p.read_bytes() for p in (reduced / "runs").glob("*.csv")}
    r = run(*_args(data, reduced, *REDUCED, "--resume"))
    assert r.exit_code == 0, r.output
    assert {p: p.read_bytes() for p in (reduced / "runs").glob("*.csv")} == before
    assert "| SSUP | 2 | 0 |" in (reduced / "REPRODUCE.md").read_text()  # nothing played again


def test_a_run_file_removed_and_played_again_is_timed_afresh(data: Path, tmp_path: Path):
    args = _args(data, tmp_path, "--models", "prior_update", "--runs", "1", "--replicates", "20")
    assert run(*args).exit_code == 0
    record = tmp_path / "reproduce.json"

    def earlier_sessions(seconds: float) -> None:  # as if earlier sessions had spent this long
        d = json.loads(record.read_text())
        d["seconds"]["prior_update"] = seconds
        record.write_text(json.dumps(d))

    earlier_sessions(1e6)
    assert run(*args, "--resume").exit_code == 0
    assert json.loads(record.read_text())["seconds"]["prior_update"] >= 1e6  # resumed: the time adds
    earlier_sessions(1e6)
    (tmp_path / "runs" / "prior_update.csv").unlink()
    assert run(*args, "--resume").exit_code == 0
    assert json.loads(record.read_text())["seconds"]["prior_update"] < 1e6  # played again: its own time only


def test_bad_input_is_one_line_of_the_projects_errors(data: Path, tmp_path: Path):
    r = run(*_args(data, tmp_path / "a", "--tier", "huge"))
    assert r.exit_code == 1 and "unknown tier 'huge'" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    args = _args(data, tmp_path / "b")
    args[args.index("--humans") + 1] = str(tmp_path / "nobody.csv")
    r = run(*args)
    assert r.exit_code == 1 and "no such file" in r.stderr and "Traceback" not in r.output
    r = run(*_args(data, tmp_path / "c", "--models", "ssup,alphago"))
    assert r.exit_code == 1 and "unknown model" in r.stderr
    r = run(*_args(data, tmp_path / "d", "--address", "127.0.0.1:1"))
    assert r.exit_code == 2 and "--executor ray" in r.stderr
    with pytest.raises(ReproduceError, match="no such folder"):
        published_files(tmp_path / "none")


def test_a_ray_address_that_does_not_answer_fails_in_seconds(data: Path, tmp_path: Path):
    pytest.importorskip("ray", reason="the Ray executor needs the [ray] extra")
    import socket

    with socket.socket() as s:  # a port that nothing listens on: bound, never listening
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        r = run(*_args(data, tmp_path, "--executor", "ray", "--address", f"127.0.0.1:{port}", "--connect-timeout", "2"))
    assert r.exit_code == 1 and f"Ray address 127.0.0.1:{port}" in r.stderr, r.output


def test_tiers_are_plans_of_every_model():
    for plan in TIERS.values():
        assert plan.models == MODELS and set(plan.runs) == set(MODELS) - {"guessing"}
    paper_plan = TIERS["paper"]
    assert set(paper_plan.runs.values()) == {250} and paper_plan.dqn.steps == 150_000
    assert paper_plan.dqn.train_levels == 900 and paper_plan.dqn.val_levels == 100
    small = make_plan("quick", runs=3, dqn_steps=10, models=["ssup", "dqn"])
    assert small.models == ("ssup", "dqn") and set(small.runs.values()) == {3} and small.dqn.steps == 10
