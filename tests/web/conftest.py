"""Fixtures of the experiment's tests: the store on SQLite and on a real PostgreSQL server."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest

pytest.importorskip("fastapi", reason="the 'web' extra is not installed (pip install -e '.[web]')")

from pgserver import PostgresServer, find_bin  # noqa: E402

_names = itertools.count()


@pytest.fixture(scope="session")
def postgres():
    bindir = find_bin()
    if bindir is None:
        pytest.skip("PostgreSQL is not installed (make setup installs Debian's postgresql); PostgreSQL tests skipped")
    server = PostgresServer(bindir)
    try:
        server.start()
    except Exception as e:  # noqa: BLE001 - any failure to start means: skip, saying why
        server.stop()
        pytest.skip(f"could not start a PostgreSQL server from {bindir}: {e}")
    yield server
    server.stop()


@pytest.fixture(params=["sqlite", "postgresql"])
def db_url(request, tmp_path):
    """A fresh, empty database on each back end."""
    if request.param == "sqlite":
        return str(tmp_path / "experiment.db")
    server = request.getfixturevalue("postgres")
    return server.create_database(f"t{next(_names)}")


@pytest.fixture(scope="session")
def quick_config(tmp_path_factory):
    """The default experiment with short limits and three main levels, so tests run fast."""
    from virtualtools.web.experiment import SUITE

    d = tmp_path_factory.mktemp("exp")
    cfg = {
        "name": "quick",
        "levels": [str(SUITE / f"{n}.json") for n in ("Bridge_A", "Bridge_B", "Ledge", "Ledge_B", "CupCart")],
        "playground": {"min_seconds": 0.3, "min_placements": 2},
        "practice": {"time_limit_s": 1.0},
        "time_limit_s": 1.0,
    }
    p = d / "quick.json"
    p.write_text(json.dumps(cfg))
    return p


@pytest.fixture(scope="session")
def quick_experiment(quick_config):
    from virtualtools.web.experiment import load_experiment

    return load_experiment(quick_config)


TOOL_GAMES = Path(__file__).resolve().parents[2].parent / "shared" / "tool-games"


@pytest.fixture(scope="session")
def tool_games() -> Path:
    if not TOOL_GAMES.is_dir():
        pytest.skip("needs the published tool-games data at ../shared/tool-games (absent here)")
    return TOOL_GAMES.resolve()
