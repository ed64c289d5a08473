"""The README's pool example is a script that runs as pasted, and the README shows it verbatim."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]
POOL = ROOT / "docs" / "examples" / "pool.py"


def test_readme_shows_the_pool_example_verbatim():
    assert f"```python\n{POOL.read_text()}```" in (ROOT / "README.md").read_text()


def test_pool_example_runs_as_a_script(tmp_path):
    # From another folder, as a user would run it: nothing may depend on the repository's cwd.
    r = subprocess.run([sys.executable, str(POOL)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().endswith("of 100 noisy runs succeed")
