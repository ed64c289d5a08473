"""Model-vs-people analysis: the paper's metrics, figures and report (see docs/analysis.md).

Figures live in :mod:`virtualtools.analysis.figures` (imported on demand: it needs matplotlib).
"""

from .loading import DataError, Dataset, read_guessing, read_people, read_runs
from .metrics import Comparison, Score, abcs, auccess, compare, pearson_r, rmse
from .outcomes import Conventions, GuessingOutcomes, SampleOutcomes
from .sensitivity import Sensitivity, sensitivity

__all__ = [
    "Comparison",
    "Conventions",
    "DataError",
    "Dataset",
    "GuessingOutcomes",
    "SampleOutcomes",
    "Score",
    "Sensitivity",
    "abcs",
    "auccess",
    "compare",
    "pearson_r",
    "read_guessing",
    "read_people",
    "read_runs",
    "rmse",
    "sensitivity",
]
