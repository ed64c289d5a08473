"""Parameter sensitivity (paper S5, Fig. S2): total ABCS with a bootstrap CI for each value of one
parameter, from one run file per value."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .loading import Dataset, read_people, read_runs
from .metrics import compare
from .outcomes import PAPER_CONVENTIONS, Conventions


@dataclass(frozen=True)
class SensitivityPoint:
    value: Any
    total_abcs: float
    ci: tuple[float, float]
    source: str


@dataclass(frozen=True)
class Sensitivity:
    """Total ABCS per parameter value, in the order the values were given."""

    points: list[SensitivityPoint]
    levels: list[str]
    parameter: str | None = None
    default: Any = None

    @property
    def values(self) -> list[Any]:
        return [p.value for p in self.points]


def sensitivity(
    runs_by_value: Mapping[Any, str | Path | Dataset],
    humans: str | Path | Dataset,
    *,
    parameter: str | None = None,
    default: Any = None,
    conventions: Conventions = PAPER_CONVENTIONS,
    replicates: int = 1000,
    seed: int | None = 0,
) -> Sensitivity:
    """Score each value's run file against people on the levels all of them share.

    Args:
        runs_by_value: parameter value -> run file (or loaded :class:`Dataset`).
        humans: the people's file (or dataset).
        parameter, default: the parameter's name and default value, for the plot.
        replicates, seed: the bootstrap (participants and runs resampled within levels).
    """
    people = humans if isinstance(humans, Dataset) else read_people(humans, conventions)
    models = [
        data if isinstance(data, Dataset) else read_runs(data, f"{parameter or 'value'}={value}")
        for value, data in runs_by_value.items()
    ]
    table = compare(people, models, conventions=conventions, replicates=replicates, seed=seed)
    points = [
        SensitivityPoint(value, row.total_abcs, row.ci.get("total_abcs", (float("nan"),) * 2), row.source)
        for value, row in zip(runs_by_value, table.models, strict=True)
    ]
    return Sensitivity(points, table.levels, parameter, default)
