"""Sensitivity sweeps (paper S5, Fig. S2): one SSUP parameter varied at a time, the others held,
each value played by the runner on the same levels and scored against people by total ABCS.

One run file per value, ``<param>=<value>.csv`` in the output folder, so an interrupted sweep
resumes value by value (the runner's ``resume``); then ``sensitivity.csv`` (value, total ABCS,
its bootstrap CI) and the Fig. S2-style plot ``figS2_<param>.png``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import fields
from pathlib import Path
from typing import Any

from ..agents.base import AgentError
from ..agents.ssup import VARIANTS, SSUPConfig
from ..analysis.figures import save, sensitivity_plot
from ..analysis.sensitivity import Sensitivity, sensitivity
from ..world import Level
from .runner import run_sweep


def parse_values(param: str, text: str) -> list[Any]:
    """The comma-separated ``text`` as values of the SSUP parameter ``param``, typed as its field
    (int, float, bool or str); refuses an unknown parameter, a bad value and a repeated one."""
    kinds = {f.name: str(f.type) for f in fields(SSUPConfig)}
    if param not in kinds:
        raise AgentError(f"unknown SSUP parameter {param!r}; known: {sorted(kinds)}")
    kind = kinds[param]
    out: list[Any] = []
    for raw in (t.strip() for t in text.split(",")):
        if not raw:
            raise AgentError(f"--values {text!r}: an empty value")
        try:
            if kind == "int":
                v: Any = int(raw)
            elif kind == "float":
                v = float(raw)
                if not math.isfinite(v):
                    raise ValueError
            elif kind == "bool":
                if raw.lower() not in ("true", "false"):
                    raise ValueError
                v = raw.lower() == "true"
            else:
                v = raw
        except ValueError:
            raise AgentError(f"--values: {raw!r} is not a valid {kind} for {param}") from None
        if v in out:
            raise AgentError(f"--values: {raw!r} is given twice")
        out.append(v)
    if len(out) < 2:
        raise AgentError(f"--values: a sweep needs at least two values of {param}, got {out}")
    return out


def value_file(out: Path, param: str, value: Any) -> Path:
    return out / f"{param}={value}.csv"


def sensitivity_sweep(
    agent: str,
    param: str,
    values: Sequence[Any],
    levels: Sequence[tuple[str, Level]],
    runs: int,
    out: str | Path,
    humans: str | Path,
    *,
    base: dict[str, Any] | None = None,
    seed: int = 0,
    executor: Any = None,
    resume: bool = False,
    replicates: int = 1000,
    progress: Callable[[Any, int, int], None] | None = None,
) -> tuple[Sensitivity, Path, Path]:
    """Play ``agent`` with ``param`` = each value (other parameters from ``base``, else the
    fitted configuration), score each against ``humans``; returns the result, the CSV and the
    plot. ``progress(value, done, total)`` follows the runs of each value."""
    if agent not in VARIANTS:
        raise AgentError(f"sensitivity sweeps are for SSUP and its ablations {sorted(VARIANTS)}, not {agent!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files: dict[Any, Path] = {}
    for v in values:
        config = {**(base or {}), param: v}
        SSUPConfig.from_dict(SSUPConfig.fitted().to_dict() | config)  # a bad value fails before any run
        files[v] = value_file(out, param, v)
        # A value whose file is complete is skipped by resume; a fresh sweep refuses old files.
        run_sweep(
            agent,
            levels,
            runs,
            files[v],
            config=config,
            seed=seed,
            executor=executor,
            resume=resume,
            progress=(lambda d, t, v=v: progress(v, d, t)) if progress else None,
        )
    default = (base or {}).get(param, getattr(SSUPConfig.fitted(), param))
    result = sensitivity(files, humans, parameter=param, default=default, replicates=replicates, seed=seed)
    table = out / f"sensitivity_{param}.csv"
    with open(table, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["parameter", "value", "total_abcs", "ci_low", "ci_high", "runs_file"])
        for p in result.points:
            w.writerow([param, p.value, f"{p.total_abcs:.4f}", f"{p.ci[0]:.4f}", f"{p.ci[1]:.4f}", files[p.value].name])
    figure = save(sensitivity_plot(result), out / f"figS2_{param}.png")
    return result, table, figure
