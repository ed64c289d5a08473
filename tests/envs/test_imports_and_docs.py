"""Import costs stay off the core package, and the docs' quick start runs as written."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "envs.md"


def loaded_after(code: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", f"{code}\nimport sys\nprint(' '.join(sys.modules))"],
        capture_output=True,
        text=True,
        check=True,
    )
    return set(out.stdout.split())


def test_import_virtualtools_imports_neither_gymnasium_nor_matplotlib():
    mods = loaded_after("import virtualtools")
    assert "gymnasium" not in mods and "matplotlib" not in mods and "virtualtools.envs" not in mods


def test_import_virtualtools_envs_does_not_import_matplotlib():
    mods = loaded_after("import virtualtools.envs")
    assert "gymnasium" in mods and "matplotlib" not in mods


def test_import_virtualtools_envs_does_not_import_the_benchmark():
    # The Paper and Fold ids name the benchmark's module by a string entry point.
    mods = loaded_after("import virtualtools.envs")
    assert not any(m.startswith("virtualtools.benchmark") for m in mods)


def test_the_quick_start_runs():
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)
    quick = blocks[0]
    assert len([line for line in quick.splitlines() if line.strip()]) <= 10
    subprocess.run([sys.executable, "-c", quick], check=True, capture_output=True, timeout=120)
