"""``virtualtools.world`` stands alone: no pandas, no CSV reading, nothing from the layers above."""

from __future__ import annotations

import json
import subprocess
import sys

ABOVE = ("virtualtools.experiment", "virtualtools.analysis", "virtualtools.levels", "virtualtools.agents")


def test_importing_world_imports_neither_pandas_nor_a_layer_above():
    code = "import json, sys, virtualtools.world; print(json.dumps(sorted(sys.modules)))"
    mods = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
    assert "pandas" not in mods
    assert "csv" not in mods
    assert not [m for m in mods if m.startswith(ABOVE)]
