"""The leaderboard page's Python examples run as written (with the shared data's real path)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "leaderboard.md"


def blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)


def test_the_examples_run(shared_levels, tmp_path):
    for code in blocks():
        code = code.replace('"../shared/tool-games/levels"', repr(str(shared_levels)))
        subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, timeout=300, cwd=tmp_path)
    assert (tmp_path / "random.csv").is_file()


def test_the_page_names_the_committed_manifest_hash():
    from virtualtools.benchmark import load_setups

    assert load_setups().hash in DOC.read_text()
