"""What every ``vtools`` command shares: one-line errors, progress bars, checked values.

Errors: :class:`VtoolsGroup` runs the command line and turns every exception into one line on
stderr and a non-zero exit (1 for a failure, 2 for a bad command line, 130 for Ctrl-C), unless
the global ``--debug`` is given, which lets the traceback through.
"""

from __future__ import annotations

import math
import os
import socket
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from typer.core import TyperGroup

from .errors import VirtualToolsError

# Progress and tables that are not the command's result go to stderr, so stdout stays parseable.
stderr = Console(stderr=True)


# The one help text of --launch-swap (replay-humans, report); the swap is world/files.py's.
LAUNCH_SWAP_HELP = (
    "Trials Launch_A/B were played on the published release's Launch_B/A.json (ENGINE-FIDELITY 3.2); "
    "--no-launch-swap for files named as the data."
)


class CliError(VirtualToolsError):
    """A command-line value that is wrong in a way no option type can say (printed as one line)."""


def one_line(text: str) -> str:
    """``text`` with its line breaks and runs of spaces collapsed: an error is one line."""
    return " ".join(str(text).split())


def _is_click_error(e: BaseException) -> bool:
    # Typer's own (vendored) click or click itself, depending on the typer version: recognise
    # the ClickException interface rather than one class.
    return hasattr(e, "format_message") and hasattr(e, "exit_code")


def _message(e: BaseException) -> tuple[str, int]:
    if _is_click_error(e):
        ctx = getattr(e, "ctx", None)
        usage = any(c.__name__ == "UsageError" for c in type(e).__mro__)
        hint = f" (see '{ctx.command_path} --help')" if usage and ctx is not None else ""
        return f"{e.format_message()}{hint}", int(e.exit_code)
    if isinstance(e, KeyError) and isinstance(e, VirtualToolsError) and e.args:
        return str(e.args[0]), 1  # KeyError's str() would quote the message
    if isinstance(e, VirtualToolsError):
        return str(e), 1
    if isinstance(e, OSError):
        where = f"{e.filename}: " if e.filename else ""
        return f"{where}{e.strerror or e}", 1
    return f"internal error: {type(e).__name__}: {e} (run 'vtools --debug ...' for the traceback)", 1


class VtoolsGroup(TyperGroup):
    """The ``vtools`` group: runs the command line without click's own error printing and
    prints every error as one line (``error: ...``) on stderr; ``--debug`` re-raises instead."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):  # noqa: D102
        argv = list(sys.argv[1:] if args is None else args)
        # Read before parsing, so that a command line that fails to parse still honours it; a
        # global option, so only before the command's name.
        debug = False
        for a in argv:
            if a == "--debug" or not a.startswith("-"):
                debug = a == "--debug"
                break
        try:
            rv = super().main(argv, prog_name, complete_var, standalone_mode=False, **extra)
            code = rv if isinstance(rv, int) else 0
        except typer.Exit as e:
            code = e.exit_code
        except (typer.Abort, KeyboardInterrupt):
            if debug:
                raise
            echo_err("error: interrupted")
            code = 130
        except Exception as e:
            if type(e).__name__ == "NoArgsIsHelpError":  # bare `vtools`: the help, not an error
                typer.echo(e.ctx.get_help())
                code = 0
            elif debug and not _is_click_error(e):  # a bad command line has no useful traceback
                raise
            else:
                msg, code = _message(e)
                echo_err(f"error: {one_line(msg)}")
        if standalone_mode:
            sys.exit(code)
        return code


def echo_err(line: str) -> None:
    """``line`` on stderr, unwrapped (a rich console would wrap it at the terminal width)."""
    typer.echo(line, err=True)


@contextmanager
def progress(description: str, total: int) -> Iterator[Callable[[int], None]]:
    """A progress bar on stderr for a batch of ``total`` items; yields ``advance(n)``.

    Transient: it disappears when done. Nothing at all is drawn when stderr is not a terminal
    (a log file or a test gets the command's own output only).
    """
    if not stderr.is_terminal:
        yield lambda n=1: None
        return
    with Progress(
        TextColumn(description),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=stderr,
        transient=True,
    ) as bar:
        task = bar.add_task(description, total=total)
        yield lambda n=1: bar.advance(task, n)


def _num(v: float) -> str:
    return str(v) if isinstance(v, int) else f"{v:g}"


def in_range(lo: float, hi: float | None = None) -> Callable[[object], object]:
    """An option callback: the value must be within [lo, hi]; the error names both."""

    def check(value):
        if value is not None and (value < lo or (hi is not None and value > hi)):
            want = f">= {_num(lo)}" if hi is None else f"between {_num(lo)} and {_num(hi)}"
            raise typer.BadParameter(f"expected a number {want}, got {_num(value)}")
        return value

    return check


def parse_xy(text: str, option: str = "--at") -> tuple[float, float]:
    """``"X,Y"`` as two finite numbers; anything else is a :class:`typer.BadParameter`."""
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        x, y = (float(v) for v in parts)
    except ValueError:
        raise typer.BadParameter(f"expected X,Y (two numbers), got {text!r}", param_hint=option) from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise typer.BadParameter(f"expected two finite numbers, got {text!r}", param_hint=option)
    return x, y


def parse_split(text: str, count: int, option: str = "--split") -> tuple[int, int]:
    """``"A/B"``: two non-negative integers that add up to ``count``."""
    parts = text.split("/")
    try:
        if len(parts) != 2:
            raise ValueError
        a, b = (int(v) for v in parts)
    except ValueError:
        raise typer.BadParameter(f"expected TRAIN/VALIDATION, e.g. 900/100, got {text!r}", param_hint=option) from None
    if a < 0 or b < 0:
        raise typer.BadParameter(f"counts must be >= 0, got {text!r}", param_hint=option)
    if a + b != count:
        raise typer.BadParameter(f"{text} must add up to --count {count}", param_hint=option)
    return a, b


def writable_folder(folder: Path, option: str = "--out") -> Path:
    """Create ``folder`` (and its parents) and check that files can be written in it, before any
    long work starts. Raises :class:`CliError` naming the folder."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise CliError(f"{option} {folder}: cannot create the folder: {e.strerror or e}") from None
    probe = folder / f".vtools-write-test-{os.getpid()}"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise CliError(f"{option} {folder}: cannot write in the folder: {e.strerror or e}") from None
    return folder


def writable_file(path: Path, option: str = "--out") -> Path:
    """Check that ``path`` can be written (its folder is created if needed)."""
    if path.is_dir():
        raise CliError(f"{option} {path}: is a folder, expected a file name")
    writable_folder(path.parent if str(path.parent) else Path("."), option)
    return path


def executor_arg(name: str) -> str | int:
    """An ``--executor`` option's value as the executors take it: a number of processes as an
    int, a name (serial, pool, ray) as given (world/executors.py checks it)."""
    return int(name) if name.isdigit() else name


def listening_socket(host: str, port: int) -> socket.socket:
    """A socket bound to ``host:port`` for a server to serve on, bound before anything is printed
    or opened, so that a port in use is said first, as a CliError naming it."""
    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as e:
        sock.close()
        raise CliError(
            f"cannot listen on {host}:{port}: {e.strerror or e} (another server there? choose --port)"
        ) from None
    return sock
