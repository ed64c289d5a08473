"""The benchmark: frozen evaluation setups, verified scoring of attempt logs, exact baselines
and the protocol for agents that play through Gymnasium (see docs/leaderboard.md).

Importing it imports neither Gymnasium nor matplotlib: ``Evaluation``, ``ProtocolEnv``,
``RandomAgent`` and ``play`` (which need Gymnasium) are loaded when first used."""

from .logs import AttemptLog
from .scoring import LogError, Result, score_log
from .setups import FOLDS, SETUP_NAMES, Fold, SetupError, Setups, load_setups
from .verify import VerificationError

_LAZY = {
    "Evaluation": "protocol",
    "ProtocolEnv": "protocol",
    "RandomAgent": "submission",
    "SubmissionError": "submission",
    "load_agent": "submission",
    "play": "submission",
}


def __getattr__(name: str):
    if name in _LAZY:
        from importlib import import_module

        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "FOLDS",
    "SETUP_NAMES",
    "AttemptLog",
    "Evaluation",
    "Fold",
    "LogError",
    "ProtocolEnv",
    "RandomAgent",
    "Result",
    "SetupError",
    "Setups",
    "SubmissionError",
    "VerificationError",
    "load_agent",
    "load_setups",
    "play",
    "score_log",
]
