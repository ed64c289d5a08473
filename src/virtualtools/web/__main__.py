"""``python -m virtualtools.web serve|export ...``: the same commands as ``vtools serve`` and
``vtools export``, without loading the rest of the command line (quicker to start)."""

import typer

from .command import register

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False)
register(app)

if __name__ == "__main__":
    app()
