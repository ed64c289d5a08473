"""The ``vtools`` command line. Each area of the package registers its own commands here."""

from __future__ import annotations

import importlib

import typer

app = typer.Typer(
    name="vtools",
    help="The Virtual Tools game: simulate, replay people, run models, analyse.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

# Modules that define `register(app)`; a module that is not there (yet) is skipped.
COMMAND_MODULES = [
    "virtualtools.world.command",
    "virtualtools.experiment.command",
    "virtualtools.analysis.command",
    "virtualtools.levels.command",
    "virtualtools.agents.command",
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
    app()


if __name__ == "__main__":
    main()
