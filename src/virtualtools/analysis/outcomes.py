"""Per-level outcomes: what a level's people, model runs or guessing baseline did.

Every metric of the paper is a function of three per-level quantities (PAPER-METRICS §3): mean
attempts, accuracy (share solved) and the cumulative solution curve C(x), the share solved within
x counted placements. :class:`SampleOutcomes` holds one row per participant or run and can be
resampled for the bootstrap; :class:`GuessingOutcomes` is the closed-form guessing baseline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..portable import powi, seq_sum

CURVE_MAX_X = 20  # curves are read at x = 1..20 (A1)
MODEL_CAP = 10  # a model run has ten placements; an unsolved one counts 10 attempts (M2)
TIME_LIMIT_MS = 120_000  # people's placements count in the first 120 s (H3)
ABCS_NORMS = ("paper", "unit")


@dataclass(frozen=True)
class Conventions:
    """The counting choices of PAPER-METRICS §3 that have a switch; the defaults reproduce Table 1.

    ``strict_time_limit``: drop a participant's first placement too when it is after the limit
    (H3). ``guessing_capped``: score guessing like a model (G2, G3). ``abcs_norm``: ``"paper"``
    divides the sum over x = 1..20 by 21, ``"unit"`` by 20 (A2).
    """

    strict_time_limit: bool = False
    time_limit_ms: float = TIME_LIMIT_MS
    guessing_capped: bool = False
    abcs_norm: str = "paper"

    def __post_init__(self) -> None:
        if self.abcs_norm not in ABCS_NORMS:
            raise ValueError(f"abcs_norm must be one of {ABCS_NORMS}, got {self.abcs_norm!r}")

    @property
    def abcs_divisor(self) -> int:
        return CURVE_MAX_X + 1 if self.abcs_norm == "paper" else CURVE_MAX_X


PAPER_CONVENTIONS = Conventions()


@dataclass(frozen=True)
class SampleOutcomes:
    """One entry per participant (or run) of a level.

    ``attempts`` is what "Avg attempts" averages; ``solve_at`` is the number of counted placements
    at which the level was solved (``inf`` when it was not), which the curve counts.
    """

    attempts: np.ndarray
    solve_at: np.ndarray

    def __post_init__(self) -> None:
        if self.attempts.shape != self.solve_at.shape or self.attempts.ndim != 1:
            raise ValueError("attempts and solve_at must be 1-d arrays of the same length")

    @classmethod
    def from_people(cls, attempts, solved) -> SampleOutcomes:
        """People (H4, H5): attempts = counted placements, uncapped; solved at that count (A1)."""
        attempts = np.asarray(attempts, dtype=float)
        solved = np.asarray(solved, dtype=bool)
        return cls(attempts, np.where(solved, attempts, np.inf))

    @classmethod
    def from_runs(cls, total_attempts, cap: int = MODEL_CAP) -> SampleOutcomes:
        """Model runs (M1-M3): ``TotalAttempts`` > cap means unsolved, which counts ``cap``."""
        total = np.asarray(total_attempts, dtype=float)
        solved = total <= cap
        return cls(np.minimum(total, cap), np.where(solved, total, np.inf))

    @property
    def n(self) -> int:
        return int(self.attempts.size)

    @property
    def solved(self) -> np.ndarray:
        return np.isfinite(self.solve_at)

    def mean_attempts(self) -> float:
        return float(self.attempts.mean())

    def accuracy(self) -> float:
        return float(self.solved.mean())

    def curve(self, max_x: int = CURVE_MAX_X) -> np.ndarray:
        """C(x) for x = 1..max_x."""
        xs = np.arange(1, max_x + 1)
        return (self.solve_at[:, None] <= xs[None, :]).mean(axis=0)

    def resampled(self, rng: np.random.Generator, replicates: int, max_x: int = CURVE_MAX_X):
        """``replicates`` bootstrap draws (with replacement, same size): arrays of mean attempts
        (B,), accuracy (B,) and curves (B, max_x)."""
        idx = rng.integers(0, self.n, size=(replicates, self.n))
        att = self.attempts[idx].mean(axis=1)
        at = self.solve_at[idx]
        acc = np.isfinite(at).mean(axis=1)
        # Curve via a histogram of solve counts: cumulative counts per x, without a B x n x X array.
        bins = np.where(at <= max_x, at, max_x + 1).astype(int) - 1  # bin max_x = "not by max_x"
        flat = (bins + (max_x + 1) * np.arange(replicates)[:, None]).ravel()
        counts = np.bincount(flat, minlength=replicates * (max_x + 1)).reshape(replicates, max_x + 1)
        curves = np.cumsum(counts[:, :max_x], axis=1) / self.n
        return att, acc, curves


@dataclass(frozen=True)
class GuessingOutcomes:
    """Guessing (G1-G3): each placement succeeds independently with probability ``p``.

    As in the paper, unsolved counts 11 and the curve keeps rising after 10 (``capped=False``);
    ``capped=True`` scores it like a model run instead (unsolved counts 10, curve flat after 10).
    """

    p: float
    capped: bool = False

    def _survival(self, k: int) -> float:
        return powi(1.0 - self.p, k)

    def mean_attempts(self) -> float:
        cap = MODEL_CAP if self.capped else MODEL_CAP + 1
        # E[min(G, cap)] = sum_{k=0}^{cap-1} P(G > k) for G geometric on 1, 2, ...
        return seq_sum(self._survival(k) for k in range(cap))

    def accuracy(self) -> float:
        return 1.0 - self._survival(MODEL_CAP)

    def curve(self, max_x: int = CURVE_MAX_X) -> np.ndarray:
        xs = np.arange(1, max_x + 1)
        if self.capped:
            xs = np.minimum(xs, MODEL_CAP)
        return 1.0 - powi(1.0 - self.p, xs)

    def resampled(self, rng: np.random.Generator, replicates: int, max_x: int = CURVE_MAX_X):
        """Closed form: nothing to resample, every replicate is the point value."""
        return (
            np.full(replicates, self.mean_attempts()),
            np.full(replicates, self.accuracy()),
            np.tile(self.curve(max_x), (replicates, 1)),
        )


LevelOutcomes = SampleOutcomes | GuessingOutcomes
