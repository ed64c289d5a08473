"""SSUP's belief over good actions (S2.3): a mixture with one Gaussian per tool over the position
and softmax tool weights, and its policy-gradient update (Eq. 2).

    pi(tool, x, y) = softmax(w)[tool] * N(x; mu_tool_x, sd_tool_x) * N(y; mu_tool_y, sd_tool_y)
    theta <- theta + alpha * r * F^-1 grad_theta log pi(a)        (Eq. 2, preconditioned)

The gradient of each Gaussian's parameters is scaled by the inverse Fisher information of that
parameter (sd^2 for a mean, 1/2 for a log-sd), so that alpha is a step size in units of the
policy itself: r = 1 with alpha = 0.5 moves a tool's mean half-way to the rewarded position,
whatever the Gaussian's width. The tool weights take the plain gradient, onehot - softmax(w).

Every exp and log here is :mod:`virtualtools.portable`'s: a width that differs in the last bit
moves every later sample of the run, so it must be the same on every CPU (docs/agents.md,
"Portable runs").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .. import portable

Action = tuple[str, tuple[float, float]]


@dataclass
class MixturePolicy:
    """Tool logits ``w`` (T,), position means ``mean`` (T, 2) and log standard deviations
    ``log_sd`` (T, 2), for the tools in ``tools`` order; positions are kept in the world box."""

    tools: list[str]
    w: np.ndarray
    mean: np.ndarray
    log_sd: np.ndarray
    dims: tuple[float, float] = (600.0, 600.0)
    min_sd: float = 2.0
    max_sd: float = 600.0
    _index: dict[str, int] = field(init=False, repr=False)
    _log_bounds: tuple[float, float] = field(init=False, repr=False)
    _derived: tuple[bytes, np.ndarray, np.ndarray] | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self._index = {t: i for i, t in enumerate(self.tools)}
        self._log_bounds = (portable.log(self.min_sd), portable.log(self.max_sd))
        self._clamp()

    @classmethod
    def from_points(
        cls,
        points: dict[str, np.ndarray],
        dims: tuple[float, float] = (600.0, 600.0),
        min_sd: float = 2.0,
        init_sd: float | None = None,
    ) -> MixturePolicy:
        """Equal tool weights; each tool's Gaussian centred on its points with their spread (or
        ``init_sd`` when a tool has a single point)."""
        tools = list(points)
        mean = np.array([np.mean(points[t], axis=0) for t in tools], float)
        sd = np.array(
            [np.std(points[t], axis=0) if len(points[t]) > 1 else np.full(2, init_sd or dims[0] / 6) for t in tools]
        )
        return cls(tools, np.zeros(len(tools)), mean, portable.log(np.maximum(sd, min_sd)), dims, min_sd)

    def _sd_probs(self) -> tuple[np.ndarray, np.ndarray]:
        """exp(log_sd) and softmax(w), in one exp call, kept until w or log_sd change."""
        key = self.w.tobytes() + self.log_sd.tobytes()
        if self._derived is None or self._derived[0] != key:
            e = portable.exp(np.concatenate([self.log_sd.ravel(), self.w - self.w.max()]))
            sd, ew = e[: self.log_sd.size].reshape(self.log_sd.shape), e[self.log_sd.size :]
            self._derived = (key, sd, ew / ew.sum())
        return self._derived[1].copy(), self._derived[2].copy()

    @property
    def probs(self) -> np.ndarray:
        """The tool probabilities, softmax(w)."""
        return self._sd_probs()[1]

    @property
    def sd(self) -> np.ndarray:
        return self._sd_probs()[0]

    def log_prob(self, tool: str, pos: Sequence[float]) -> float:
        """log pi(tool, pos)."""
        t = self._index[tool]
        z = (np.asarray(pos, float) - self.mean[t]) / self.sd[t]
        log_2pi = 1.8378770664093453  # log(2 pi), a constant rather than a libm call
        return float(portable.log(self.probs[t]) - 0.5 * (z[0] * z[0] + z[1] * z[1]) - self.log_sd[t].sum() - log_2pi)

    def grad_log_prob(
        self, tool: str, pos: Sequence[float], sd: np.ndarray | None = None, probs: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The gradient of log pi(tool, pos) with respect to (w, mean, log_sd); ``sd`` and
        ``probs``, when given, are the current ones (computed once per update step)."""
        t = self._index[tool]
        sd = self.sd if sd is None else sd
        gw = -(self.probs if probs is None else probs)
        gw[t] += 1.0
        gm, gs = np.zeros_like(self.mean), np.zeros_like(self.log_sd)
        z = (np.asarray(pos, float) - self.mean[t]) / sd[t]
        gm[t] = z / sd[t]
        gs[t] = z * z - 1.0
        return gw, gm, gs

    def update(self, actions: Sequence[Action], rewards: Sequence[float], lr: float) -> None:
        """Eq. 2 for each (action, reward) in turn, with the Fisher scaling of the module's note."""
        for (tool, pos), r in zip(actions, rewards, strict=True):
            sd, probs = self._sd_probs()
            gw, gm, gs = self.grad_log_prob(tool, pos, sd, probs)
            self.w += lr * r * gw
            self.mean += lr * r * gm * (sd * sd)
            self.log_sd += lr * r * gs / 2
            self._clamp()

    def snapshot(self) -> dict[str, object]:
        """The tools, their probabilities, means and sds now (copies: for a trace of the run)."""
        sd, probs = self._sd_probs()
        return {"tools": list(self.tools), "probs": probs, "mean": self.mean.copy(), "sd": sd}

    def sample(self, rng: np.random.Generator, n: int = 1) -> list[Action]:
        """``n`` raw draws (legality is the caller's business)."""
        ts = rng.choice(len(self.tools), size=n, p=self.probs)
        xy = rng.normal(self.mean[ts], self.sd[ts])
        return [(self.tools[t], (float(x), float(y))) for t, (x, y) in zip(ts, xy)]

    def _clamp(self) -> None:
        # A negative reward pushes a mean away from its action; keep it in the world, and keep
        # each width between a couple of pixels and the world.
        self.mean = np.clip(self.mean, 0.0, np.asarray(self.dims, float))
        self.log_sd = np.clip(self.log_sd, *self._log_bounds)
