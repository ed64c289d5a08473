"""PyTorch is optional: the package never imports it, and the DQN says how to get it."""

from __future__ import annotations

import subprocess
import sys

# An interpreter where torch cannot be imported, as without the ml extra. (A None in
# sys.modules would not do: scipy looks torch up there and fails on None.)
NO_TORCH = (
    "import sys\n"
    "class NoTorch:\n"
    "    def find_spec(self, name, path=None, target=None):\n"
    "        if name == 'torch' or name.startswith('torch.'):\n"
    "            raise ModuleNotFoundError(\"No module named 'torch'\", name='torch')\n"
    "sys.meta_path.insert(0, NoTorch())\n"
)


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)


def test_importing_the_package_and_its_cli_never_imports_torch():
    r = _run(
        "import sys, virtualtools, virtualtools.agents, virtualtools.experiment.runner, virtualtools.cli\n"
        "import virtualtools.agents.paramtune\n"
        "assert 'torch' not in sys.modules, 'torch was imported'\n"
    )
    assert r.returncode == 0, r.stderr


def test_without_torch_the_dqn_agent_is_refused_with_a_clear_error():
    r = _run(
        NO_TORCH + "from virtualtools.agents import AgentError\n"
        "from virtualtools.experiment.runner import make_agent\n"
        "try:\n"
        "    make_agent('dqn')\n"
        "except AgentError as e:\n"
        "    print(e)\n"
    )
    assert r.returncode == 0, r.stderr
    assert "needs PyTorch" in r.stdout and "ml" in r.stdout


def test_without_torch_train_dqn_says_how_to_get_it(tmp_path):
    r = _run(NO_TORCH + f"from virtualtools.cli import app\napp(['train-dqn', '--out', {str(tmp_path / 'm.pt')!r}])\n")
    assert r.returncode == 1 and "needs PyTorch" in r.stderr  # a missing extra: the work failed
