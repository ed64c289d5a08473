"""The ``vtools`` command line. Each area of the package registers its own commands here.

Every error is one line on stderr and a non-zero exit (see :mod:`virtualtools.cli_support`);
the global ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import importlib
from typing import Annotated

import typer

from .cli_support import VtoolsGroup

app = typer.Typer(
    name="vtools",
    cls=VtoolsGroup,
    help="The Virtual Tools game: simulate, replay people, run models, analyse.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        from . import __version__, engine_info  # noqa: PLC0415

        info = engine_info()
        typer.echo(f"virtualtools {__version__}")
        typer.echo(f"engine: chipmunk-js {info['chipmunk_js']}, vtcore bundle sha256 {info['bundle_sha256']}")
        raise typer.Exit()


@app.callback()
def _global(
    debug: Annotated[bool, typer.Option("--debug", help="Show the full traceback of an error.")] = False,
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the package and engine versions."),
    ] = False,
) -> None:
    """The Virtual Tools game: simulate, replay people, run models, analyse."""


# Modules that define `register(app)`; a module that is not there (yet) is skipped.
COMMAND_MODULES = [
    "virtualtools.world.command",
    "virtualtools.experiment.command",
    "virtualtools.experiment.fit_command",
    "virtualtools.experiment.sweep_command",
    "virtualtools.experiment.edit_command",
    "virtualtools.experiment.reproduce_command",
    "virtualtools.analysis.command",
    "virtualtools.levels.command",
    "virtualtools.experiment.agent_commands",
    "virtualtools.benchmark.command",
    "virtualtools.web.command",
]

for _name in COMMAND_MODULES:
    try:
        _mod = importlib.import_module(_name)
    except ModuleNotFoundError as e:
        if e.name != _name:
            raise
        continue
    _mod.register(app)


def main() -> None:
    """The ``vtools`` entry point."""
    app()


if __name__ == "__main__":
    main()
