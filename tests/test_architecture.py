"""The architecture (README, "Layout"): data flows one way, and a layer imports only layers below
it. Read from the source with ``ast``: every import, lazy ones inside functions too (only
``if TYPE_CHECKING:`` blocks are left out, since they never run)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).parents[1] / "src" / "virtualtools"
# Lower numbers are lower layers; a module may import its own package and lower layers only.
LAYERS = {
    "errors": 0, "cli_support": 0, "portable": 0,
    "world": 1,
    "render": 2,
    "levels": 3, "web": 3,
    "envs": 4,
    "agents": 5, "analysis": 5,
    "experiment": 6,
    "benchmark": 7,
}  # fmt: skip
FACE = {"virtualtools", "virtualtools.cli", "virtualtools.__main__"}  # the package face: imported by nobody inside


def _name(path: Path) -> str:
    parts = ["virtualtools", *path.relative_to(PACKAGE).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_name(p): p for p in PACKAGE.rglob("*.py")}


def imports(module: str) -> set[str]:
    """The package's modules that ``module`` imports."""
    path = MODULES[module]
    tree = ast.parse(path.read_text())
    typing_only = {
        id(n)
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
        for stmt in node.body
        for n in ast.walk(stmt)
    }
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    out: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(package[: len(package) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            if base.split(".")[0] != "virtualtools":
                continue
            for alias in node.names:  # `from .. import portable` imports a module, not the face
                out.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "virtualtools"}
    return out - {module}


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else None


def test_every_package_has_a_layer():
    top = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    top |= {p.stem for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__", "cli")}
    assert top <= set(LAYERS), f"give {sorted(top - set(LAYERS))} a layer in LAYERS"


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m not in FACE))
def test_a_module_imports_only_its_own_layer_and_lower_ones(module):
    mine = _layer(module)
    for dep in sorted(imports(module)):
        assert dep not in FACE, f"{module} imports the package face {dep}: import from the layer that defines it"
        theirs = _layer(dep)
        if theirs is None or theirs == mine:
            continue
        below = LAYERS[theirs] < LAYERS[mine] or LAYERS[mine] == LAYERS[theirs] == 0  # the base modules share one
        assert below, f"{module} ({mine}) imports {dep} ({theirs}), a layer above or beside it"


def test_no_two_modules_import_each_other():
    graph = {m: imports(m) for m in MODULES}
    circles = sorted((a, b) for a in graph for b in graph[a] if a < b and a in graph.get(b, ()))
    assert not circles, f"modules that import each other: {circles}"


def test_the_reader_sees_lazy_relative_and_module_imports():
    deps = imports("virtualtools.experiment.agent_commands")
    assert "virtualtools.agents.dqn" in deps  # imported inside a function, relative, from a package
    assert "virtualtools.portable" in imports("virtualtools.agents.policy")  # `from .. import portable`
    assert "virtualtools.world" in imports("virtualtools.web.resim")
