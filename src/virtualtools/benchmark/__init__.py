"""The benchmark: frozen evaluation setups, scoring of attempt logs and exact baselines
(see docs/leaderboard.md). Imports neither Gymnasium nor matplotlib."""

from .logs import AttemptLog
from .scoring import LogError, Result, score_log
from .setups import FOLDS, SETUP_NAMES, Fold, SetupError, Setups, load_setups

__all__ = [
    "FOLDS",
    "SETUP_NAMES",
    "AttemptLog",
    "Fold",
    "LogError",
    "Result",
    "SetupError",
    "Setups",
    "load_setups",
    "score_log",
]
