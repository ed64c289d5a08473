"""``vtools generate``, ``show``, ``sheet`` and ``check``: generated levels, pictures of levels
and of placements, and a level's checks (validity, no-action outcome, guessing rates)."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import CliError, in_range, parse_split, parse_xy, progress, writable_file, writable_folder
from ..world.executors import ProcessPool


def _generate_one(args: tuple[str, int]) -> tuple[int, dict | None, str | None]:
    from .generators import GenerationFailed, get  # noqa: PLC0415

    name, seed = args
    try:
        return seed, get(name).generate(seed).to_dict(), None
    except GenerationFailed as e:
        return seed, None, str(e)


def generate(
    template: Annotated[str, typer.Option("--template", help="template name, e.g. Basic")],
    count: Annotated[int, typer.Option(callback=in_range(1), help="levels to generate")] = 1000,
    seed: Annotated[int, typer.Option(callback=in_range(0, 2**32 - 1), help="first seed; level i uses seed + i")] = 0,
    out: Annotated[Path, typer.Option(help="output folder")] = Path("generated"),
    split: Annotated[str | None, typer.Option(help="train/validation counts, e.g. 900/100")] = None,
    jobs: Annotated[int, typer.Option(callback=in_range(1), help="worker processes")] = 2,
) -> None:
    """Generate COUNT filtered levels of one template (S3.2) as original-format JSON files."""
    from .generators import get  # noqa: PLC0415

    get(template)  # fail early, with a "did you mean", on an unknown name
    if seed + count - 1 >= 2**32:
        raise typer.BadParameter(f"seeds {seed}..{seed + count - 1} go past 2**32 - 1", param_hint="--count")
    parts = [("", count)]
    if split:
        a, b = parse_split(split, count)
        parts = [("train", a), ("validation", b)]
    for sub, _ in parts:  # before the long part: a folder that cannot be written fails now
        writable_folder(out / sub if sub else out)
    t0 = time.perf_counter()
    failed = []
    seeds = [(template, seed + i) for i in range(count)]
    results = {}
    # The world's pool: spawned processes (a fork beside the bridge's threads can deadlock),
    # stopped on the way out, even on an error or Ctrl-C.
    pool = ProcessPool(jobs)
    try:
        with progress(f"generating {template}", count) as advance:
            for s, d, err in pool.map(_generate_one, seeds):
                results[s] = d
                if err:
                    failed.append(err)
                advance(1)
    finally:
        pool.close()
    i = 0
    for sub, n in parts:
        folder = out / sub if sub else out
        for _, s in seeds[i : i + n]:
            if results[s] is not None:
                (folder / f"{template}_{s:05d}.json").write_text(json.dumps(results[s]))
        i += n
    secs = time.perf_counter() - t0
    typer.echo(
        f"{count - len(failed)} levels of {template} in {secs:.1f} s ({len(failed)} seeds found no level) -> {out}"
    )
    for err in failed[:5]:
        typer.echo(f"  {err}")


def show(
    level: Annotated[Path, typer.Argument(help="a level JSON file")],
    out: Annotated[Path | None, typer.Option(help="file to write (default: LEVEL with .png, or .gif)")] = None,
    tool: Annotated[str | None, typer.Option("--tool", help="with --at: a tool to place, e.g. obj1")] = None,
    at: Annotated[str | None, typer.Option("--at", help="with --tool: the placement X,Y (world, y up)")] = None,
    gif: Annotated[bool, typer.Option("--gif", help="animate the placement's run (a GIF)")] = False,
    size: Annotated[int, typer.Option(callback=in_range(100, 2000), help="picture size in pixels")] = 400,
    tools: Annotated[
        bool, typer.Option("--tools/--no-tools", help="the three tools beside the scene, as in the game")
    ] = True,
) -> None:
    """Render one level to a PNG, with its three tools beside it as the game's panel shows them;
    with --tool and --at, the placement and its trajectory (--gif: an animation of the run)."""
    from ..render import animate_trajectory, render_level, render_trajectory  # noqa: PLC0415
    from ..world import load_level, simulate  # noqa: PLC0415

    if (tool is None) != (at is None):
        raise typer.BadParameter("give --tool and --at together", param_hint="--tool/--at")
    if gif and tool is None:
        raise typer.BadParameter("--gif animates a placement: give --tool and --at", param_hint="--gif")
    pos = parse_xy(at) if at is not None else None
    lv = load_level(level)
    target = writable_file(out or level.with_suffix(".gif" if gif else ".png"))
    if tool is None:
        render_level(lv, target, size=size, title=lv.name, tools=tools)
    else:
        outcome = simulate(lv, tool, pos, path=True)
        draw = animate_trajectory if gif else render_trajectory
        draw(lv, tool, pos, outcome, target, size=size)
    typer.echo(str(target))


def sheet(
    folder: Annotated[Path, typer.Argument(help="a folder of level JSON files (searched recursively)")],
    out: Annotated[Path, typer.Option(help="PNG to write")] = Path("sheet.png"),
    columns: Annotated[int, typer.Option(callback=in_range(1, 50), help="thumbnails per row")] = 6,
    limit: Annotated[int, typer.Option(callback=in_range(1), help="at most this many levels (in name order)")] = 60,
) -> None:
    """A contact sheet: one thumbnail per level, with its name."""
    from ..world import load_level  # noqa: PLC0415
    from ..world.files import find_level_files  # noqa: PLC0415
    from .sheet import contact_sheet  # noqa: PLC0415

    files = sorted(find_level_files([folder]).values(), key=lambda f: f.stem)[:limit]
    if not files:
        raise CliError(f"{folder}: no .json level files")
    writable_file(out)
    levels = []
    with progress("reading levels", len(files)) as advance:
        for f in files:
            levels.append(load_level(f))
            advance(1)
    contact_sheet(levels, out, columns=columns, titles=[_title(lv) for lv in levels])
    typer.echo(str(out))


def _title(level) -> str:
    """The level's name, with its filter rate (generated) or easiest guessing rate (suite)."""
    meta = level.meta
    if "filter_rate" in meta:
        return f"{level.name}: {meta['filter_rate']:.2f}"
    if meta.get("guessing_rate"):
        return f"{level.name} ({max(meta['guessing_rate'].values()):.1%})"
    return level.name or "level"


def register(app: typer.Typer) -> None:
    from .check import check  # noqa: PLC0415

    app.command("generate")(generate)
    app.command("show")(show)
    app.command("sheet")(sheet)
    app.command("check")(check)
