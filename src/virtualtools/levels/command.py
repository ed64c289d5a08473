"""``vtools generate``, ``vtools show`` and ``vtools sheet``: generated levels and pictures of levels."""

from __future__ import annotations

import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Annotated

import typer


def _generate_one(args: tuple[str, int]) -> tuple[int, dict | None, str | None]:
    from .generators import GenerationFailed, get  # noqa: PLC0415

    name, seed = args
    try:
        return seed, get(name).generate(seed).to_dict(), None
    except GenerationFailed as e:
        return seed, None, str(e)


def generate(
    template: Annotated[str, typer.Option("--template", help="template name, e.g. Basic")],
    count: Annotated[int, typer.Option(help="levels to generate")] = 1000,
    seed: Annotated[int, typer.Option(help="first seed; level i uses seed + i")] = 0,
    out: Annotated[Path, typer.Option(help="output folder")] = Path("generated"),
    split: Annotated[str | None, typer.Option(help="train/validation counts, e.g. 900/100")] = None,
    jobs: Annotated[int, typer.Option(help="worker processes")] = 2,
) -> None:
    """Generate COUNT filtered levels of one template (S3.2) as original-format JSON files."""
    from rich.progress import Progress  # noqa: PLC0415

    from .generators import get  # noqa: PLC0415

    get(template)  # fail early, with a "did you mean", on an unknown name
    parts = [("", count)]
    if split:
        a, b = (int(v) for v in split.split("/"))
        if a + b != count:
            raise typer.BadParameter(f"--split {split} must add up to --count {count}")
        parts = [("train", a), ("validation", b)]
    t0 = time.perf_counter()
    failed = []
    seeds = [(template, seed + i) for i in range(count)]
    with Progress() as bar, ProcessPoolExecutor(max_workers=max(1, jobs)) as pool:
        task = bar.add_task(f"{template}", total=count)
        results = {}
        for s, d, err in pool.map(_generate_one, seeds, chunksize=4):
            results[s] = d
            if err:
                failed.append(err)
            bar.advance(task)
    i = 0
    for sub, n in parts:
        folder = out / sub if sub else out
        folder.mkdir(parents=True, exist_ok=True)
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
    out: Annotated[Path | None, typer.Option(help="PNG to write (default: LEVEL with .png)")] = None,
) -> None:
    """Render one level to a PNG."""
    from ..render import render_level  # noqa: PLC0415
    from ..world import load_level  # noqa: PLC0415

    lv = load_level(level)
    target = out or level.with_suffix(".png")
    render_level(lv, target, size=400, title=lv.name)
    typer.echo(str(target))


def sheet(
    folder: Annotated[Path, typer.Argument(help="a folder of level JSON files")],
    out: Annotated[Path, typer.Option(help="PNG to write")] = Path("sheet.png"),
    columns: Annotated[int, typer.Option(help="thumbnails per row")] = 6,
    limit: Annotated[int, typer.Option(help="at most this many levels (in name order)")] = 60,
) -> None:
    """A contact sheet: one thumbnail per level, with its name."""
    from ..world import load_level  # noqa: PLC0415
    from .sheet import contact_sheet  # noqa: PLC0415

    files = sorted(folder.glob("*.json"))[:limit]
    if not files:
        raise typer.BadParameter(f"no .json level files in {folder}")
    levels = [load_level(f) for f in files]
    contact_sheet(levels, out, columns=columns, titles=[_title(lv) for lv in levels])
    typer.echo(str(out))


def _title(level) -> str:
    """The level's name, with its filter rate (generated) or easiest guessing rate (suite)."""
    meta = level.extra.get("meta") or {}
    if "filter_rate" in meta:
        return f"{level.name}: {meta['filter_rate']:.2f}"
    if meta.get("guessing_rate"):
        return f"{level.name} ({max(meta['guessing_rate'].values()):.1%})"
    return level.name or "level"


def register(app: typer.Typer) -> None:
    app.command("generate")(generate)
    app.command("show")(show)
    app.command("sheet")(sheet)
